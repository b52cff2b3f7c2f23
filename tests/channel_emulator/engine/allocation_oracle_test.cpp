// The oracle tests of the allocation core, on 200 random scenarios each (seeds 1-200):
//  - CBBA over the ideal medium returns exactly the SGA allocation (DMG scoring);
//  - ACBBA over the ideal medium converges conflict-free;
//  - ACBBA under 20% loss with random delay (1-3 steps) and reordering converges on >= 99%.
#include <gtest/gtest.h>

#include <cstdio>

#include "agent/allocation/sga.hpp"
#include "agent/common/random.hpp"
#include "agent/scenario/scenario_generator.hpp"
#include "channel_emulator/engine/allocation_runner.hpp"

namespace tacc::channel {
namespace {

agent::Scenario random_scenario(uint64_t seed) {
  Rng rng(seed * 7919);
  agent::GeneratorOptions g;
  g.num_agents = 2 + static_cast<int>(rng.below(7));  // 2..8
  g.num_tasks = 2 + static_cast<int>(rng.below(15));  // 2..16
  g.capacity = 1 + static_cast<int>(rng.below(4));    // 1..4: sometimes binding, sometimes not
  g.deadline_fraction = 0.3;
  g.seed = seed;
  auto r = agent::resolve_scenario(agent::generate_scenario(g), seed);
  EXPECT_TRUE(r.ok()) << r.error().message;
  return *r;
}

std::string describe(const std::vector<agent::Bundle>& b) {
  std::string out;
  for (size_t a = 0; a < b.size(); ++a) {
    out += std::to_string(a) + ":[";
    for (int t : b[a].path) out += std::to_string(t) + " ";
    out += "] ";
  }
  return out;
}

bool equals_sga(const agent::Scenario& s, const RunResult& r) {
  const auto sga = agent::sequential_greedy(s);
  for (int a = 0; a < s.num_agents(); ++a)
    if (r.bundles[a].path != sga[a].path) return false;
  return true;
}

RunResult run_ideal(const agent::Scenario& s, AllocationAlgorithm algorithm) {
  IdealMedium medium(s.num_agents());
  RunOptions o;
  o.algorithm = algorithm;
  return run_allocation(s, medium, o);
}

TEST(AllocationOracle, CbbaOverTheIdealMediumEqualsSequentialGreedy) {
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const auto s = random_scenario(seed);
    const RunResult r = run_ideal(s, AllocationAlgorithm::kCbba);
    const auto sga = agent::sequential_greedy(s);
    ASSERT_TRUE(r.converged) << "seed " << seed;
    for (int a = 0; a < s.num_agents(); ++a) {
      EXPECT_EQ(r.bundles[a].tasks, sga[a].tasks) << "seed " << seed << " agent " << a;
      EXPECT_EQ(r.bundles[a].path, sga[a].path)
          << "seed " << seed << "\ncbba " << describe(r.bundles) << "\nsga  " << describe(sga);
    }
  }
}

TEST(AllocationOracle, AcbbaOverTheIdealMediumConvergesConflictFree) {
  int equal_to_sga = 0;
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const auto s = random_scenario(seed);
    const RunResult r = run_ideal(s, AllocationAlgorithm::kAcbba);
    EXPECT_TRUE(r.converged) << "seed " << seed;
    EXPECT_EQ(r.quality.conflicted_tasks, 0) << "seed " << seed;
    EXPECT_LT(r.steps_run, r.episode_steps) << "seed " << seed << ": never settled";
    equal_to_sga += equals_sga(s, r);
  }
  std::printf("ACBBA ideal: 200/200 checked, %d/200 equal to SGA\n", equal_to_sga);
  // Under DMG, ACBBA over a reliable medium also reaches the greedy allocation.
  EXPECT_EQ(equal_to_sga, 200);
}

// The table exactly as published behaves the same on scenarios without exactly tied bids.
TEST(AllocationOracle, AcbbaPaperTableOverTheIdealMediumConvergesConflictFree) {
  int converged = 0, equal_to_sga = 0;
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const auto s = random_scenario(seed);
    IdealMedium medium(s.num_agents());
    RunOptions o;
    o.algorithm = AllocationAlgorithm::kAcbba;
    o.acbba_rules = agent::AcbbaRules::kPaper;
    const RunResult r = run_allocation(s, medium, o);
    converged += r.converged;
    equal_to_sga += equals_sga(s, r);
  }
  std::printf("ACBBA ideal, paper table: %d/200 converged, %d/200 equal to SGA\n", converged,
              equal_to_sga);
  EXPECT_EQ(converged, 200);
}

