// tacc_replay's command line, and the codes of replay_record()'s failures that decide its exit
// code: a record that is not there or corrupt is bad input (2), output that cannot be written a
// failure of the run (1).
#include "channel_emulator/record/replay_flags.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "channel_emulator/record/run_output.hpp"

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::channel {
namespace {

namespace fs = std::filesystem;

Result<ReplayOptions> parse(std::vector<std::string> args) {
  args.insert(args.begin(), "tacc_replay");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return parse_replay_flags(static_cast<int>(argv.size()), argv.data());
}

TEST(ReplayFlags, ReadsTheRecordAndTheOutputDirectory) {
  auto o = parse({"--record", "run/record.pb", "--out=again"});
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->record, "run/record.pb");
  EXPECT_EQ(o->out, "again");
}

TEST(ReplayFlags, EveryErrorIsFollowedByTheUsage) {
  for (const auto& [args, what] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--record", "r.pb"}, "--record and --out are required"},
           {{"--out", "o"}, "--record and --out are required"},
           {{"--record", "r.pb", "--out", "o", "--bogus"}, "unknown flag --bogus"},
           {{"--record"}, "--record needs a value"},
           {{"--record", "r.pb", "--out", "o", "--serve", "65536"},
            "--serve: must be in [0, 65535], got 65536"}}) {
    auto o = parse(args);
    ASSERT_FALSE(o) << what;
    EXPECT_EQ(o.error().code, Code::kInvalidArgument);
    EXPECT_EQ(o.error().message,
              what +
                  "\nusage: tacc_replay --record DIR/record.pb --out OUT_DIR [--serve PORT] "
                  "[-h|--help] [--version]");
  }
}

TEST(ReplayFlags, AnswersHelp) {  // it answered "unknown flag --help"
  for (const char* h : {"-h", "--help"}) {
    auto o = parse({h});
    ASSERT_TRUE(o) << o.error().message;
    EXPECT_TRUE(o->help);
  }
}

class ReplayTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tacc_replay_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A record with its header and no frame.
  fs::path empty_record() {
    auto file = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) +
                                          "/launch/scenarios/sar_10uav_20tasks.json");
    EXPECT_TRUE(file);
    auto s = agent::resolve_scenario(*file, 1);
    EXPECT_TRUE(s);
    idl::RecordHeader header;
    header.set_format("tacc-record-1");
    *header.mutable_scenario() = agent::to_proto(*s);
    header.set_seed(1);
    header.set_frames(10);
    EXPECT_TRUE(RunOutput::open(dir_ / "run", *s, header));
    return dir_ / "run" / "record.pb";
  }

  fs::path dir_;
};

TEST_F(ReplayTest, ARecordThatIsNotThereOrCorruptIsBadInput) {
  auto missing = replay_record(dir_ / "none.pb", dir_ / "out");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, Code::kNotFound);
  EXPECT_EQ(exit_code(missing.error()), 2);
  std::ofstream(dir_ / "junk.pb") << "not a record";
  auto junk = replay_record(dir_ / "junk.pb", dir_ / "out");
  ASSERT_FALSE(junk);
  EXPECT_EQ(junk.error().code, Code::kCorruption);
  EXPECT_EQ(exit_code(junk.error()), 2);
}

TEST_F(ReplayTest, OutputThatCannotBeWrittenIsAFailureOfTheRun) {
  const fs::path record = empty_record();
  auto ok = replay_record(record, dir_ / "out");
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->steps_run(), 0);
  std::ofstream(dir_ / "file") << "x";
  auto st = replay_record(record, dir_ / "file" / "out");
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, Code::kIoError);
  EXPECT_EQ(exit_code(st.error()), 1);
}

}  // namespace
}  // namespace tacc::channel
