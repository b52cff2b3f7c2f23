// The trainer's actor-learner deployment over DDS, with real tacc_agent processes on loopback.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "agent/dds/contract.hpp"
#include "agent/dds/dds_participant.hpp"
#include "agent/dds/dds_wire.hpp"
#include "agent/scenario/scenario.hpp"
#include "idl/dds/tacc_ddsPubSubTypes.h"
#include "process_util.hpp"
#include "tests/integration/training_runs.hpp"
#include "trainer/dds/dds_actors.hpp"
#include "trainer/env/inprocess.hpp"
#include "trainer/training/checkpoint.hpp"
#include "trainer/training/episode_source.hpp"

namespace {

namespace fs = std::filesystem;
using tacc::testing::read_file;
using tacc::testing::run_command;

using tacc::testing::kBin;
using tacc::testing::kSar;

// tacc_agent processes still running on DDS domain `d` (each run holds a domain of its own; the
// trainer tells its agents in their environment, not on their command lines).
std::vector<pid_t> agents_of_domain(int d) {
  return tacc::testing::processes_with({"/tacc_agent "}, "TACC_DDS_DOMAIN=" + std::to_string(d));
}
int agents_on_domain(int d) { return static_cast<int>(agents_of_domain(d).size()); }

// The domain tacc_trainer reported ("... agent processes on DDS domain D ..."), the first one
// after `from`.
int domain_in(const std::string& output, size_t from = 0) {
  const auto at = output.find("on DDS domain ", from);
  return at == std::string::npos ? -1 : std::atoi(output.c_str() + at + 14);
}
// The domain of swarm `s` ("tacc_trainer: swarm S: N agent processes on DDS domain D").
int swarm_domain_in(const std::string& output, int s) {
  const auto at = output.find("tacc_trainer: swarm " + std::to_string(s) + ": ");
  return at == std::string::npos ? -1 : domain_in(output, at);
}

using tacc::testing::rows_without_clocks;

class DdsTraining : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("tacc_dds_training_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    shm_before_ = tacc::testing::dds_shm_snapshot();
  }
  void TearDown() override {
    fs::remove_all(root_);
    for (const auto& e : tacc::testing::dds_shm_left(shm_before_))
      ADD_FAILURE() << "/dev/shm/" << e << " left";
  }
  // The SAR swarm as agent processes, logs under root_/logs.
  tacc::Result<std::unique_ptr<tacc::trainer::DdsActorLearner>> start_actors(
      const tacc::idl::Scenario& file) {
    tacc::trainer::DdsActorOptions o;
    o.scenario_path = kSar;
    o.log_dir = root_ / "logs";
    o.timeout_s = 30;
    return tacc::trainer::DdsActorLearner::start(file, 1, o);
  }
  fs::path root_;
  std::set<std::string> shm_before_;
};

void expect_same_experience(const tacc::trainer::EpisodeOutcome& dds,
                            const tacc::trainer::EpisodeOutcome& local) {
  ASSERT_EQ(dds.decisions.size(), local.decisions.size());
  ASSERT_FALSE(local.decisions.empty());
  for (size_t i = 0; i < local.decisions.size(); ++i) {
    const auto& a = dds.decisions[i];
    const auto& b = local.decisions[i];
    ASSERT_EQ(a.agent, b.agent) << i;
    ASSERT_EQ(a.frame, b.frame) << i;
    ASSERT_EQ(a.episode, b.episode) << i;
    ASSERT_EQ(a.action, b.action) << i;
    ASSERT_EQ(a.log_prob, b.log_prob) << i;  // exact: the same computation on the same inputs
    ASSERT_EQ(a.cost, b.cost) << i;
    for (int k = 0; k < tacc::agent::kObservationSize; ++k)
      ASSERT_EQ(a.observation(k), b.observation(k)) << i << " feature " << k;
  }
  EXPECT_EQ(dds.reward, local.reward);
  EXPECT_EQ(dds.convergence_frame, local.convergence_frame);
  EXPECT_EQ(dds.bytes_per_frame, local.bytes_per_frame);
  EXPECT_EQ(dds.total_reward, local.total_reward);
}

