#include "agent/scenario/parameters.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "agent/scenario/scenario.hpp"

namespace tacc::agent {
namespace {

TEST(Parameters, ResolvedStructsTakeTheirDefaultsFromTheTable) {
  const Scenario s;
  EXPECT_EQ(s.channel.slots_per_frame, 64);
  EXPECT_EQ(s.channel.mtu_bits, 1000);
  EXPECT_DOUBLE_EQ(s.channel.slot_duration_us, 345.0);
  EXPECT_DOUBLE_EQ(s.channel.outage.p_good_to_bad, 0.002);
  EXPECT_EQ(s.nodes.refresh_rounds, 10);
  EXPECT_EQ(s.nodes.compute_frames_max, 3);
}

TEST(Parameters, EveryParameterRoundTripsThroughAScenarioFile) {
  // Each parameter set to a value of its own in the file comes out of resolve, and to_proto
  // writes it back to the same field.
  for (int i = 0; i < kNumParameters; ++i) {
    const ParameterSpec& p = kParameters[i];
    const double v = p.rule == Rule::kProbability ? 0.25
                     : p.id == Param::kComputeFramesMin ? 2
                     : p.id == Param::kComputeFramesMax ? 7
                                                        : p.default_value + 3;
    std::string json = std::string(R"({"map": {"side_m": 100}, "agents": [{"start": {"fixed":
        {"x": 1, "y": 1}}, "speed_mps": 1, "capacity": 1}], "discount": 1, "episode_frames": 5, )");
    const std::string path(p.path);
    const auto dot = path.find('.');
    const auto dot2 = path.find('.', dot + 1);
    std::ostringstream val;
    val << v;
    if (dot2 == std::string::npos)
      json += "\"" + path.substr(0, dot) + "\": {\"" + path.substr(dot + 1) + "\": " + val.str() +
              "}}";
    else
      json += "\"" + path.substr(0, dot) + "\": {\"" + path.substr(dot + 1, dot2 - dot - 1) +
              "\": {\"" + path.substr(dot2 + 1) + "\": " + val.str() + "}}}";
    auto file = parse_scenario_json(json);
    ASSERT_TRUE(file.ok()) << path << ": " << file.error().message;
    auto r = resolve_scenario(*file, 1);
    ASSERT_TRUE(r.ok()) << path << ": " << r.error().message;
    const std::string text = to_json(to_proto(*r));
    const std::string key = "\"" + path.substr(path.rfind('.') + 1) + "\": " + val.str();
    EXPECT_NE(text.find(key), std::string::npos) << key << " not in\n" << text;
    auto again = resolve_scenario(to_proto(*r), 1);
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(to_json(to_proto(*again)), text) << path;
  }
}

TEST(Parameters, RulesNameTheirBound) {
  EXPECT_EQ(check_parameter(parameter(Param::kQueueCapacity), 0), "must be in [1, 1024], got 0");
  EXPECT_EQ(check_parameter(parameter(Param::kQueueCapacity), 4), "");
  EXPECT_EQ(check_parameter(parameter(Param::kRangeM), -1), "must be > 0, got -1");
  EXPECT_EQ(check_parameter(parameter(Param::kObstacleLossDb), 0), "");
  EXPECT_EQ(check_parameter(parameter(Param::kOutageBadLoss), 1.5), "must be in [0, 1], got 1.5");
  EXPECT_EQ(check_parameter(parameter(Param::kRefreshRounds), 2e6),
            "must be <= 1000000, got 2000000");
  EXPECT_NE(check_parameter(parameter(Param::kTxPowerDbm), 1.0 / 0.0), "");
}

TEST(Parameters, TheReadmeTableIsTheTable) {
  std::ifstream in(std::string(TACC_SOURCE_DIR) + "/README.md");
  std::stringstream buf;
  buf << in.rdbuf();
  EXPECT_NE(buf.str().find(parameters_markdown()), std::string::npos)
      << "README.md must hold this table verbatim:\n"
      << parameters_markdown();
  EXPECT_NE(buf.str().find(limits_markdown()), std::string::npos)
      << "README.md must hold this table of limits verbatim:\n"
      << limits_markdown();
}

}  // namespace
}  // namespace tacc::agent
