// The tools' command lines as a user meets them: every built tool answers -h, --help and
// --version; its help names every flag it accepts (the list taken from the tool's own table, the
// one its parser is made from) with the flag's description and default; every flag in the table
// is accepted. And what tacc_launch refuses before it starts any process.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "agent/dds/agent_flags.hpp"
#include "channel_emulator/dds/channel_flags.hpp"
#include "channel_emulator/engine/allocate_flags.hpp"
#include "channel_emulator/record/replay_flags.hpp"
#include "launch/experiments/experiment_flags.hpp"
#include "launch/run/launch_flags.hpp"
#include "process_util.hpp"
#include "trainer/eval/eval_flags.hpp"
#include "trainer/training/training_flags.hpp"

namespace tacc::testing {
namespace {

namespace fs = std::filesystem;

// Every installed tool (CMakeLists.txt's install(TARGETS ...)) with its table.
const std::vector<const ToolFlags*>& tools() {
  static const std::vector<const ToolFlags*> all{
      &agent::agent_tool_flags(),      &channel::channel_tool_flags(),
      &channel::allocate_tool_flags(), &channel::replay_tool_flags(),
      &trainer::trainer_tool_flags(),  &trainer::eval_tool_flags(),
      &launch::launch_tool_flags(),    &launch::experiment_tool_flags(),
      &launch::sar_tool_flags()};
  return all;
}

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// `text` with every run of white space one space: --help wraps the descriptions.
std::string one_line(const std::string& text) {
  std::string out;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c)))
      out += c;
    else if (!out.empty() && out.back() != ' ')
      out += ' ';
  return out;
}

TEST(CommandLine, EveryToolAnswersHelpWithEveryFlagItsDescriptionAndDefault) {
  ASSERT_EQ(tools().size(), 9u);
  for (const ToolFlags* tool : tools()) {
    const std::string exe = kBin + "/" + tool->program;
    for (const char* h : {"-h", "--help"}) {
      const ProcessRun r = run_command({exe, h});
      EXPECT_EQ(r.exit_code, 0) << tool->program << " " << h << "\n" << r.output;
      EXPECT_EQ(r.output.rfind("usage: " + tool->program + " ", 0), 0u)
          << tool->program << " " << h << "\n"
          << r.output;
      EXPECT_EQ(r.output, tool->help()) << tool->program << " " << h;
      for (const std::string& name : tool->names()) {
        EXPECT_TRUE(has(tool->usage(), "--" + name)) << tool->program << ": usage lacks --" << name;
        EXPECT_TRUE(has(r.output, "--" + name)) << tool->program << ": help lacks --" << name;
      }
      for (const FlagSpec& f : tool->flags) {
        EXPECT_FALSE(f.help.empty()) << tool->program << " --" << f.name;
        EXPECT_TRUE(has(one_line(r.output), one_line(f.help)))
            << tool->program << " --" << f.name << "\n"
            << r.output;
        if (!f.default_text.empty()) {
          EXPECT_TRUE(has(one_line(r.output), "(default: " + one_line(f.default_text) + ")"))
              << tool->program << " --" << f.name;
        }
      }
    }
  }
}

TEST(CommandLine, EveryToolAnswersVersionOnOneLine) {
  for (const ToolFlags* tool : tools()) {
    const ProcessRun r = run_command({kBin + "/" + tool->program, "--version"});
    EXPECT_EQ(r.exit_code, 0) << tool->program << "\n" << r.output;
    EXPECT_EQ(r.output.rfind(tool->program + " ", 0), 0u) << r.output;
    EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << r.output;
  }
}

// Each flag of the table given alone: the tool knows it (it then refuses the command line for a
// missing required flag or the value, not for an unknown flag), and starts nothing.
TEST(CommandLine, EveryToolAcceptsEveryFlagOfItsTable) {
  for (const ToolFlags* tool : tools())
    for (const FlagSpec& f : tool->flags) {
      const std::string arg = "--" + f.name + (f.value.empty() ? "" : "=1");
      const ProcessRun r = run_command({kBin + "/" + tool->program, arg});
      EXPECT_EQ(r.exit_code, 2) << tool->program << " " << arg << "\n" << r.output;
      EXPECT_FALSE(has(r.output, "unknown flag")) << tool->program << " " << arg << "\n"
                                                  << r.output;
      EXPECT_TRUE(has(r.output, "usage: " + tool->program)) << tool->program << " " << arg;
    }
}

TEST(CommandLine, UnknownFlagsAndStrayArgumentsAreNamed) {
  for (const ToolFlags* tool : tools()) {
    ProcessRun r = run_command({kBin + "/" + tool->program, "--bogus"});
    EXPECT_EQ(r.exit_code, 2) << tool->program;
    EXPECT_TRUE(has(r.output, tool->program + ": unknown flag --bogus\nusage: " + tool->program))
        << r.output;
    r = run_command({kBin + "/" + tool->program, "stray"});
    EXPECT_EQ(r.exit_code, 2) << tool->program;
    EXPECT_TRUE(has(r.output, "unexpected argument 'stray'")) << r.output;
  }
}

