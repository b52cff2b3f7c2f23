#include "trainer/dds/dds_actors.hpp"

#include <ifaddrs.h>
#include <arpa/inet.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>
#include <thread>

#include "agent/common/log.hpp"
#include "agent/common/paths.hpp"
#include "agent/dds/dds_participant.hpp"
#include "agent/dds/dds_wire.hpp"
#include "agent/dds/security.hpp"
#include "channel_emulator/dds/channel_dds.hpp"
#include "idl/dds/tacc_ddsPubSubTypes.h"
#include "launch/process/processes.hpp"
#include "launch/process/supervisor.hpp"

namespace tacc::trainer {

namespace fs = std::filesystem;
using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

class DdsActorLearner::Impl {
 public:
  Impl(const idl::Scenario& file, agent::Scenario probe, const DdsActorOptions& o,
       const std::atomic<bool>* stop)
      : file_(file), probe_(std::move(probe)), options_(o), stop_(stop), n_(probe_.num_agents()) {
    next_sequence_.assign(n_, 1);
    writer_of_.assign(n_, InstanceHandle_t());
  }

  ~Impl() {
    host_.reset();  // publishes the shutdown: the agents leave by themselves
    if (!children_.wait_all(std::chrono::milliseconds(5000)))
      log::warning("dds_actors", "%zu agent processes did not exit; killing them",
                   children_.running());
    children_.stop();
    if (!security_dir_.empty() && !options_.hosts) {  // other hosts read a kept one
      std::error_code ec;
      fs::remove_all(security_dir_, ec);
    }
  }

