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
  EXPECT_EQ(parse({"--quiet=1"}, {"out"}, {"quiet"}).error().message, "--quiet takes no value");
}

TEST(Flags, KeepTheirBehaviourOtherwise) {
  EXPECT_EQ(parse({"--bogus"}, {"out"}).error().message, "unknown flag --bogus");
  EXPECT_EQ(parse({"stray"}, {"out"}).error().message, "unexpected argument 'stray'");
  EXPECT_EQ(parse({"--out"}, {"out"}).error().message, "--out needs a value");
  EXPECT_EQ(parse({"--out", "a", "--out=b"}, {"out"}).error().message, "--out given twice");
  EXPECT_EQ(parse({"--bogus=3", "x"}, {"out"}).error().message, "unknown flag --bogus");
  EXPECT_EQ(parse({"-x"}, {"out"}).error().message, "unknown flag -x");
  EXPECT_EQ(parse({"--out="}, {"out"}).error().message, "--out needs a value");
  EXPECT_EQ(parse({"--quiet", "--quiet"}, {}, {"quiet"}).error().message, "--quiet given twice");
  auto f = parse({"--frames=12", "--quiet"}, {"frames"}, {"quiet"});
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(*f->get_int("frames", 0, 0, 100), 12);
  EXPECT_TRUE(f->has("quiet"));
  EXPECT_EQ(f->get_int("frames", 0, 0, 10).error().message, "--frames: must be in [0, 10], got 12");
}

// A tool's table, as the tools declare theirs.
const ToolFlags& tool() {
  static const ToolFlags t{"tacc_tool",
                           "Does a thing.",
                           {flag_required("scenario", "FILE", "the scenario"),
                            flag_value("frames", "N", "frames to run, 0 for the scenario's", "0"),
                            flag_value("clock", "virtual|realtime", "the clock", "virtual"),
                            flag_switch("quiet", "no progress line")},
                           "Exit codes: 0 done."};
  return t;
}

Result<Flags> parse_tool(std::vector<std::string> args) {
  args.insert(args.begin(), "tacc_tool");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return Flags::parse(static_cast<int>(argv.size()), argv.data(), tool());
}

TEST(Flags, EveryToolAnswersHelpShortAndLong) {
  for (const char* h : {"-h", "--help"}) {
    auto f = parse_tool({h});
    ASSERT_TRUE(f.ok()) << h << ": " << f.error().message;
    EXPECT_TRUE(f->help_requested()) << h;
    EXPECT_FALSE(f->version_requested()) << h;
  }
  // The benchmarks' tables without help texts too.
  auto g = parse({"--help"}, {"out"});
  ASSERT_TRUE(g.ok()) << g.error().message;
  EXPECT_TRUE(g->help_requested());
}

TEST(Flags, NegativeNumbersAreValuesForTheToolToRefuse) {
  auto f = parse_tool({"--frames", "-5"});
  ASSERT_TRUE(f.ok()) << f.error().message;
  EXPECT_EQ(f->get_int("frames", 0, 0, 100).error().message,
            "--frames: must be in [0, 100], got -5");
}

TEST(Flags, TheUsageLineIsMadeFromTheTable) {
  EXPECT_EQ(tool().usage(),
            "usage: tacc_tool --scenario FILE [--frames N] [--clock virtual|realtime] [--quiet] "
            "[-h|--help]\n"
            "         [--version]\n");
  EXPECT_EQ(tool().names(),
            (std::vector<std::string>{"scenario", "frames", "clock", "quiet", "help", "version"}));
  const Error e = usage_error(tool(), "--frames: bad");
  EXPECT_EQ(e.code, Code::kInvalidArgument);
  EXPECT_EQ(e.message, "--frames: bad\n" + tool().usage().substr(0, tool().usage().size() - 1));
}

TEST(Flags, HelpWrapsDescriptionsUnderTheirColumn) {
  ToolFlags t = tool();
  t.flags.push_back(flag_value(
      "long", "X", std::string(30, 'a') + " " + std::string(30, 'b') + " " + std::string(30, 'c')));
  const std::string help = t.help();
  for (size_t at = 0, end; at < help.size(); at = end + 1) {
    end = help.find('\n', at);
    EXPECT_LE(end - at, 100u) << help.substr(at, end - at);
  }
  EXPECT_NE(help.find(std::string(30, 'b') + "\n" + std::string(34, ' ') + std::string(30, 'c')),
            std::string::npos)
      << help;
}

TEST(Flags, HelpNamesEveryFlagWithItsDescriptionAndDefault) {
  const std::string help = tool().help();
  EXPECT_EQ(help.rfind(tool().usage(), 0), 0u) << help;  // the usage first
  for (const char* part :
       {"Does a thing.", "--scenario FILE", "the scenario (required)", "--frames N",
        "frames to run, 0 for the scenario's (default: 0)", "the clock (default: virtual)",
        "--quiet", "no progress line", "-h,--help", "--version", "Exit codes: 0 done."})
    EXPECT_NE(help.find(part), std::string::npos) << part << "\n" << help;
}

// Every item of a list is kept, empty ones too, so that "0.4," is named as bad input rather
// than read as "0.4".
TEST(Flags, ListsKeepEveryItemSoThatEmptyOnesAreNamed) {
  using V = std::vector<std::string>;
  EXPECT_EQ(split_list(""), V{});
  EXPECT_EQ(split_list("a"), V{"a"});
  EXPECT_EQ(split_list("0.4,0.3"), (V{"0.4", "0.3"}));
  EXPECT_EQ(split_list("a,"), (V{"a", ""}));
  EXPECT_EQ(split_list(",a"), (V{"", "a"}));
  EXPECT_EQ(split_list("a,,b"), (V{"a", "", "b"}));
  EXPECT_EQ(split_list("1-3;5", ';'), (V{"1-3", "5"}));
}

}  // namespace
}  // namespace tacc
