// The actor-learner deployment of training (tacc_trainer --mode dds): the trainer hosts the
// environment (the frame engine and TDMA channel, whose ground truth gives the shared reward) and
// talks over DDS to one tacc_agent process per UAV, which it starts on a DDS domain of its own.
//  - weights: the trainer publishes versioned PolicyWeights (reliable, transient-local: a late
//    joiner gets the latest); each episode start names the version it needs, and the agents swap
//    to it between episodes;
//  - experience: every agent publishes each gate decision (reliable, keep-all), numbered from 1,
//    and an episode end with the episode's count. The trainer checks the numbering: gaps,
//    repeats, malformed samples and decisions an episode end announced but that never came are
//    counted and reported, never silently dropped.
// Given the same seed and policy, an episode gives the same experience as the in-process
// environment (run_episode), decision by decision.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agent/common/status.hpp"
#include "agent/gate/gate_policy.hpp"
#include "agent/scenario/scenario.hpp"
#include "launch/run/hosts_file.hpp"
#include "trainer/env/inprocess.hpp"

namespace tacc::trainer {

struct DdsActorOptions {
  std::string scenario_path;        // the file the agents load (made absolute)
  std::filesystem::path log_dir;    // agent_N.log for every agent
  std::string profile;              // DDS participant profile file; empty: loopback-only default
  int domain = -1;                  // -1: a free one (held by a lock file)
  double timeout_s = 60.0;          // discovery, episode set-up, experience arrival
  int barrier_timeout_ms = 10'000;  // per frame
  bool greedy = false;              // agents take the more likely action
  // DDS Security (agent/dds/security.hpp): a per-run CA, certificates and permissions in a
  // temporary directory (removed at the end; with `hosts`, log_dir/security, kept for the other
  // hosts); the learner holds the channel's identity.
  bool security = false;
  // tacc_trainer --hosts (launch/run/hosts_file.hpp, check_trainer_hosts): agent a runs on
  // hosts->host_of[a] (the swarm's placement, launch::for_swarm) through that host's prefix,
  // with --interface and --server; the channel host is this machine, whose address the
  // learner's participant binds (the swarm's discovery server, ADDR:7100+D). Empty: every agent
  // here, on loopback.
  std::optional<launch::HostsFile> hosts;
};

// What tacc_trainer adds to parse_hosts_file's checks of a hosts file (`path`, named in the
// errors): the channel host is the trainer's own machine (a swarm's channel is inside the
// trainer), so it has no prefix and `address` is one of `local_addresses` (this machine's IPv4
// addresses; local_ipv4_addresses()), and every host's `swarms` are of the run's `swarms`.
// kInvalidArgument "--hosts: PATH: hosts[i] (NAME): ...".
Status check_trainer_hosts(const std::string& path, const launch::HostsFile& hosts,
                           const std::vector<std::string>& local_addresses, int swarms = 1);
std::vector<std::string> local_ipv4_addresses();

struct ExperienceCounters {
  int64_t decisions = 0;  // decision samples accepted
  int64_t gaps = 0;       // sequence numbers that never arrived
  int64_t repeats = 0;    // sequence numbers seen before (dropped)
  int64_t invalid = 0;    // malformed, foreign, stale or mis-numbered samples (dropped)
  int64_t missing = 0;    // decisions an episode end announced that did not arrive (a lost
                          // decision sample is also a gap: two views of one loss)
  int64_t episodes = 0;   // episodes whose experience was complete
};

// What a machine gives a run of several swarms (tacc_trainer --swarms K), and what one agent
// process takes of it, measured on the SAR swarm's tacc_agent over loopback UDP: 7.3 MB private
// memory (RssAnon; the 19 MB of mapped files are shared), 5 threads, 14 file descriptors.
struct MachineLimits {
  int64_t available_bytes = 0;  // /proc/meminfo's MemAvailable; 0: unknown
  int64_t user_threads = 0;     // RLIMIT_NPROC (threads of the user); 0: unlimited or unknown
};
inline constexpr int64_t kAgentPrivateBytes = 8 << 20;
inline constexpr int kAgentThreads = 5;
MachineLimits machine_limits();
// Whether `swarms` swarms of `agents` agent processes fit `limits`: their private memory within
// half the available memory (the rest for the trainer and everything else), their threads within
// half the user's thread limit. Errors: invalid argument naming the limit ("--swarms 64: 1920
// agent processes (30 per swarm) need about 15360 MB (8 MB each), more than half of the 22554 MB
// this machine has available").
Status check_swarm_capacity(int swarms, int agents, const MachineLimits& limits);

class DdsActorLearner {
 public:
  // Starts the agent processes and waits for them (options.timeout_s).
  static Result<std::unique_ptr<DdsActorLearner>> start(const idl::Scenario& file,
                                                        uint64_t probe_seed,
                                                        const DdsActorOptions& options,
                                                        const std::atomic<bool>* stop = nullptr);
  ~DdsActorLearner();  // shuts the agents down (and kills those that do not go)

  // Publishes `policy` as PolicyWeights `version` (greater than the last one).
  Status publish_policy(const agent::GatePolicy& policy, uint64_t version);
  // One episode with the last published policy; decisions from the agents' experience samples.
  Result<EpisodeOutcome> run_episode(uint64_t episode_seed, int episode_index, RewardKind reward);
  const ExperienceCounters& counters() const;
  int domain() const;
  uint64_t run_id() const;  // every sample of this deployment carries it
  int num_agents() const;

  class Impl;

 private:
  explicit DdsActorLearner(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace tacc::trainer