  Status start() {
    if (!lock_.acquire(options_.domain))
      return Error::unavailable(options_.domain >= 0
                                    ? "DDS domain " + std::to_string(options_.domain) + " is in use"
                                    : std::string("no free DDS domain (1-232)"));
    run_id_ = launch::new_run_id();
    std::error_code ec;
    fs::create_directories(options_.log_dir, ec);
    if (ec)
      return Error::io_error("cannot create " + options_.log_dir.string() + ": " + ec.message());
    const fs::path bin = tacc::self_dir();
    const fs::path agent_exe = bin / "tacc_agent";  // every executable is built into one directory
    if (!fs::exists(agent_exe))
      return Error::not_found("tacc_agent not found next to " + bin.string());
    // The domain and run id reach the agents in their environment, not on their command lines
    // (agent/dds/security.hpp: run_from_environment), with the security directory if any: the
    // children's own environment, not this process's (other swarms' DDS threads read it).
    if (options_.security && options_.hosts) {  // at a path the run's hosts share, kept
      security_dir_ = (fs::absolute(options_.log_dir) / "security").string();
      fs::remove_all(security_dir_, ec);  // an earlier run's CA is not this run's
      fs::create_directories(security_dir_, ec);
      if (ec) return Error::io_error("cannot create " + security_dir_ + ": " + ec.message());
      if (auto st = agent::make_security_directory(security_dir_, lock_.domain(), n_); !st)
        return st;
    } else if (options_.security) {
      char tmpl[] = "/tmp/tacc-security-XXXXXX";
      if (!mkdtemp(tmpl)) return Error::io_error("cannot create a security directory in /tmp");
      security_dir_ = tmpl;
      if (auto st = agent::make_security_directory(security_dir_, lock_.domain(), n_); !st)
        return st;
    }
    const std::vector<std::string> env =
        launch::env_after_prefix(lock_.domain(), run_id_, security_dir_);
    // The same variables for spawn() ("env" dropped), an inherited security directory removed.
    std::vector<std::string> child_env(env.begin() + 1, env.end());
    if (security_dir_.empty()) child_env.push_back("TACC_DDS_SECURITY");
    for (int a = 0; a < n_; ++a) {
      std::vector<std::string> args{"--scenario",
                                    fs::absolute(options_.scenario_path).string(),
                                    "--gate",
                                    "policy:topic",
                                    "--episodes",
                                    "0",
                                    "--experience",
                                    "--quiet",
                                    "--timeout-s",
                                    std::to_string(options_.timeout_s)};
      if (!options_.profile.empty()) {
        args.push_back("--profile");
        args.push_back(fs::absolute(options_.profile).string());
      }
      if (options_.greedy) args.push_back("--greedy");
      if (options_.hosts) {
        args = launch::remote_agent_command(*options_.hosts, a, env, bin, args);
      } else {
        args.insert(args.begin(), {agent_exe.string(), "--node", std::to_string(a)});
      }
      if (children_.start("agent " + std::to_string(a), args,
                          options_.log_dir / ("agent_" + std::to_string(a) + ".log"),
                          child_env) < 0)
        return Error::io_error("cannot start agent " + std::to_string(a));
    }
    if (options_.hosts)
      if (auto st = launch::write_placement(
              options_.log_dir / "hosts.txt", *options_.hosts,
              std::vector<agent::NodeKind>(static_cast<size_t>(n_), agent::NodeKind::kProcess));
          !st)
        return st;
    channel::DdsHostOptions ho;
    ho.domain = lock_.domain();
    ho.profile = options_.profile;
    if (options_.hosts)
      ho.interface_address = options_.hosts->hosts[options_.hosts->channel_host].address;
    // Below the agents' own silence timeout, so that one dead agent does not make the others
    // give up on the channel while it waits for it.
    ho.barrier_timeout = std::chrono::milliseconds(std::min<int64_t>(
        options_.barrier_timeout_ms, static_cast<int64_t>(options_.timeout_s * 1000 / 4)));
    ho.discovery_timeout = std::chrono::duration<double>(options_.timeout_s);
    ho.run_id = run_id_;
    ho.security_dir = security_dir_;
    std::vector<int> ids(n_);
    for (int a = 0; a < n_; ++a) ids[a] = a;
    auto host = channel::DdsHost::connect(probe_, ids, ho, stop_);
    if (!host) return host.error();
    host_ = std::move(*host);
    for (int a = 0; a < n_; ++a)
      if (!host_->live(a))
        return Error::unavailable(
            "agent " + std::to_string(a) + " did not connect (see " +
            (options_.log_dir / ("agent_" + std::to_string(a) + ".log")).string() + ")");
    auto& p = host_->participant();
    auto wt =
        p.topic(agent::kPolicyWeightsTopic, TypeSupport(new tacc::dds::PolicyWeightsPubSubType()));
    auto xt = p.topic(agent::kExperienceTopic, TypeSupport(new tacc::dds::ExperiencePubSubType()));
    if (!wt || !xt) return (!wt ? wt.error() : xt.error());
    auto w = p.writer(*wt, agent::kWeightsWriterProfile);
    auto r = p.reader(*xt, agent::kExperienceReaderProfile, agent::node_partitions());
    if (!w || !r) return (!w ? w.error() : r.error());
    weights_ = *w;
    experience_ = *r;
    // Experience is volatile: every agent's writer must be matched before its first sample.
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(options_.timeout_s));
    SubscriptionMatchedStatus sm;
    while (experience_->get_subscription_matched_status(sm), sm.current_count < n_) {
      if (Clock::now() > end || (stop_ && stop_->load()))
        return Error::unavailable("only " + std::to_string(sm.current_count) + " of " +
                                  std::to_string(n_) + " agents' experience writers matched");
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return {};
  }

  Status publish_policy(const agent::GatePolicy& policy, uint64_t version) {
    if (version <= version_)
      return Error::invalid_argument("policy version " + std::to_string(version) +
                                     " is not above " + std::to_string(version_));
    const std::string bytes = policy.to_proto(version, "tacc_trainer").SerializeAsString();
    if (bytes.size() > agent::kMaxPolicyBytes)
      return Error::invalid_argument("the policy is " + std::to_string(bytes.size()) +
                                     " bytes; the PolicyWeights topic carries at most " +
                                     std::to_string(agent::kMaxPolicyBytes));
    tacc::dds::PolicyWeights w;
    w.run_id(run_id_);
    w.version(version);
    w.policy().assign(bytes.begin(), bytes.end());
    if (!weights_->write(&w)) return Error::unavailable("cannot publish policy weights");
    version_ = version;
    return {};
  }