TEST_F(DdsTraining, ExperienceOverDdsEqualsInProcessForTheSameSeedAndPolicy) {
  auto file = tacc::agent::load_scenario_file(kSar);
  ASSERT_TRUE(file) << file.error().message;
  auto actors = start_actors(*file);
  ASSERT_TRUE(actors) << actors.error().message;
  const auto p1 = tacc::agent::GatePolicy::initial({tacc::agent::kObservationSize, 16, 2}, 11);
  const auto p2 = tacc::agent::GatePolicy::initial({tacc::agent::kObservationSize, 16, 2}, 12);
  using tacc::trainer::RewardKind;
  ASSERT_TRUE((*actors)->publish_policy(p1, 1));
  EXPECT_FALSE((*actors)->publish_policy(p1, 1));  // versions only go up
  int64_t decisions = 0;
  for (int e = 0; e < 2; ++e) {
    const uint64_t seed = 5001 + e;
    auto dds = (*actors)->run_episode(seed, e, RewardKind::kConflicts);
    ASSERT_TRUE(dds) << dds.error().message;
    const auto local =
        tacc::trainer::run_episode(*file, seed, p1, false, e, RewardKind::kConflicts);
    expect_same_experience(*dds, local);
    decisions += static_cast<int64_t>(local.decisions.size());
  }
  // The agents swap to the new weights between episodes.
  ASSERT_TRUE((*actors)->publish_policy(p2, 2));
  auto dds = (*actors)->run_episode(5003, 0, RewardKind::kEq3);
  ASSERT_TRUE(dds) << dds.error().message;
  const auto local = tacc::trainer::run_episode(*file, 5003, p2, false, 0, RewardKind::kEq3);
  expect_same_experience(*dds, local);
  const auto under_p1 = tacc::trainer::run_episode(*file, 5003, p1, false, 0, RewardKind::kEq3);
  bool differs = under_p1.decisions.size() != local.decisions.size();
  for (size_t i = 0; !differs && i < local.decisions.size(); ++i)
    differs = under_p1.decisions[i].log_prob != local.decisions[i].log_prob;
  EXPECT_TRUE(differs) << "the two policies should not act alike";
  decisions += static_cast<int64_t>(local.decisions.size());

  const auto& c = (*actors)->counters();
  EXPECT_EQ(c.decisions, decisions);
  EXPECT_EQ(c.episodes, 3);
  EXPECT_EQ(c.gaps, 0);
  EXPECT_EQ(c.missing, 0);
  EXPECT_EQ(c.repeats, 0);
  EXPECT_EQ(c.invalid, 0);
  const int domain = (*actors)->domain();
  EXPECT_EQ(agents_on_domain(domain), 10);
  actors->reset();  // shuts the agents down
  EXPECT_EQ(agents_on_domain(domain), 0);
}

