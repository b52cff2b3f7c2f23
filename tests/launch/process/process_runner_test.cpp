#include "launch/process/process_runner.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace tacc::launch {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// No such process, or one that has died and waits to be reaped by init.
bool gone(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return true;
  const auto close = line.rfind(')');
  return close != std::string::npos && close + 2 < line.size() && line[close + 2] == 'Z';
}

bool gone_soon(pid_t pid) {
  for (int i = 0; i < 500 && !gone(pid); ++i) std::this_thread::sleep_for(milliseconds(10));
  return gone(pid);
}

class ProcessRunnerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tacc_runner_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(ProcessRunnerTest, CapturesStdoutAndStderrApartWithTheExitCode) {
  auto r = run_process({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->out, "out\n");
  EXPECT_EQ(r->err, "err\n");
  EXPECT_EQ(r->exit_code(), 3);
  EXPECT_FALSE(r->timed_out);
  EXPECT_EQ(r->describe(), "exited with code 3");
}

TEST_F(ProcessRunnerTest, MergedStreamsKeepTheOrderWritten) {
  ProcessOptions o;
  o.merge_stderr = true;
  auto r = run_process({"/bin/sh", "-c", "echo a; echo b >&2; echo c"}, o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->out, "a\nb\nc\n");
  EXPECT_EQ(r->err, "");
  EXPECT_EQ(r->exit_code(), 0);
}

TEST_F(ProcessRunnerTest, ArgumentsReachTheProgramAsGivenWithoutAShell) {
  auto r = run_process(
      {"/bin/sh", "-c", "printf '%s|' \"$@\"", "sh", "a b", "'quoted'", "$HOME", "x;y", ""});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->out, "a b|'quoted'|$HOME|x;y||");
}

TEST_F(ProcessRunnerTest, ProgramsAreLookedUpInPath) {
  auto sh = find_program("sh");
  ASSERT_TRUE(sh) << sh.error().message;
  EXPECT_TRUE(sh->is_absolute() || sh->string().find('/') != std::string::npos);
  auto r = run_process({"sh", "-c", "exit 4"});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->exit_code(), 4);
  auto missing = run_process({"tacc-no-such-program"});
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, Code::kNotFound);
  EXPECT_NE(missing.error().message.find("tacc-no-such-program"), std::string::npos);
}

TEST_F(ProcessRunnerTest, AFailedExecIsAnErrorNotAnExitCode) {
  auto r = run_process({"/nonexistent/tacc_program"});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Code::kNotFound);
  const fs::path script = dir_ / "not_executable.sh";
  std::ofstream(script) << "#!/bin/sh\nexit 0\n";
  chmod(script.c_str(), 0644);
  r = run_process({script.string()});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Code::kIoError);
  EXPECT_NE(r.error().message.find("cannot run"), std::string::npos) << r.error().message;
}

TEST_F(ProcessRunnerTest, OutputCanGoToFiles) {
  ProcessOptions o;
  o.stdout_file = dir_ / "out.txt";
  o.stderr_file = dir_ / "err.txt";
  auto r = run_process({"/bin/sh", "-c", "echo out; echo err >&2"}, o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->out, "");
  EXPECT_EQ(read(dir_ / "out.txt"), "out\n");
  EXPECT_EQ(read(dir_ / "err.txt"), "err\n");
  o.stderr_file.clear();
  o.merge_stderr = true;
  r = run_process({"/bin/sh", "-c", "echo one; echo two >&2"}, o);  // truncates
  ASSERT_TRUE(r);
  EXPECT_EQ(read(dir_ / "out.txt"), "one\ntwo\n");
  o.stdout_file = dir_ / "no_such_dir" / "out.txt";
  r = run_process({"/bin/true"}, o);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, Code::kIoError);
}

TEST_F(ProcessRunnerTest, LargeOutputIsReadWhileTheChildWrites) {
  auto r = run_process({"/bin/sh", "-c", "head -c 300000 /dev/zero; head -c 100000 /dev/zero >&2"});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->out.size(), 300000u);
  EXPECT_EQ(r->err.size(), 100000u);
}

TEST_F(ProcessRunnerTest, StdinIsEmpty) {
  auto r = run_process({"/bin/cat"});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->out, "");
  EXPECT_EQ(r->exit_code(), 0);
}

TEST_F(ProcessRunnerTest, AChildKilledByASignalHasNoExitCode) {
  auto r = run_process({"/bin/sh", "-c", "kill -TERM $$"});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->exit_code(), -1);
  EXPECT_EQ(r->describe(), "killed by signal 15");
}

TEST_F(ProcessRunnerTest, TheTimeoutKillsTheChildAndItsProcessGroup) {
  ProcessOptions o;
  o.timeout = milliseconds(300);
  const auto t0 = Clock::now();
  // The grandchild holds the output pipe: the wait ends only if it dies too.
  auto r = run_process({"/bin/sh", "-c", "sleep 30 & echo $!; wait"}, o);
  const auto took = Clock::now() - t0;
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(r->timed_out);
  EXPECT_EQ(r->exit_code(), -1);
  EXPECT_EQ(r->describe(), "killed by the timeout");
  EXPECT_GE(took, milliseconds(300));
  EXPECT_LT(took, std::chrono::seconds(10));
  const pid_t grandchild = static_cast<pid_t>(std::stol(r->out));
  EXPECT_TRUE(gone_soon(grandchild));
}

TEST_F(ProcessRunnerTest, AChildThatEndsInTimeIsNotKilled) {
  ProcessOptions o;
  o.timeout = std::chrono::seconds(30);
  auto r = run_process({"/bin/sh", "-c", "sleep 0.1; echo done"}, o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_FALSE(r->timed_out);
  EXPECT_EQ(r->out, "done\n");
  EXPECT_EQ(r->exit_code(), 0);
}

TEST_F(ProcessRunnerTest, AStartedProcessCanBeSignalledAndWaitedFor) {
  auto p = Process::start({"/bin/sleep", "30"});
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(getpgid(p->pid()), p->pid());  // a group of its own
  ASSERT_EQ(kill(p->pid(), SIGINT), 0);
  const auto r = p->wait();
  EXPECT_EQ(r.describe(), "killed by signal 2");
}

TEST_F(ProcessRunnerTest, TheCallersGroupCanBeKept) {
  ProcessOptions o;
  o.own_process_group = false;
  auto p = Process::start({"/bin/sleep", "30"}, o);
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(getpgid(p->pid()), getpgid(0));
  kill(p->pid(), SIGTERM);
  EXPECT_EQ(p->wait().describe(), "killed by signal 15");
}

TEST_F(ProcessRunnerTest, AProcessNotWaitedForIsKilledWhenDestroyed) {
  pid_t pid = -1;
  {
    auto p = Process::start({"/bin/sleep", "30"});
    ASSERT_TRUE(p) << p.error().message;
    pid = p->pid();
    Process moved = std::move(*p);  // the moved-from one owns nothing
    EXPECT_EQ(moved.pid(), pid);
  }
  EXPECT_TRUE(gone(pid));
}

}  // namespace
}  // namespace tacc::launch
