#include "channel_emulator/metrics/episode_metrics.hpp"

#include <gtest/gtest.h>

#include "agent/scenario/scenario_generator.hpp"

namespace tacc::channel {
namespace {

agent::Scenario three_agents_two_tasks() {
  agent::GeneratorOptions g;
  g.num_agents = 3;
  g.num_tasks = 2;
  g.seed = 5;
  auto r = agent::resolve_scenario(agent::generate_scenario(g), 5);
  EXPECT_TRUE(r.ok());
  return *r;
}

void uplink(idl::FrameRecord* f, int node, std::vector<int> bundle) {
  auto* u = f->add_uplinks();
  u->set_node(node);
  for (int t : bundle) u->add_bundle(t), u->add_path(t);
}

TEST(EpisodeMetrics, ANodeThatGoesDownTakesItsConflictsAndItsTasksWithIt) {
  const agent::Scenario s = three_agents_two_tasks();
  EpisodeMetrics m(s, 10);
  idl::FrameRecord f1;
  f1.set_frame(1);
  uplink(&f1, 0, {0});
  uplink(&f1, 1, {0, 1});
  uplink(&f1, 2, {});
  f1.add_grants()->set_bytes(100);
  const FrameMetrics a = m.add(f1);
  EXPECT_EQ(a.truth.conflicted_tasks, 1);
  EXPECT_EQ(a.bytes, 100);
  EXPECT_TRUE(a.changed);

  idl::FrameRecord f2;  // node 1 goes down: task 0 is node 0's alone, task 1 unassigned
  f2.set_frame(2);
  uplink(&f2, 0, {0});
  uplink(&f2, 1, {0, 1});
  f2.add_went_down(1);
  const FrameMetrics b = m.add(f2);
  EXPECT_EQ(b.truth.conflicted_tasks, 0);
  EXPECT_GT(b.truth.reward, 0.0);  // the decrease of summed conflicts (eq. 3)
  EXPECT_TRUE(m.down(1));
  EXPECT_TRUE(m.bundle(1).empty());

  idl::FrameRecord f3;  // a down node's uplink no longer counts
  f3.set_frame(3);
  uplink(&f3, 0, {0});
  uplink(&f3, 1, {0});
  const FrameMetrics c = m.add(f3);
  EXPECT_EQ(c.truth.conflicted_tasks, 0);
  EXPECT_FALSE(c.changed);

  EXPECT_EQ(m.settled_step(), 2);
  EXPECT_EQ(m.convergence().convergence_step(), 2);  // the first frame conflict-free for good
  EXPECT_TRUE(m.convergence().converged());
  EXPECT_EQ(m.convergence().total_bytes(), 100);
  EXPECT_DOUBLE_EQ(m.mean_conflict_ratio(), (0.5 + 0 + 0) / 3);
  EXPECT_EQ(m.allocation().unassigned_tasks, 1);
}

TEST(EpisodeMetrics, UplinksNamingNoNodeOfTheScenarioAreIgnored) {
  const agent::Scenario s = three_agents_two_tasks();
  EpisodeMetrics m(s, 10);
  idl::FrameRecord f;
  f.set_frame(1);
  uplink(&f, 7, {0});
  f.add_went_down(9);
  const FrameMetrics a = m.add(f);
  EXPECT_EQ(a.truth.conflicted_tasks, 0);
  EXPECT_FALSE(a.changed);
}

}  // namespace
}  // namespace tacc::channel
