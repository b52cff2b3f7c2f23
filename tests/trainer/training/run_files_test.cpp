#include "trainer/training/run_files.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

namespace tacc::trainer {
namespace {

namespace fs = std::filesystem;

class RunFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tacc_run_files_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }
  std::string read(const std::string& name) const {
    std::ifstream in(dir_ / name, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  fs::path dir_;
};

TEST_F(RunFilesTest, CuttingKeepsTheCommentsTheHeaderAndTheRowsUpToTheIteration) {
  const auto csv = write("training.csv", "# tool: t\niteration,x\n1,a\n2,b\n# resumed\n3,c\n4,d\n");
  auto rows = cut_rows_after(csv, 3);
  ASSERT_TRUE(rows.ok()) << rows.error().message;
  EXPECT_EQ(*rows, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(read("training.csv"), "# tool: t\niteration,x\n1,a\n2,b\n# resumed\n3,c\n");
  EXPECT_FALSE(fs::exists(dir_ / "training.csv.tmp"));
  auto none = cut_rows_after(csv, 0);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->empty());
  EXPECT_EQ(read("training.csv"), "# tool: t\niteration,x\n");
}

TEST_F(RunFilesTest, ARowCutShortByACrashIsDropped) {
  const auto csv = write("selection.csv", "iteration,x\n2,a\n4,b");
  auto rows = cut_rows_after(csv, 10);
  ASSERT_TRUE(rows.ok());
  EXPECT_EQ(*rows, std::vector<int>{2});
  EXPECT_EQ(read("selection.csv"), "iteration,x\n2,a\n");
}

TEST_F(RunFilesTest, RowsOutOfOrderOrWithoutAnIterationAreRefused) {
  // What an older trainer left after a crash and a resume: iterations 2-3 twice.
  auto repeated = cut_rows_after(write("a.csv", "iteration,x\n1,a\n2,b\n3,c\n2,b\n3,c\n"), 5);
  ASSERT_FALSE(repeated.ok());
  EXPECT_EQ(repeated.error().code, Code::kCorruption);
  EXPECT_EQ(repeated.error().message, (dir_ / "a.csv").string() + ": line 5: iteration 2 after 3");
  auto words = cut_rows_after(write("b.csv", "iteration,x\n1,a\nx1,b\n"), 5);
  ASSERT_FALSE(words.ok());
  EXPECT_EQ(words.error().message,
            (dir_ / "b.csv").string() + ": line 3 does not start with an iteration");
  EXPECT_EQ(cut_rows_after(dir_ / "none.csv", 1).error().code, Code::kNotFound);
}

TEST_F(RunFilesTest, AFolderWithRunFilesIsRefusedUnlessForcedWhichRemovesOnlyThem) {
  EXPECT_TRUE(claim_run_folder(dir_ / "new", false).ok());  // not there yet
  EXPECT_TRUE(claim_run_folder(dir_, false).ok());          // empty
  write("selection.csv", "x");
  write("policy.pb", "x");
  write("mine.txt", "kept");
  fs::create_directories(dir_ / "logs");
  write("logs/agent_0.log", "x");
  const Status refused = claim_run_folder(dir_, false);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(exit_code(refused.error()), 2);
  EXPECT_EQ(refused.message(), dir_.string() +
                                   " holds a run (policy.pb, selection.csv, logs): --resume "
                                   "continues it, --force replaces it");
  ASSERT_TRUE(claim_run_folder(dir_, true).ok());
  EXPECT_TRUE(run_files_in(dir_).empty());
  EXPECT_EQ(read("mine.txt"), "kept");
}

}  // namespace
}  // namespace tacc::trainer