// A faulty or hostile participant on the training domain: experience samples forged for a real
// node from another writer, for an unknown node, from another run, and corrupted policy weights
// with a higher version. The trainer drops and counts the samples, the agents refuse the weights,
// and the next episode is still the in-process one.
TEST_F(DdsTraining, HostileExperienceAndWeightsAreRefusedAndChangeNothing) {
  using namespace eprosima::fastdds::dds;
  auto file = tacc::agent::load_scenario_file(kSar);
  ASSERT_TRUE(file) << file.error().message;
  auto actors = start_actors(*file);
  ASSERT_TRUE(actors) << actors.error().message;
  const auto p1 = tacc::agent::GatePolicy::initial({tacc::agent::kObservationSize, 16, 2}, 21);
  const auto p2 = tacc::agent::GatePolicy::initial({tacc::agent::kObservationSize, 16, 2}, 22);
  using tacc::trainer::RewardKind;
  ASSERT_TRUE((*actors)->publish_policy(p1, 1));
  tacc::agent::DdsConfig config;  // a client of the run's discovery server, the trainer
  config.domain = (*actors)->domain();
  auto intruder = tacc::agent::DdsParticipant::create(config, "tacc_test_intruder");
  ASSERT_TRUE(intruder) << intruder.error().message;
  auto xt = (*intruder)->topic(tacc::agent::kExperienceTopic,
                               TypeSupport(new tacc::dds::ExperiencePubSubType()));
  auto wt = (*intruder)->topic(tacc::agent::kPolicyWeightsTopic,
                               TypeSupport(new tacc::dds::PolicyWeightsPubSubType()));
  ASSERT_TRUE(xt && wt);
  // In node 3's partition (without DDS Security anyone may publish there), any node id it likes.
  auto xw =
      (*intruder)->writer(*xt, tacc::agent::kFrameWriterProfile, tacc::agent::node_partition(3));
  auto ww = (*intruder)->writer(*wt, tacc::agent::kWeightsWriterProfile);
  ASSERT_TRUE(xw && ww);
  PublicationMatchedStatus pm;
  for (int i = 0; i < 400 && ((*xw)->get_publication_matched_status(pm), pm.current_count < 1); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GE(pm.current_count, 1);
  for (int i = 0; i < 400 && ((*ww)->get_publication_matched_status(pm), pm.current_count < 10);
       ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(pm.current_count, 10);
  // Before any genuine sample: forgeries that do not start a node's numbering (node 3, sample
  // 1000) or name another episode (node 5, sample 1 of episode 7) must not take the node.
  {
    tacc::dds::Experience early;
    early.run_id((*actors)->run_id());
    early.kind(tacc::agent::kExperienceDecision);
    early.frame(5);
    early.policy_version(1);
    early.observation(std::vector<double>(tacc::agent::kObservationSize, 0.5));
    early.node(3);
    early.sequence_number(1000);
    (*xw)->write(&early);
    early.node(5);
    early.sequence_number(1);
    early.episode(7);
    (*xw)->write(&early);
    (*xw)->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
  }
  auto first = (*actors)->run_episode(6001, 0, RewardKind::kConflicts);
  ASSERT_TRUE(first) << first.error().message;  // every real writer is pinned now
  expect_same_experience(
      *first, tacc::trainer::run_episode(*file, 6001, p1, false, 0, RewardKind::kConflicts));
  // Corrupted weights, version 99: every agent must refuse them and keep what it has.
  std::string bytes = p2.to_proto(99, "intruder").SerializeAsString();
  bytes[bytes.size() / 2] ^= 0x44;
  tacc::dds::PolicyWeights w;
  w.run_id((*actors)->run_id());  // it knows the run: only the checks stand in its way
  w.version(99);
  w.policy().assign(bytes.begin(), bytes.end());
  (*ww)->write(&w);
  // Experience: a real node's identity from another writer, an unknown node, a garbage
  // observation for a real node.
  tacc::dds::Experience x;
  x.run_id((*actors)->run_id());
  x.kind(tacc::agent::kExperienceDecision);
  x.frame(5);
  x.observation(std::vector<double>(tacc::agent::kObservationSize, 0.5));
  for (uint16_t node : {3, 999, 7}) {
    x.node(node);
    x.sequence_number(1000);
    if (node == 7) x.observation(std::vector<double>(3, 1e9));
    (*xw)->write(&x);
  }
  (*xw)->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
  (*ww)->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));

  // The agents meet the corrupted weights at the next episode start: they must keep version 1.
  auto dds = (*actors)->run_episode(6002, 1, RewardKind::kConflicts);
  ASSERT_TRUE(dds) << dds.error().message;
  expect_same_experience(
      *dds, tacc::trainer::run_episode(*file, 6002, p1, false, 1, RewardKind::kConflicts));
  // And the trainer's next version still gets through.
  ASSERT_TRUE((*actors)->publish_policy(p2, 2));
  dds = (*actors)->run_episode(6003, 2, RewardKind::kConflicts);
  ASSERT_TRUE(dds) << dds.error().message;
  expect_same_experience(
      *dds, tacc::trainer::run_episode(*file, 6003, p2, false, 2, RewardKind::kConflicts));
  const auto& c = (*actors)->counters();
  EXPECT_GE(c.invalid, 5);
  EXPECT_EQ(c.gaps, 0);
  EXPECT_EQ(c.missing, 0);
  intruder->reset();
  actors->reset();
  int refused = 0;
  for (int a = 0; a < 10; ++a)
    refused +=
        read_file(root_ / "logs" / ("agent_" + std::to_string(a) + ".log")).find("version 99") !=
        std::string::npos;
  EXPECT_EQ(refused, 10);
}

