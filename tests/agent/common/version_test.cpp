#include "agent/common/version.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <regex>
#include <string>

namespace tacc {
namespace {

TEST(Version, IsTheBuildsGitDescriptionOrTheProjectVersion) {
  // "0.1.0", "0.1.0-g1a2b3c4", "0.1.0-g1a2b3c4-dirty", "1.2.0-3-g1a2b3c4" (a tag).
  EXPECT_TRUE(std::regex_match(tool_version(), std::regex(R"(\d+\.\d+\.\d+(-.+)?)")))
      << tool_version();
  EXPECT_EQ(version_line("tacc_launch"), "tacc_launch " + tool_version() + "\n");
}

TEST(Version, CommandLinesAreQuotedForAShell) {
  const char* argv[] = {"build/bin/tacc_launch", "--out", "my run",
                        "--gate=policy:/p/a.pb", "it's",  ""};
  EXPECT_EQ(command_line(6, argv),
            "build/bin/tacc_launch --out 'my run' --gate=policy:/p/a.pb 'it'\\''s' ''");
}

TEST(Version, TheLauncherChainIsInheritedThroughTheEnvironment) {
  unsetenv(kLaunchedByVariable);
  EXPECT_TRUE(launched_by().empty());
  announce_launcher("tacc_sar --budgets 1");
  announce_launcher("tacc_launch --clock realtime");
  const auto chain = launched_by();
  ASSERT_EQ(chain.size(), 2u);
  EXPECT_EQ(chain[0], "tacc_sar --budgets 1");
  EXPECT_EQ(chain[1], "tacc_launch --clock realtime");
  const idl::Provenance p = tool_provenance("tacc_channel", "tacc_channel --quiet");
  EXPECT_EQ(p.tool(), "tacc_channel");
  EXPECT_EQ(p.tool_version(), tool_version());
  EXPECT_EQ(p.command_line(), "tacc_channel --quiet");
  ASSERT_EQ(p.launched_by_size(), 2);
  EXPECT_EQ(p.launched_by(1), "tacc_launch --clock realtime");
  unsetenv(kLaunchedByVariable);
}

}  // namespace
}  // namespace tacc