// Exactly tied bids: 6 agents launched from 2 points (3 identical agents each), 9 tasks drawn
// per seed. Both table versions must resolve the ties, over the ideal and the lossy medium.
TEST(AllocationOracle, AcbbaResolvesExactlyTiedBids) {
  for (auto rules : {agent::AcbbaRules::kTotalOrder, agent::AcbbaRules::kPaper}) {
    for (bool lossy : {false, true}) {
      int converged = 0;
      for (uint64_t seed = 1; seed <= 60; ++seed) {
        agent::Scenario s;
        s.side_m = 3000;
        s.discount = 0.99;
        s.episode_frames = 300;
        for (int a = 0; a < 6; ++a) s.agents.push_back({a, {100.0 + (a % 2) * 2000, 100}, 20.0, 2});
        Rng rng(seed);
        for (int k = 0; k < 9; ++k) {
          agent::TaskSpec t;
          t.id = k;
          t.position = {rng.uniform(0, 3000), rng.uniform(0, 3000)};
          t.service_time_s = 5;
          s.tasks.push_back(t);
        }
        RunOptions o;
        o.algorithm = AllocationAlgorithm::kAcbba;
        o.acbba_rules = rules;
        IdealMedium ideal(6);
        LossyMediumOptions lo;
        lo.seed = seed;
        LossyMedium lossy_medium(6, lo);
        const RunResult r =
            lossy ? run_allocation(s, lossy_medium, o) : run_allocation(s, ideal, o);
        converged += r.converged && r.quality.unassigned_tasks == 0;
      }
      EXPECT_EQ(converged, 60) << (rules == agent::AcbbaRules::kPaper ? "paper" : "total-order")
                               << (lossy ? " lossy" : " ideal");
    }
  }
}

struct LossyOutcome {
  int converged = 0;
  int equal_to_sga = 0;
  std::string failures;
};

LossyOutcome run_lossy(int refresh_period_steps) {
  LossyOutcome out;
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const auto s = random_scenario(seed);
    LossyMediumOptions lo;
    lo.loss_probability = 0.2;
    lo.max_delay_steps = 3;
    lo.seed = seed;
    LossyMedium medium(s.num_agents(), lo);
    RunOptions o;
    o.algorithm = AllocationAlgorithm::kAcbba;
    o.acbba_refresh_period_steps = refresh_period_steps;
    const RunResult r = run_allocation(s, medium, o);
    if (r.converged) {
      ++out.converged;
    } else {
      out.failures += "  seed " + std::to_string(seed) + ": " +
                      std::to_string(r.quality.conflicted_tasks) +
                      " conflicted task(s) after step " + std::to_string(r.steps_run) +
                      (r.steps_run < r.episode_steps ? " (silent: no traffic left)" : "") + "\n";
    }
    out.equal_to_sga += equals_sga(s, r);
  }
  std::printf(
      "ACBBA 20%% loss, delay 1-3, reordering, refresh %d: %d/200 converged, %d/200 equal to "
      "SGA\n%s",
      refresh_period_steps, out.converged, out.equal_to_sga, out.failures.c_str());
  return out;
}

// The protocol as published: a lost last message is never repaired (a receiver keeps a stale
// claim and nobody has anything left to say), which is what the rare failure looks like.
TEST(AllocationOracle, AcbbaUnderLossDelayAndReorderingConvergesOnAtLeast99Percent) {
  const LossyOutcome o = run_lossy(0);
  EXPECT_GE(o.converged, 198) << o.failures;
}

// With the staleness refresh (every agent resends what it knows after 10 silent steps), losses
// are repaired and every run converges.
TEST(AllocationOracle, AcbbaWithStalenessRefreshConvergesOnAllUnderLoss) {
  const LossyOutcome o = run_lossy(10);
  EXPECT_EQ(o.converged, 200) << o.failures;
}

}  // namespace
}  // namespace tacc::channel
