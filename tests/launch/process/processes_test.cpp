#include "launch/process/processes.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <type_traits>

namespace tacc::launch {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

static_assert(!std::is_copy_constructible_v<ChildSet> && !std::is_copy_assignable_v<ChildSet>);

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Polls until `set` has reaped at least one child, for up to 10 s.
std::vector<ChildExit> reap_one(ChildSet& set) {
  for (int i = 0; i < 1000; ++i) {
    auto out = set.reap();
    if (!out.empty()) return out;
    std::this_thread::sleep_for(milliseconds(10));
  }
  return {};
}

class ChildSetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tacc_childset_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST(DescribeStatus, NamesTheExitCodeOrTheSignal) {
  EXPECT_EQ(describe_status(0), "exited with code 0");
  EXPECT_EQ(describe_status(3 << 8), "exited with code 3");
  EXPECT_EQ(describe_status(SIGKILL), "killed by signal 9");
}

TEST_F(ChildSetTest, TrueExitsCleanly) {
  ChildSet set;
  const pid_t pid = set.start("true", {"/bin/true"}, {});
  ASSERT_GT(pid, 0);
  EXPECT_EQ(set.running(), 1u);
  EXPECT_EQ(set.children().at(pid), "true");
  const auto exits = reap_one(set);
  ASSERT_EQ(exits.size(), 1u);
  EXPECT_EQ(exits[0].pid, pid);
  EXPECT_TRUE(exits[0].clean());
  EXPECT_EQ(exits[0].describe(), "true: exited with code 0");
  EXPECT_EQ(set.running(), 0u);
}

TEST_F(ChildSetTest, ExitCodeIsReportedAndOutputGoesToTheLog) {
  ChildSet set;
  const fs::path log = dir_ / "three.log";
  ASSERT_GT(set.start("three", {"/bin/sh", "-c", "echo to the log; exit 3"}, log), 0);
  const auto exits = reap_one(set);
  ASSERT_EQ(exits.size(), 1u);
  EXPECT_FALSE(exits[0].clean());
  EXPECT_EQ(exits[0].describe(), "three: exited with code 3");
  EXPECT_EQ(read(log), "to the log\n");
}

TEST_F(ChildSetTest, AChildKilledByASignalIsNamedAsSuch) {
  ChildSet set;
  ASSERT_GT(set.start("self-killer", {"/bin/sh", "-c", "kill -9 $$"}, {}), 0);
  const pid_t sleeper = set.start("sleeper", {"/bin/sleep", "30"}, {});
  ASSERT_GT(sleeper, 0);
  auto exits = reap_one(set);
  ASSERT_EQ(exits.size(), 1u);
  EXPECT_EQ(exits[0].describe(), "self-killer: killed by signal 9");
  ASSERT_EQ(kill(sleeper, SIGTERM), 0);
  exits = reap_one(set);
  ASSERT_EQ(exits.size(), 1u);
  EXPECT_EQ(exits[0].describe(), "sleeper: killed by signal 15");
}

TEST_F(ChildSetTest, AFailedExecIsExitCode127WithTheReasonInTheLog) {
  ChildSet set;
  const fs::path log = dir_ / "missing.log";
  ASSERT_GT(set.start("missing", {"/nonexistent/tacc_program"}, log), 0);
  const auto exits = reap_one(set);
  ASSERT_EQ(exits.size(), 1u);
  EXPECT_EQ(exits[0].describe(), "missing: exited with code 127");
  EXPECT_NE(read(log).find("exec /nonexistent/tacc_program"), std::string::npos) << read(log);
}

TEST_F(ChildSetTest, StopKillsAChildThatIgnoresSigterm) {
  ChildSet set;
  const fs::path log = dir_ / "stubborn.log";
  const pid_t pid =
      set.start("stubborn", {"/bin/sh", "-c", "trap '' TERM; echo ready; exec sleep 30"}, log);
  ASSERT_GT(pid, 0);
  for (int i = 0; i < 1000 && read(log).find("ready") == std::string::npos; ++i)
    std::this_thread::sleep_for(milliseconds(10));
  ASSERT_NE(read(log).find("ready"), std::string::npos);
  const auto t0 = std::chrono::steady_clock::now();
  set.stop(milliseconds(300));
  const auto took = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(set.running(), 0u);
  EXPECT_GE(took, milliseconds(300));  // SIGTERM did nothing; SIGKILL after the grace
  EXPECT_LT(took, std::chrono::seconds(5));
  EXPECT_NE(kill(pid, 0), 0);  // reaped: no such process
}

TEST_F(ChildSetTest, TheChildsEnvironmentIsSetAndCutWithoutTouchingOurs) {
  ASSERT_EQ(setenv("TACC_SPAWN_TEST_KEPT", "kept", 1), 0);
  ASSERT_EQ(setenv("TACC_SPAWN_TEST_GONE", "gone", 1), 0);
  ASSERT_EQ(setenv("TACC_SPAWN_TEST_SET", "ours", 1), 0);
  ChildSet set;
  const fs::path log = dir_ / "env.log";
  ASSERT_GT(set.start("env", {"/usr/bin/env"}, log,
                      {"TACC_SPAWN_TEST_SET=theirs", "TACC_SPAWN_TEST_NEW=new",
                       "TACC_SPAWN_TEST_GONE"}),
            0);
  const auto exits = reap_one(set);
  ASSERT_EQ(exits.size(), 1u);
  EXPECT_TRUE(exits[0].clean());
  const std::string out = read(log);
  EXPECT_NE(out.find("TACC_SPAWN_TEST_KEPT=kept\n"), std::string::npos) << out;
  EXPECT_NE(out.find("TACC_SPAWN_TEST_SET=theirs\n"), std::string::npos) << out;
  EXPECT_EQ(out.find("TACC_SPAWN_TEST_SET=ours"), std::string::npos) << out;
  EXPECT_NE(out.find("TACC_SPAWN_TEST_NEW=new\n"), std::string::npos) << out;
  EXPECT_EQ(out.find("TACC_SPAWN_TEST_GONE"), std::string::npos) << out;
  EXPECT_STREQ(getenv("TACC_SPAWN_TEST_SET"), "ours");
  EXPECT_EQ(getenv("TACC_SPAWN_TEST_NEW"), nullptr);
  EXPECT_STREQ(getenv("TACC_SPAWN_TEST_GONE"), "gone");
  for (const char* name : {"TACC_SPAWN_TEST_KEPT", "TACC_SPAWN_TEST_GONE", "TACC_SPAWN_TEST_SET"})
    unsetenv(name);
}

TEST(RunToCompletion, ReturnsTheWaitStatusAndForwardsAnInterruption) {
  int status = run_to_completion({"/bin/sh", "-c", "exit 5"}, {});
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 5);
  const std::atomic<int> interrupted{SIGINT};
  status = run_to_completion({"/bin/sleep", "30"}, {}, &interrupted);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGINT);
}

TEST(CatchSignals, RecordsTheSignalDelivered) {
  const std::atomic<int>& caught = catch_signals({SIGUSR1});
  ASSERT_EQ(raise(SIGUSR1), 0);
  EXPECT_EQ(caught.load(), SIGUSR1);
}

TEST(DomainLock, ADomainTakenIsRefusedUntilReleased) {
  int domain = -1;
  {
    DomainLock first;
    ASSERT_TRUE(first.acquire(-1));
    domain = first.domain();
    EXPECT_GE(domain, 1);
    EXPECT_LE(domain, 232);
    DomainLock second;
    EXPECT_FALSE(second.acquire(domain));
    EXPECT_EQ(second.domain(), -1);
  }
  DomainLock again;
  EXPECT_TRUE(again.acquire(domain));
}

TEST(NewRunId, IsNeverZero) {
  for (int i = 0; i < 100; ++i) EXPECT_NE(new_run_id(), 0u);
}

}  // namespace
}  // namespace tacc::launch