TEST_F(DdsTraining, TrainerDdsModeWritesItsCurveAndReportsNoGaps) {
  const fs::path dir = root_ / "run";
  auto r = run_command({kBin + "/tacc_trainer", "--mode", "dds", "--scenario", kSar, "--iterations",
                        "2", "--episodes-per-iteration", "2", "--reward", "conflicts", "--out",
                        dir.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("0 gaps, 0 missing, 0 repeats, 0 invalid"), std::string::npos)
      << r.output;
  std::stringstream csv(tacc::testing::without_comments(read_file(dir / "training.csv")));
  std::string header, line;
  std::getline(csv, header);
  EXPECT_NE(header.find("experience_gaps,experience_missing,experience_invalid"),
            std::string::npos);
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    EXPECT_EQ(line.substr(line.size() - 6), ",0,0,0") << line;
  }
  EXPECT_EQ(rows, 2);
  EXPECT_TRUE(fs::exists(dir / "policy.pb"));
  EXPECT_TRUE(fs::exists(dir / "logs" / "agent_9.log"));
  ASSERT_GT(domain_in(r.output), 0) << r.output;
  EXPECT_EQ(agents_on_domain(domain_in(r.output)), 0);
}

// --swarms K: K swarms in parallel, episode e of each iteration on swarm e mod K with seed
// training_episode_seed(seed, iteration, e): the run is the in-process one with the same episodes
// per iteration, row for row and weight for weight, and so are the one-swarm run and the secured
// two-swarm run. A small swarm
// (4 UAVs, 8 tasks of the SAR scenario) keeps the three runs short.
TEST_F(DdsTraining, TwoSwarmsTrainAsTheInProcessRunWithTheSameSeedsAndNoGaps) {
  const fs::path small = root_ / "sar_4uav_8tasks.json";
  ASSERT_NO_FATAL_FAILURE(tacc::testing::write_small_sar(small));
  const std::vector<std::string> common{kBin + "/tacc_trainer", "--scenario", small.string(),
                                        "--iterations", "2", "--episodes-per-iteration", "4",
                                        "--seed", "7", "--quiet"};
  const fs::path local = root_ / "inprocess", one = root_ / "one", two = root_ / "two",
                 secured = root_ / "secured";
  auto r0 = run_command(tacc::testing::with(common, {"--out", local.string()}));
  ASSERT_EQ(r0.exit_code, 0) << r0.output;
  auto r1 = run_command(tacc::testing::with(common, {"--mode", "dds", "--out", one.string()}));
  ASSERT_EQ(r1.exit_code, 0) << r1.output;
  auto r2 = run_command(
      tacc::testing::with(common, {"--mode", "dds", "--swarms", "2", "--out", two.string()}));
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  // Secured: each swarm its own CA and permissions for its domain.
  auto r3 = run_command(tacc::testing::with(common, {"--mode", "dds", "--swarms", "2", "--security",
                                                     "on", "--out", secured.string()}));
  ASSERT_EQ(r3.exit_code, 0) << r3.output;
  EXPECT_NE(r3.output.find("; 0 gaps, 0 missing, 0 repeats, 0 invalid (2 swarms)"),
            std::string::npos)
      << r3.output;
  for (int s = 0; s < 2; ++s) {
    const int domain = swarm_domain_in(r3.output, s);
    ASSERT_GT(domain, 0) << r3.output;
    EXPECT_EQ(agents_on_domain(domain), 0);
  }

  // The accounting: no loss in total or in either swarm.
  EXPECT_NE(r2.output.find("experience over DDS: "), std::string::npos) << r2.output;
  EXPECT_NE(r2.output.find("; 0 gaps, 0 missing, 0 repeats, 0 invalid (2 swarms)"),
            std::string::npos)
      << r2.output;
  const int d0 = swarm_domain_in(r2.output, 0), d1 = swarm_domain_in(r2.output, 1);
  ASSERT_GT(d0, 0) << r2.output;
  ASSERT_GT(d1, 0) << r2.output;
  EXPECT_NE(d0, d1);
  for (int s = 0; s < 2; ++s) {
    const std::string line = "  swarm " + std::to_string(s) + " (DDS domain " +
                             std::to_string(s == 0 ? d0 : d1) + "): ";
    const auto at = r2.output.find(line);
    ASSERT_NE(at, std::string::npos) << r2.output;
    EXPECT_NE(r2.output.find("in 4 episodes; 0 gaps, 0 missing, 0 repeats, 0 invalid", at),
              std::string::npos)
        << r2.output;
    EXPECT_TRUE(fs::exists(two / "logs" / ("swarm_" + std::to_string(s)) / "agent_3.log"));
  }
  const auto swarm_rows = tacc::testing::csv_lines(read_file(two / "swarms.csv"));
  ASSERT_EQ(swarm_rows.size(), 5u) << read_file(two / "swarms.csv");
  EXPECT_EQ(swarm_rows[0] + "\n", tacc::trainer::kSwarmsCsvHeader);
  for (size_t i = 1; i < swarm_rows.size(); ++i) {
    const int s = static_cast<int>((i - 1) % 2);
    const std::string head = std::to_string((i + 1) / 2) + "," + std::to_string(s) + "," +
                             std::to_string(s == 0 ? d0 : d1) + "," + std::to_string((i + 1) / 2 * 2) +
                             ",";
    EXPECT_EQ(swarm_rows[i].rfind(head, 0), 0u) << swarm_rows[i] << " vs " << head;
    EXPECT_EQ(swarm_rows[i].substr(swarm_rows[i].size() - 8), ",0,0,0,0") << swarm_rows[i];
  }
  EXPECT_FALSE(fs::exists(one / "swarms.csv"));  // one swarm: as before
  EXPECT_EQ(agents_on_domain(d0), 0);
  EXPECT_EQ(agents_on_domain(d1), 0);

  // The same run three ways: every metric of every iteration, and the learner's weights.
  const auto expected = rows_without_clocks(local / "training.csv");
  ASSERT_EQ(expected.size(), 3u);
  EXPECT_EQ(rows_without_clocks(one / "training.csv"), expected);
  EXPECT_EQ(rows_without_clocks(two / "training.csv"), expected);
  auto c0 = tacc::trainer::Checkpoint::load(local / "checkpoint.pb");
  ASSERT_TRUE(c0) << c0.error().message;
  EXPECT_EQ(rows_without_clocks(secured / "training.csv"), expected);
  for (const fs::path& dir : {one, two, secured}) tacc::testing::expect_same_learner(dir, *c0);
}

