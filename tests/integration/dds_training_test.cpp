// The trainer's actor-learner deployment over DDS, with real tacc_agent processes on loopback.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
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
#include "trainer/dds/dds_actors.hpp"
#include "trainer/env/inprocess.hpp"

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

// The domain tacc_trainer reported ("... agent processes on DDS domain D ...").
int domain_in(const std::string& output) {
  const auto at = output.find("on DDS domain ");
  return at == std::string::npos ? -1 : std::atoi(output.c_str() + at + 14);
}

class DdsTraining : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("tacc_dds_training_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    shm_before_ = tacc::testing::dds_shm_entries();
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
