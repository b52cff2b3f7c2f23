#include "channel_emulator/metrics/run_verdict.hpp"

#include <gtest/gtest.h>

#include <string>

namespace tacc::channel {
namespace {

// A summary of a 10-node run that did everything it was asked.
idl::RunSummary healthy(const std::string& clock = "virtual") {
  idl::RunSummary s;
  s.set_clock(clock);
  s.set_steps_run(136);
  s.set_episode_steps(136);
  for (int a = 0; a < 10; ++a) {
    auto* n = s.add_nodes();
    n->set_node(a);
    n->set_status("ok");
    n->set_connected(true);
  }
  s.mutable_channel()->set_expected_uplinks(1360);
  *s.mutable_verdict_bounds() = default_verdict_bounds(0.02208, clock == "realtime", 1.0);
  return s;
}

void lose(idl::RunSummary& s, int node, int frame, const std::string& why) {
  auto* n = s.mutable_nodes(node);
  n->set_status("down");
  n->set_down_at_frame(frame);
  n->set_down_reason(why);
  s.add_lost_nodes(node);
}

std::string reasons(const idl::RunSummary& s) {
  std::string out;
  for (const auto& r : s.invalid_reasons()) out += r + "\n";
  return out;
}

TEST(RunVerdict, AHealthyRunIsValid) {
  auto s = healthy();
  judge_run({}, &s);
  EXPECT_TRUE(s.valid());
  EXPECT_FALSE(s.failed());
  EXPECT_EQ(s.invalid_reasons_size(), 0);
  EXPECT_EQ(verdict_lines(s, "x: "), "");
}

TEST(RunVerdict, NoNodeEverConnectedIsAFailure) {
  auto s = healthy();
  for (int a = 0; a < 10; ++a) {
    lose(s, a, 1, "never connected");
    s.mutable_nodes(a)->set_connected(false);
    s.add_never_connected(a);
  }
  s.mutable_channel()->set_missing_uplinks(10);
  judge_run({}, &s);
  EXPECT_FALSE(s.valid());
  EXPECT_TRUE(s.failed());
  ASSERT_EQ(s.invalid_reasons_size(), 1) << reasons(s);
  EXPECT_EQ(s.invalid_reasons(0), "no node ever connected (10 of 10): nothing ran");
  EXPECT_NE(verdict_lines(s, "tacc_channel: ").find("tacc_channel: run FAILED (not a result):\n"),
            std::string::npos);
}

TEST(RunVerdict, EveryNodeLostIsAFailureThatNamesThem) {
  auto s = healthy();
  for (int a = 0; a < 10; ++a) lose(s, a, 30 + a, "no uplink");
  s.mutable_channel()->set_missing_uplinks(10);
  judge_run({}, &s);
  EXPECT_TRUE(s.failed());
  EXPECT_NE(reasons(s).find("every node was lost (10 of 10)"), std::string::npos) << reasons(s);
  EXPECT_NE(reasons(s).find("0 at frame 30 (no uplink)"), std::string::npos) << reasons(s);
}

TEST(RunVerdict, SomeNodesNeverConnectedOrLostMakeItInvalidNotFailed) {
  auto s = healthy();
  lose(s, 2, 1, "never connected");
  s.mutable_nodes(2)->set_connected(false);
  s.add_never_connected(2);
  lose(s, 7, 57, "no uplink");
  s.mutable_channel()->set_missing_uplinks(2);
  judge_run({}, &s);
  EXPECT_FALSE(s.valid());
  EXPECT_FALSE(s.failed());
  EXPECT_NE(reasons(s).find("node 2 never connected (1 of 10)"), std::string::npos) << reasons(s);
  EXPECT_NE(reasons(s).find("1 of 10 node lost during the run: 7 at frame 57 (no uplink)"),
            std::string::npos)
      << reasons(s);
  EXPECT_EQ(reasons(s).find("missed their frame"), std::string::npos) << reasons(s);
}

TEST(RunVerdict, NonFiniteBidsAreAReason) {
  auto s = healthy();
  for (int a = 0; a < 10; ++a) lose(s, a, 1, "uplinks refused: bid message: non-finite bid");
  judge_run({{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}}, &s);
  EXPECT_TRUE(s.failed());
  EXPECT_NE(reasons(s).find("nodes 0-9 sent non-finite bids"), std::string::npos) << reasons(s);
  EXPECT_TRUE(is_non_finite_bid("bid message: entry 3: non-finite bid"));
  EXPECT_FALSE(is_non_finite_bid("duplicate task"));
}

TEST(RunVerdict, RealtimeLagBeyondTheBoundIsRefusedAsAResult) {
  auto s = healthy("realtime");
  EXPECT_NEAR(s.verdict_bounds().max_lag_s(), kMaxLagFrames * 0.02208, 1e-12);
  s.mutable_realtime()->set_max_lag_s(0.9 * s.verdict_bounds().max_lag_s());
  judge_run({}, &s);
  EXPECT_TRUE(s.valid()) << reasons(s);
  s.mutable_realtime()->set_max_lag_s(1.3);
  judge_run({}, &s);
  EXPECT_TRUE(s.failed());
  EXPECT_NE(
      reasons(s).find("the realtime clock fell 1.300 s behind the wall clock (bound 0.110 s)"),
      std::string::npos)
      << reasons(s);
  // The virtual clock has no lag bound.
  auto v = healthy();
  v.mutable_realtime()->set_max_lag_s(5);
  judge_run({}, &v);
  EXPECT_TRUE(v.valid());
}

TEST(RunVerdict, MissingUplinksAboveTheShareAreAReason) {
  auto s = healthy("realtime");
  s.mutable_channel()->set_missing_uplinks(68);  // 5% of 1360
  judge_run({}, &s);
  EXPECT_TRUE(s.valid()) << reasons(s);
  s.mutable_channel()->set_missing_uplinks(194);
  s.mutable_channel()->set_late_uplinks(12);
  judge_run({}, &s);
  EXPECT_FALSE(s.valid());
  EXPECT_FALSE(s.failed());
  EXPECT_NE(reasons(s).find("194 of 1360 uplinks (14.3%) missed their frame (12 arrived late); "
                            "bound 5%"),
            std::string::npos)
      << reasons(s);
}

TEST(RunVerdict, AnInterruptedRunSaysSo) {
  auto s = healthy();
  s.set_steps_run(37);
  s.set_episode_steps(4000);
  s.set_interrupted(true);
  judge_run({}, &s);
  EXPECT_FALSE(s.valid());
  EXPECT_FALSE(s.failed());
  EXPECT_EQ(reasons(s), "interrupted after 37 of 4000 frames\n");
}

TEST(RunVerdict, BoundsOfZeroAreNotJudged) {
  auto s = healthy("realtime");
  s.clear_verdict_bounds();  // a record written before the verdict
  s.mutable_realtime()->set_max_lag_s(3);
  s.mutable_channel()->set_missing_uplinks(1000);
  judge_run({}, &s);
  EXPECT_TRUE(s.valid()) << reasons(s);
}

TEST(RunVerdict, NodeListsAreShort) {
  EXPECT_EQ(node_list({}), "");
  EXPECT_EQ(node_list({3}), "3");
  EXPECT_EQ(node_list({9, 0, 1, 2, 3, 4, 5, 6, 7, 8}), "0-9");
  EXPECT_EQ(node_list({1, 4, 5, 6, 9, 4}), "1, 4-6, 9");
  EXPECT_EQ(node_list({2, 3}), "2, 3");
}

}  // namespace
}  // namespace tacc::channel
