#include "agent/common/cli_flags.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace tacc {
namespace {

Result<Flags> parse(std::vector<std::string> args, const std::set<std::string>& known,
                    const std::set<std::string>& switches = {}) {
  args.insert(args.begin(), "tool");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return Flags::parse(static_cast<int>(argv.size()), argv.data(), known, switches);
}

TEST(Flags, EveryToolAcceptsVersionWithoutListingIt) {
  auto f = parse({"--version"}, {"scenario", "out"});
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_TRUE(f->version_requested());
  // Anywhere on the line, also next to flags that would be refused later for a missing value.
  auto g = parse({"--scenario", "x.json", "--version"}, {"scenario", "out"}, {"quiet"});
  ASSERT_TRUE(g.ok());
  EXPECT_TRUE(g->version_requested());
  EXPECT_EQ(*g->get("scenario"), "x.json");
  auto none = parse({"--scenario", "x.json"}, {"scenario"});
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none->version_requested());
}

TEST(Flags, VersionIsASwitch) {
  auto f = parse({"--version=2"}, {"scenario"});
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.error().message, "--version takes no value");
  // As a flag's value it is that value.
  auto g = parse({"--out", "--version"}, {"out"});
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(*g->get("out"), "--version");
  EXPECT_FALSE(g->version_requested());
}

TEST(Flags, KeepTheirBehaviourOtherwise) {
  EXPECT_EQ(parse({"--bogus"}, {"out"}).error().message, "unknown flag --bogus");
  EXPECT_EQ(parse({"stray"}, {"out"}).error().message, "unexpected argument 'stray'");
  EXPECT_EQ(parse({"--out"}, {"out"}).error().message, "--out needs a value");
  EXPECT_EQ(parse({"--out", "a", "--out=b"}, {"out"}).error().message, "--out given twice");
  EXPECT_EQ(parse({"--help"}, {"out"}).error().message, "unknown flag --help");
  auto f = parse({"--frames=12", "--quiet"}, {"frames"}, {"quiet"});
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(*f->get_int("frames", 0, 0, 100), 12);
  EXPECT_TRUE(f->has("quiet"));
  EXPECT_EQ(f->get_int("frames", 0, 0, 10).error().message, "--frames: must be in [0, 10], got 12");
}

}  // namespace
}  // namespace tacc