  Result<EpisodeOutcome> run_episode(uint64_t seed, int episode_index, RewardKind reward) {
    if (version_ == 0) return Error::invalid_argument("no policy published yet");
    for (const launch::ChildExit& died : children_.poll())
      return Error::unavailable(died.describe() + "; the DDS swarm is incomplete (see " +
                                options_.log_dir.string() + ")");
    auto resolved = agent::resolve_scenario(file_, seed);
    if (!resolved) return resolved.error();
    scenario_.emplace(std::move(*resolved));
    const uint32_t episode = episode_++;
    if (auto st = host_->begin_episode(*scenario_, episode, seed, version_); !st) return st.error();
    for (int a = 0; a < n_; ++a)
      if (!host_->live(a))
        return Error::unavailable("agent " + std::to_string(a) + " was not ready for episode " +
                                  std::to_string(episode));
    std::vector<std::unique_ptr<channel::NodeHost>> hosts;
    hosts.push_back(std::make_unique<channel::BorrowedHost>(*host_));
    EpisodeOutcome out = run_environment(*scenario_, seed, std::move(hosts), reward);
    host_->end_episode();
    if (stop_ && stop_->load()) return Error::interrupted("interrupted");
    for (int a = 0; a < n_; ++a)
      if (!host_->live(a)) {
        std::string why = "stopped answering";
        // A dead one may take a moment to be reaped.
        if (auto died =
                children_.wait_for("agent " + std::to_string(a), std::chrono::milliseconds(200)))
          why = launch::describe_status(died->status);
        return Error::unavailable(
            "agent " + std::to_string(a) + " " + why + " during episode " +
            std::to_string(episode) + " (see " +
            (options_.log_dir / ("agent_" + std::to_string(a) + ".log")).string() + ")");
      }
    if (auto st = collect(episode, episode_index, &out); !st) return st.error();
    return out;
  }

  const ExperienceCounters& counters() const { return counters_; }
  int domain() const { return lock_.domain(); }
  uint64_t run_id() const { return run_id_; }
  int num_agents() const { return n_; }