// The benchmarks' short parsers answer --help with their flags instead of running a benchmark
// of minutes with the defaults.
TEST(CommandLine, BenchmarksAnswerHelpWithoutRunning) {
  for (const char* bench : {"tacc_bench_emulation", "tacc_bench_startup", "tacc_bench_allocation",
                            "tacc_bench_gate", "tacc_bench_training", "tacc_bench_security"}) {
    const ProcessRun r = run_command({kBin + "/" + bench, "--help"});
    EXPECT_EQ(r.exit_code, 0) << bench << "\n" << r.output;
    EXPECT_TRUE(has(r.output, std::string("usage: ") + bench)) << r.output;
    EXPECT_FALSE(has(r.output, "frames/s")) << bench << " ran:\n" << r.output;
    if (std::string(bench) == "tacc_bench_emulation") {
      EXPECT_TRUE(has(r.output, "--agents")) << r.output;
    }
  }
}

// Into a pipe or a log, progress is plain lines: it redrew one line with '\r' wherever it went.
TEST(CommandLine, ProgressIntoAPipeIsPlainLines) {
  const fs::path out =
      fs::temp_directory_path() / ("tacc_eval_progress_" + std::to_string(getpid()));
  const ProcessRun r = run_command({kBin + "/tacc_eval", "--scenario", kSar, "--gate", "event",
                                    "--seeds", "1-12", "--out", out.string()});
  fs::remove_all(out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos) << r.output;
  EXPECT_TRUE(has(r.output, "tacc_eval: 12/12 episodes\n")) << r.output;
  size_t lines = 0;
  for (size_t at = r.output.find("episodes\n"); at != std::string::npos;
       at = r.output.find("episodes\n", at + 1))
    ++lines;
  EXPECT_LE(lines, 11u) << r.output;  // about every tenth of the way, not every seed
}

// tacc_launch as a copy next to stand-ins for tacc_channel and tacc_agent that leave a mark when
// started: what it refuses, it refuses before starting either (it used to start 10 agents first).
class LaunchRefusals : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tacc_command_line_test_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "bin");
    fs::copy_file(kBin + "/tacc_launch", dir_ / "bin" / "tacc_launch");
    for (const char* tool : {"tacc_channel", "tacc_agent"}) {
      const fs::path p = dir_ / "bin" / tool;
      std::ofstream(p) << "#!/bin/sh\necho started >> " << (dir_ / "started").string() << "\n";
      fs::permissions(p, fs::perms::owner_all);
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  ProcessRun launch(const std::vector<std::string>& extra) {
    return run_command(with({(dir_ / "bin" / "tacc_launch").string(), "--scenario", kSar, "--out",
                             (dir_ / "run").string(), "--quiet"},
                            extra));
  }
  bool started() const { return fs::exists(dir_ / "started"); }
  fs::path dir_;
};

TEST_F(LaunchRefusals, BadFlagsExitTwoBeforeAnyProcessStarts) {
  fs::create_directories(dir_ / "wrong");
  std::ofstream(dir_ / "wrong" / "profile.xml") << "<profiles/>";
  for (const auto& [args, what] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--frames", "-5"}, "--frames: must be in [0, 10000000], got -5"},
           {{"--scale", "0"}, "--scale: must be in"},
           {{"--barrier-timeout-ms", "0"}, "--barrier-timeout-ms: must be in"},
           {{"--discovery-timeout-s", "forever"}, "--discovery-timeout-s: not a number"},
           {{"--profile", "/nonexistent/profile.xml"}, "--profile: /nonexistent/profile.xml"},
           {{"--profile", (dir_ / "wrong" / "profile.xml").string()},
            "names no participant profile 'tacc_participant'"},
           {{"--gate", "sometimes"}, "--gate: must be always, acbba, event"},
           {{"--clock", "sundial"}, "--clock: must be virtual or realtime"},
           {{"--nodes", "mixed:11"}, "--nodes: mixed:K needs"}}) {
    const ProcessRun r = launch(args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << " " << args[1] << "\n" << r.output;
    EXPECT_TRUE(has(r.output, what)) << r.output;
    EXPECT_TRUE(has(r.output, "usage: tacc_launch")) << r.output;
    EXPECT_FALSE(started()) << args[0] << " " << args[1] << ": a process was started";
    EXPECT_FALSE(fs::exists(dir_ / "run" / "logs" / "pids.txt")) << args[0];
  }
  // The stand-ins do mark a start: a good command line starts them.
  launch({"--frames", "5"});
  EXPECT_TRUE(started());
}

}  // namespace
}  // namespace tacc::testing