TEST_F(DdsTraining, SwarmsFlagErrorsAreBadInput) {
  const std::vector<std::string> base{kBin + "/tacc_trainer", "--scenario", kSar, "--iterations",
                                      "1", "--out", (root_ / "bad").string()};
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--mode", "dds", "--swarms", "0"}, "--swarms: must be in [1, 64]"},
      {{"--mode", "dds", "--swarms", "two"}, "--swarms: not an integer: 'two'"},
      {{"--mode", "dds", "--swarms", "65", "--episodes-per-iteration", "64"},
       "--swarms: must be in [1, 64]"},
      {{"--swarms", "2"}, "--swarms is for --mode dds"},
      {{"--mode", "dds", "--swarms", "5"},
       "--swarms: 5 swarms for 4 episodes per iteration would leave swarms idle"},
      {{"--mode", "dds", "--swarms", "3", "--domain", "231"},
       "--swarms: 3 swarms from --domain 231 need domains up to 233, above 232"}};
  for (const auto& [more, message] : cases) {
    auto r = run_command(tacc::testing::with(base, more));
    EXPECT_EQ(r.exit_code, 2) << tacc::testing::command_line(more) << "\n" << r.output;
    EXPECT_NE(r.output.find("tacc_trainer: " + message), std::string::npos)
        << tacc::testing::command_line(more) << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(root_ / "bad" / "logs"));  // no swarm was started
  // Resuming, the checkpoint's episodes per iteration bound K, before the run's files change.
  const fs::path run = root_ / "resumed";
  auto r = run_command({kBin + "/tacc_trainer", "--scenario", kSar, "--iterations", "1",
                        "--episodes-per-iteration", "2", "--quiet", "--out", run.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = read_file(run / "training.csv");
  r = run_command({kBin + "/tacc_trainer", "--mode", "dds", "--swarms", "3", "--resume",
                   "--iterations", "2", "--out", run.string()});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("tacc_trainer: --swarms: 3 swarms for 2 episodes per iteration would "
                          "leave swarms idle"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(read_file(run / "training.csv"), csv);
  EXPECT_FALSE(fs::exists(run / "logs"));
}

TEST(SwarmCapacity, TooManyAgentProcessesForTheMachineAreRefusedNamingTheLimit) {
  using tacc::trainer::check_swarm_capacity;
  tacc::trainer::MachineLimits m;
  m.available_bytes = int64_t{1} << 30;  // 1 GiB: 64 agent processes at 8 MB fit in half
  m.user_threads = 1000;                 // 100 agent processes at 5 threads fit in half
  EXPECT_TRUE(check_swarm_capacity(6, 10, m).ok());
  const tacc::Status memory = check_swarm_capacity(7, 10, m);
  ASSERT_FALSE(memory.ok());
  EXPECT_EQ(exit_code(memory.error()), 2);
  EXPECT_EQ(memory.message(),
            "--swarms 7: 70 agent processes (10 per swarm) need about 560 MB (8 MB each), more "
            "than half of the 1024 MB this machine has available");
  m.available_bytes = 0;  // unknown: not checked
  EXPECT_TRUE(check_swarm_capacity(10, 10, m).ok());
  const tacc::Status threads = check_swarm_capacity(11, 10, m);
  ASSERT_FALSE(threads.ok());
  EXPECT_EQ(threads.message(),
            "--swarms 11: 110 agent processes (10 per swarm) need 550 threads (5 each), more than "
            "half of the user's limit of 1000 (ulimit -u)");
  EXPECT_TRUE(check_swarm_capacity(64, 30, tacc::trainer::MachineLimits{}).ok());
}

// Resuming with more swarms than the machine holds (here: its thread limit, lowered to 60 for
// the trainer by prlimit; 2 swarms x 10 agents x 5 threads is above half of it) is refused before
// the run's files are touched: training.csv byte for byte as it was, however often retried.
TEST_F(DdsTraining, AResumeRefusedForCapacityLeavesTheRunsFilesAsTheyWere) {
  if (!fs::exists("/usr/bin/prlimit")) GTEST_SKIP() << "no /usr/bin/prlimit (util-linux)";
  const fs::path run = root_ / "capacity";
  auto r = run_command({kBin + "/tacc_trainer", "--scenario", kSar, "--iterations", "1",
                        "--episodes-per-iteration", "2", "--quiet", "--out", run.string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string csv = read_file(run / "training.csv");
  for (int attempt = 0; attempt < 2; ++attempt) {
    r = run_command({"/usr/bin/prlimit", "--nproc=60", kBin + "/tacc_trainer", "--mode", "dds",
                     "--swarms", "2", "--resume", "--iterations", "2", "--out", run.string()});
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("tacc_trainer: --swarms 2: 20 agent processes (10 per swarm) need "
                            "100 threads (5 each), more than half of the user's limit of 60 "
                            "(ulimit -u)"),
              std::string::npos)
        << r.output;
    EXPECT_EQ(read_file(run / "training.csv"), csv);
  }
  EXPECT_FALSE(fs::exists(run / "logs"));
  EXPECT_FALSE(fs::exists(run / "swarms.csv"));
}

// The README's figures for this machine: 23,096,192 kB of MemAvailable, ulimit -u 96,345.
TEST(SwarmCapacity, ThirtyAgentsFitFortySixSwarmsInHalfOfTwentyTwoGigabytes) {
  using tacc::trainer::check_swarm_capacity;
  tacc::trainer::MachineLimits m;
  m.available_bytes = int64_t{23'096'192} * 1024;
  m.user_threads = 96'345;
  EXPECT_TRUE(check_swarm_capacity(46, 30, m).ok());
  EXPECT_EQ(check_swarm_capacity(47, 30, m).message(),
            "--swarms 47: 1410 agent processes (30 per swarm) need about 11280 MB (8 MB each), "
            "more than half of the 22554 MB this machine has available");
  const tacc::Status k64 = check_swarm_capacity(64, 30, m);
  ASSERT_FALSE(k64.ok());
  EXPECT_EQ(exit_code(k64.error()), 2);
  EXPECT_EQ(k64.message(),
            "--swarms 64: 1920 agent processes (30 per swarm) need about 15360 MB (8 MB each), "
            "more than half of the 22554 MB this machine has available");
  EXPECT_TRUE(check_swarm_capacity(64, 22, m).ok());
  EXPECT_FALSE(check_swarm_capacity(64, 23, m).ok());
  m.available_bytes = 0;  // the threads alone: 64 x 30 x 5 = 9600 of 48172
  EXPECT_TRUE(check_swarm_capacity(64, 30, m).ok());
}

TEST_F(DdsTraining, AgentKilledDuringTrainingIsNamedAndNothingIsLeftRunning) {
  const fs::path dir = root_ / "killed";
  const fs::path log = root_ / "killed.log";
  std::thread killer([&] {
    // Kill agent 4 once the run is under way (its first iteration is written). A loaded machine
    // can take long to get there: up to 100 s (the command's own timeout is 120 s).
    for (int i = 0; i < 2000; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const int d = domain_in(read_file(log));
      if (d > 0 && fs::exists(dir / "training.csv")) {
        for (pid_t pid : tacc::testing::processes_with({"/tacc_agent --node 4 "},
                                                       "TACC_DDS_DOMAIN=" + std::to_string(d)))
          kill(pid, SIGKILL);
        return;
      }
    }
  });
  auto r = run_command(
      {kBin + "/tacc_trainer", "--mode", "dds", "--scenario", kSar, "--iterations", "200",
       "--episodes-per-iteration", "2", "--dds-timeout-s", "5", "--out", dir.string()},
      log);  // the output goes to `log` as it comes (the killer reads it)
  killer.join();
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("agent 4"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "checkpoint.pb"));
  ASSERT_GT(domain_in(r.output), 0) << r.output;
  EXPECT_EQ(agents_on_domain(domain_in(r.output)), 0);
}

// With two swarms, an agent of swarm 1 killed mid-run: the run names the swarm and the agent,
// checkpoints, exits 1, and no agent of either swarm is left.
TEST_F(DdsTraining, AnAgentKilledInOneOfTwoSwarmsIsNamedAndBothSwarmsGo) {
  const fs::path dir = root_ / "killed2";
  const fs::path log = root_ / "killed2.log";
  std::atomic<bool> ended{false};  // the trainer has exited (a start-up failure under load)
  std::thread killer([&] {
    for (int i = 0; i < 2000 && !ended; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const int d = swarm_domain_in(read_file(log), 1);
      if (d > 0 && fs::exists(dir / "training.csv")) {
        for (pid_t pid : tacc::testing::processes_with({"/tacc_agent --node 4 "},
                                                       "TACC_DDS_DOMAIN=" + std::to_string(d)))
          kill(pid, SIGKILL);
        return;
      }
    }
  });
  auto r = run_command({kBin + "/tacc_trainer", "--mode", "dds", "--swarms", "2", "--scenario",
                        kSar, "--iterations", "200", "--episodes-per-iteration", "2",
                        "--dds-timeout-s", "10", "--out", dir.string()},
                       log);
  ended = true;
  killer.join();
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find(": swarm 1: agent 4"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "checkpoint.pb"));
  for (int s = 0; s < 2; ++s) {
    ASSERT_GT(swarm_domain_in(r.output, s), 0) << r.output;
    EXPECT_EQ(agents_on_domain(swarm_domain_in(r.output, s)), 0) << s;
  }
}

TEST_F(DdsTraining, CtrlCCheckpointsAndShutsTheAgentsDown) {
  const fs::path dir = root_ / "interrupted";
  const fs::path log = root_ / "interrupted.log";
  tacc::launch::ProcessOptions o;
  o.merge_stderr = true;
  o.stdout_file = log;
  o.timeout = tacc::testing::kCommandTimeout;
  auto trainer = tacc::launch::Process::start(
      {kBin + "/tacc_trainer", "--mode", "dds", "--scenario", kSar, "--iterations", "1000",
       "--episodes-per-iteration", "1", "--out", dir.string()},
      o);
  ASSERT_TRUE(trainer) << trainer.error().message;
  // Interrupt once two iterations are written (up to 100 s on a loaded machine; the trainer's own
  // timeout is 120 s).
  int rows = 0;
  for (int i = 0; i < 2000 && rows < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    // The header and the rows (the provenance lines at the top are comments).
    rows = static_cast<int>(tacc::testing::csv_lines(read_file(dir / "training.csv")).size());
  }
  ASSERT_GE(rows, 3) << read_file(log);
  kill(trainer->pid(), SIGINT);
  const int status = trainer->wait().status;
  const std::string output = read_file(log);
  ASSERT_TRUE(WIFEXITED(status)) << output;
  EXPECT_EQ(WEXITSTATUS(status), 130) << output;
  EXPECT_TRUE(fs::exists(dir / "checkpoint.pb")) << output;
  ASSERT_GT(domain_in(output), 0) << output;
  EXPECT_EQ(agents_on_domain(domain_in(output)), 0);
}

}  // namespace
