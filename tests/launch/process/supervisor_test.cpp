#include "launch/process/supervisor.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

namespace tacc::launch {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

// Polls `s` until no child runs (or 10 s); every exit seen, in order.
std::vector<ChildExit> drain(Supervisor& s) {
  std::vector<ChildExit> all;
  for (int i = 0; i < 1000 && s.running() > 0; ++i) {
    for (auto& e : s.poll()) all.push_back(e);
    std::this_thread::sleep_for(milliseconds(10));
  }
  return all;
}

class SupervisorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tacc_supervisor_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // A child that ignores SIGTERM, started once it does.
  pid_t start_stubborn(Supervisor& s, const std::string& name) {
    const fs::path log = dir_ / (name + ".log");
    const pid_t pid =
        s.start(name, {"/bin/sh", "-c", "trap '' TERM; echo ready; exec sleep 30"}, log);
    for (int i = 0; i < 1000; ++i) {
      std::ifstream in(log);
      std::string line;
      if (std::getline(in, line) && line == "ready") break;
      std::this_thread::sleep_for(milliseconds(10));
    }
    return pid;
  }
  fs::path dir_;
};

TEST_F(SupervisorTest, PollReportsEachExitOnceAndKeepsTheHistory) {
  Supervisor s;
  const pid_t t = s.start("true", {"/bin/true"}, {});
  const pid_t three = s.start("three", {"/bin/sh", "-c", "exit 3"}, {});
  ASSERT_GT(t, 0);
  ASSERT_GT(three, 0);
  EXPECT_EQ(s.children().size(), 2u);
  const auto exits = drain(s);
  ASSERT_EQ(exits.size(), 2u);
  EXPECT_TRUE(s.poll().empty());
  std::map<pid_t, std::string> seen;
  for (const ChildExit& e : s.exits()) seen[e.pid] = e.describe();
  EXPECT_EQ(seen, (std::map<pid_t, std::string>{{t, "true: exited with code 0"},
                                                {three, "three: exited with code 3"}}));
  EXPECT_FALSE(s.tearing_down());
}

TEST_F(SupervisorTest, WaitForFindsAChildByNameDeadOrAlive) {
  Supervisor s;
  ASSERT_GT(s.start("agent 1", {"/bin/sh", "-c", "kill -9 $$"}, {}), 0);
  ASSERT_GT(s.start("agent 2", {"/bin/sleep", "30"}, {}), 0);
  auto died = s.wait_for("agent 1", std::chrono::seconds(10));
  ASSERT_TRUE(died);
  EXPECT_EQ(died->describe(), "agent 1: killed by signal 9");
  EXPECT_TRUE(s.wait_for("agent 1", milliseconds(0)));  // from the history
  const auto t0 = Clock::now();
  EXPECT_FALSE(s.wait_for("agent 2", milliseconds(100)));
  EXPECT_GE(Clock::now() - t0, milliseconds(100));
  EXPECT_FALSE(s.wait_for("agent 7", milliseconds(0)));
  EXPECT_EQ(s.running(), 1u);
}

TEST_F(SupervisorTest, TeardownSendsSigtermAfterItsDelay) {
  Supervisor s;
  const pid_t pid = s.start("sleeper", {"/bin/sleep", "30"}, {});
  ASSERT_GT(pid, 0);
  const auto t0 = Clock::now();
  s.tear_down(milliseconds(300), std::chrono::seconds(5));
  EXPECT_TRUE(s.tearing_down());
  std::this_thread::sleep_for(milliseconds(100));
  EXPECT_TRUE(s.poll().empty());  // not yet
  const auto exits = drain(s);
  ASSERT_EQ(exits.size(), 1u);
  EXPECT_GE(Clock::now() - t0, milliseconds(300));
  EXPECT_EQ(exits[0].describe(), "sleeper: killed by signal 15");
}

TEST_F(SupervisorTest, TeardownKillsAChildThatIgnoresSigterm) {
  Supervisor s;
  ASSERT_GT(start_stubborn(s, "stubborn"), 0);
  ASSERT_GT(s.start("polite", {"/bin/sleep", "30"}, {}), 0);
  const auto t0 = Clock::now();
  s.tear_down(milliseconds(0), milliseconds(300));
  const auto exits = drain(s);
  EXPECT_GE(Clock::now() - t0, milliseconds(300));
  std::set<std::string> seen;
  for (const ChildExit& e : exits) seen.insert(e.describe());
  EXPECT_EQ(seen,
            (std::set<std::string>{"stubborn: killed by signal 9", "polite: killed by signal 15"}));
}

TEST_F(SupervisorTest, ASecondTeardownKeepsTheFirstSchedule) {
  Supervisor s;
  ASSERT_GT(s.start("sleeper", {"/bin/sleep", "30"}, {}), 0);
  s.tear_down(milliseconds(200), std::chrono::seconds(5));
  s.tear_down(milliseconds(0), milliseconds(0));  // ignored
  EXPECT_TRUE(s.poll().empty());
  const auto exits = drain(s);
  ASSERT_EQ(exits.size(), 1u);
  EXPECT_EQ(exits[0].describe(), "sleeper: killed by signal 15");
}

TEST_F(SupervisorTest, StopWaitsUntilEveryChildIsGone) {
  Supervisor s;
  ASSERT_GT(start_stubborn(s, "stubborn"), 0);
  const auto t0 = Clock::now();
  s.stop(milliseconds(200));
  EXPECT_EQ(s.running(), 0u);
  EXPECT_GE(Clock::now() - t0, milliseconds(200));
  ASSERT_EQ(s.exits().size(), 1u);
  EXPECT_EQ(s.exits()[0].describe(), "stubborn: killed by signal 9");
  EXPECT_TRUE(s.wait_all(milliseconds(0)));
}

TEST_F(SupervisorTest, DestructionStopsWhatStillRuns) {
  pid_t pid = -1;
  {
    Supervisor s;
    pid = s.start("sleeper", {"/bin/sleep", "30"}, {});
    ASSERT_GT(pid, 0);
    EXPECT_FALSE(s.wait_all(milliseconds(50)));
  }
  EXPECT_NE(kill(pid, 0), 0);  // killed and reaped
}

}  // namespace
}  // namespace tacc::launch