 private:
  // Takes experience samples until every agent's episode end for `episode` has arrived.
  Status collect(uint32_t episode, int episode_index, EpisodeOutcome* out) {
    std::vector<std::vector<Decision>> per_agent(n_);
    std::vector<bool> ended(n_, false);
    bool complete = true;  // every announced decision arrived
    int open = n_;
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(options_.timeout_s));
    tacc::dds::Experience x;
    SampleInfo info;
    while (open > 0) {
      while (experience_->take_next_sample(&x, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        const int a = x.node();
        if (x.run_id() != run_id_ || a >= n_) {
          reject("a sample of another run or an unknown node " + std::to_string(a));
          continue;
        }
        // A node is pinned to one writer: the writer of its first sample that passes every check
        // (numbered 1, this episode and policy version, well formed). Samples of any other writer
        // are dropped, so a forged sample can take a node only by being first and flawless.
        if (writer_of_[a] == InstanceHandle_t()) {
          const bool fits = x.sequence_number() == next_sequence_[a] && x.episode() == episode &&
                            x.policy_version() == version_ &&
                            (x.kind() == agent::kExperienceEpisodeEnd ||
                             static_cast<bool>(agent::decision_from_wire(x)));
          if (!fits) {
            reject("agent " + std::to_string(a) +
                   ": a first sample that does not start its numbering or does not check");
            continue;
          }
          if (!host_->participant().from_node(info.publication_handle, a)) {
            reject("agent " + std::to_string(a) + ": a writer outside the agent's partition");
            continue;
          }
          writer_of_[a] = info.publication_handle;
        }
        if (writer_of_[a] != info.publication_handle) {
          reject("agent " + std::to_string(a) + ": a sample from another DDS writer");
          continue;
        }
        const uint64_t seq = x.sequence_number();
        if (seq < next_sequence_[a]) {
          ++counters_.repeats;
          continue;
        }
        if (seq > next_sequence_[a]) {
          counters_.gaps += static_cast<int64_t>(seq - next_sequence_[a]);
          log::warning("dds_actors", "agent %d: experience samples %llu-%llu never arrived", a,
                       static_cast<unsigned long long>(next_sequence_[a]),
                       static_cast<unsigned long long>(seq - 1));
        }
        next_sequence_[a] = seq + 1;
        if (x.episode() != episode || x.policy_version() != version_) {
          reject("agent " + std::to_string(a) + ": a sample of episode " +
                 std::to_string(x.episode()) + " with policy version " +
                 std::to_string(x.policy_version()) + " (expected episode " +
                 std::to_string(episode) + ", version " + std::to_string(version_) + ")");
          continue;
        }
        if (x.kind() == agent::kExperienceEpisodeEnd) {
          if (ended[a]) {
            reject("agent " + std::to_string(a) + ": a second episode end");
            continue;
          }
          ended[a] = true;
          --open;
          const int64_t announced = x.decisions();
          const int64_t got = static_cast<int64_t>(per_agent[a].size());
          if (announced != got) {
            complete = false;
            counters_.missing += std::max<int64_t>(0, announced - got);
            log::warning("dds_actors",
                         "agent %d: episode %u announced %lld decisions, %lld "
                         "arrived",
                         a, episode, static_cast<long long>(announced),
                         static_cast<long long>(got));
          }
          continue;
        }
        if (ended[a]) {
          reject("agent " + std::to_string(a) + ": a decision after its episode end");
          continue;
        }
        auto g = agent::decision_from_wire(x);
        if (!g) {
          reject("agent " + std::to_string(a) + ": " + g.error().message);
          continue;
        }
        Decision d;
        d.episode = episode_index;
        d.agent = a;
        d.frame = g->frame;
        d.observation = g->observation;
        d.action = g->action;
        d.log_prob = g->log_prob;
        d.cost = g->bytes;
        per_agent[a].push_back(d);
        ++counters_.decisions;
      }
      if (open == 0) break;
      if (Clock::now() > end || (stop_ && stop_->load())) {
        std::string which;
        for (int a = 0; a < n_; ++a)
          if (!ended[a]) which += " " + std::to_string(a);
        return Error::unavailable("episode " + std::to_string(episode) +
                                  ": no experience end from agents" + which + " within " +
                                  std::to_string(options_.timeout_s) + " s");
      }
      experience_->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 50'000'000));
    }
    if (complete) ++counters_.episodes;
    for (auto& v : per_agent) out->decisions.insert(out->decisions.end(), v.begin(), v.end());
    return {};
  }

  void reject(const std::string& why) {
    if (counters_.invalid++ < 20) log::warning("dds_actors", "dropped experience: %s", why.c_str());
  }

  idl::Scenario file_;
  agent::Scenario probe_;
  DdsActorOptions options_;
  const std::atomic<bool>* stop_;
  int n_;
  launch::DomainLock lock_;
  launch::Supervisor children_;
  uint64_t run_id_ = 0;
  std::unique_ptr<channel::DdsHost> host_;
  DataWriter* weights_ = nullptr;
  DataReader* experience_ = nullptr;
  uint64_t version_ = 0;
  uint32_t episode_ = 0;
  std::optional<agent::Scenario> scenario_;
  std::vector<uint64_t> next_sequence_;
  std::vector<InstanceHandle_t> writer_of_;
  std::string security_dir_;  // the run's DDS Security directory (removed at the end); empty: none
  ExperienceCounters counters_;
};

MachineLimits machine_limits() {
  MachineLimits m;
  std::ifstream meminfo("/proc/meminfo");
  for (std::string key; meminfo >> key;) {
    int64_t kb = 0;
    meminfo >> kb;
    if (key == "MemAvailable:") m.available_bytes = kb * 1024;
    meminfo.ignore(1 << 10, '\n');
  }
  rlimit r{};
  if (getrlimit(RLIMIT_NPROC, &r) == 0 && r.rlim_cur != RLIM_INFINITY)
    m.user_threads = static_cast<int64_t>(r.rlim_cur);
  return m;
}

Status check_swarm_capacity(int swarms, int agents, const MachineLimits& limits) {
  const int64_t processes = static_cast<int64_t>(swarms) * agents;
  const std::string head = "--swarms " + std::to_string(swarms) + ": " +
                           std::to_string(processes) + " agent processes (" +
                           std::to_string(agents) + " per swarm) need ";
  const int64_t bytes = processes * kAgentPrivateBytes;
  if (limits.available_bytes > 0 && bytes > limits.available_bytes / 2)
    return Error::invalid_argument(
        head + "about " + std::to_string(bytes >> 20) + " MB (" +
        std::to_string(kAgentPrivateBytes >> 20) + " MB each), more than half of the " +
        std::to_string(limits.available_bytes >> 20) + " MB this machine has available");
  const int64_t threads = processes * kAgentThreads;
  if (limits.user_threads > 0 && threads > limits.user_threads / 2)
    return Error::invalid_argument(head + std::to_string(threads) + " threads (" +
                                   std::to_string(kAgentThreads) +
                                   " each), more than half of the user's limit of " +
                                   std::to_string(limits.user_threads) + " (ulimit -u)");
  return {};
}

std::vector<std::string> local_ipv4_addresses() {
  std::vector<std::string> out;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return out;
  for (const ifaddrs* i = list; i; i = i->ifa_next) {
    if (!i->ifa_addr || i->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN] = {};
    const auto* in = reinterpret_cast<const sockaddr_in*>(i->ifa_addr);
    if (inet_ntop(AF_INET, &in->sin_addr, text, sizeof text)) out.emplace_back(text);
  }
  freeifaddrs(list);
  return out;
}

Status check_trainer_hosts(const std::string& path, const launch::HostsFile& hosts,
                           const std::vector<std::string>& local_addresses, int swarms) {
  for (int h = 0; h < static_cast<int>(hosts.hosts.size()); ++h)
    for (int s : hosts.hosts[h].swarms)
      if (s >= swarms)
        return Error::invalid_argument(
            "--hosts: " + path + ": hosts[" + std::to_string(h) + "] (" + hosts.hosts[h].name +
            ").swarms: swarm " + std::to_string(s) + " is not one of the run's (--swarms " +
            std::to_string(swarms) + ": 0 to " + std::to_string(swarms - 1) + ")");
  const launch::Host& ch = hosts.hosts[hosts.channel_host];
  const std::string where =
      "--hosts: " + path + ": hosts[" + std::to_string(hosts.channel_host) + "] (" + ch.name + "): ";
  if (!ch.prefix.empty())
    return Error::invalid_argument(
        where + "the channel host is where tacc_trainer runs (each swarm's channel is inside it), "
                "so it has no prefix");
  if (std::find(local_addresses.begin(), local_addresses.end(), ch.address) ==
      local_addresses.end())
    return Error::invalid_argument(where + "the channel host is where tacc_trainer runs, but " +
                                   ch.address + " is not an address of this machine");
  return {};
}

DdsActorLearner::DdsActorLearner(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DdsActorLearner::~DdsActorLearner() = default;

Result<std::unique_ptr<DdsActorLearner>> DdsActorLearner::start(const idl::Scenario& file,
                                                                uint64_t probe_seed,
                                                                const DdsActorOptions& options,
                                                                const std::atomic<bool>* stop) {
  auto probe = agent::resolve_scenario(file, probe_seed);
  if (!probe) return probe.error();
  auto impl = std::make_unique<Impl>(file, std::move(*probe), options, stop);
  if (auto st = impl->start(); !st) return st.error();
  return std::unique_ptr<DdsActorLearner>(new DdsActorLearner(std::move(impl)));
}

Status DdsActorLearner::publish_policy(const agent::GatePolicy& policy, uint64_t version) {
  return impl_->publish_policy(policy, version);
}
Result<EpisodeOutcome> DdsActorLearner::run_episode(uint64_t seed, int episode_index,
                                                    RewardKind reward) {
  return impl_->run_episode(seed, episode_index, reward);
}
const ExperienceCounters& DdsActorLearner::counters() const { return impl_->counters(); }
int DdsActorLearner::domain() const { return impl_->domain(); }
uint64_t DdsActorLearner::run_id() const { return impl_->run_id(); }
int DdsActorLearner::num_agents() const { return impl_->num_agents(); }

}  // namespace tacc::trainer
