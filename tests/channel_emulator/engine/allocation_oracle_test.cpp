// The oracle tests of the allocation core, on random scenarios with deadlines from
// agent::generate_scenario, with the path reading of eq. 22-24 (the default) unless named
// otherwise (agent/allocation/scoring.hpp):
//  (a) CBBA over the ideal medium against the centralised sequential greedy on the same warped
//      bids (SGA, agent/allocation/sga.hpp): equal on 199 of seeds 1-200. The exception is not
//      an artefact of warping (below); what holds on all 200 is the strongest property we found:
//      conflict-free convergence to a CBBA fixed point (no agent can add a task) whose bundles
//      are exactly what bundle construction makes of their own tasks in order.
//  (b) ACBBA over the ideal medium converges conflict-free to such a fixed point; under 20% loss
//      with random delay and reordering on >= 99%, on all with the staleness refresh.
//  (c) every planned path, flown (each UAV its path in order at its speed, serving each task),
//      has no late task, and earns the reported score to 1e-9 relative;
//  (d) arrival_s is the flown arrival and never decreases along a path.
// With the start reading (the reading before issue 10, DMG) CBBA equals SGA on all 200, as it
// always did.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "agent/allocation/sga.hpp"
#include "agent/common/random.hpp"
#include "agent/scenario/scenario_generator.hpp"
#include "channel_emulator/engine/allocation_run.hpp"
#include "channel_emulator/engine/allocation_runner.hpp"
#include "tests/agent/allocation/flight_oracle.hpp"

namespace tacc::channel {
namespace {

agent::Scenario random_scenario(uint64_t seed,
                                agent::DistanceReading reading = agent::DistanceReading::kPath) {
  Rng rng(seed * 7919);
  agent::GeneratorOptions g;
  g.num_agents = 2 + static_cast<int>(rng.below(7));  // 2..8
  g.num_tasks = 2 + static_cast<int>(rng.below(15));  // 2..16
  g.capacity = 1 + static_cast<int>(rng.below(4));    // 1..4: sometimes binding, sometimes not
  g.deadline_fraction = 0.3;
  g.seed = seed;
  auto r = agent::resolve_scenario(agent::generate_scenario(g), seed);
  EXPECT_TRUE(r.ok()) << r.error().message;
  r->distance_reading = reading;
  return *r;
}

// The family of the probe: 2-12 UAVs, 4-30 tasks, capacity 1-5, half with deadlines.
agent::Scenario wide_scenario(uint64_t seed, agent::DistanceReading reading) {
  Rng rng(seed * 104729);
  agent::GeneratorOptions g;
  g.num_agents = 2 + static_cast<int>(rng.below(11));  // 2..12
  g.num_tasks = 4 + static_cast<int>(rng.below(27));   // 4..30
  g.capacity = 1 + static_cast<int>(rng.below(5));     // 1..5
  g.deadline_fraction = 0.5;
  g.seed = seed;
  auto r = agent::resolve_scenario(agent::generate_scenario(g), seed);
  EXPECT_TRUE(r.ok()) << r.error().message;
  r->distance_reading = reading;
  return *r;
}

// CBBA's fixed point, given that the allocation is conflict-free: no agent with spare capacity
// can win a task it does not hold, with the bid build_bundle would make for it (warped with the
// path reading) against the holder's announced bid. "" if it holds, else the first violation.
std::string fixed_point_violation(const agent::Scenario& s,
                                  const std::vector<agent::Bundle>& bundles) {
  std::vector<agent::TaskBelief> held(s.num_tasks());
  for (int a = 0; a < s.num_agents(); ++a)
    for (size_t i = 0; i < bundles[a].tasks.size(); ++i)
      held[bundles[a].tasks[i]] = {a, bundles[a].bids[i], 1};
  for (int a = 0; a < s.num_agents(); ++a) {
    const agent::Scorer sc(s, a);
    const agent::Bundle& b = bundles[a];
    if (static_cast<int>(b.tasks.size()) >= sc.capacity()) continue;
    for (int k = 0; k < s.num_tasks(); ++k) {
      if (b.contains(k)) continue;
      const auto ins = sc.best_insertion(b.path, k);
      if (!ins.feasible()) continue;
      agent::Bid bid = agent::quantize_bid(ins.gain);
      if (sc.warps_bids() && !b.bids.empty())
        bid = std::min(bid, *std::min_element(b.bids.begin(), b.bids.end()));
      if (agent::can_win(bid, a, held[k]))
        return "agent " + std::to_string(a) + " could still win task " + std::to_string(k) +
               " with " + std::to_string(bid) + " against " + std::to_string(held[k].bid);
    }
  }
  return "";
}

// Every bundle is what bundle construction makes of its own tasks in the order they were added:
// inserting them one by one at their best positions gives its path, and each bid is the
// quantised marginal gain at that moment (warped with the path reading).
std::string bundle_violation(const agent::Scenario& s, const std::vector<agent::Bundle>& bundles) {
  for (int a = 0; a < s.num_agents(); ++a) {
    const agent::Scorer sc(s, a);
    const agent::Bundle& b = bundles[a];
    std::vector<int> path;
    agent::Bid cap = 0.0f;
    for (size_t i = 0; i < b.tasks.size(); ++i) {
      const auto ins = sc.best_insertion(path, b.tasks[i]);
      if (!ins.feasible()) return "agent " + std::to_string(a) + ": infeasible task in bundle";
      agent::Bid bid = agent::quantize_bid(ins.gain);
      if (sc.warps_bids() && i > 0) bid = std::min(bid, cap);
      if (bid != b.bids[i])
        return "agent " + std::to_string(a) + " task " + std::to_string(b.tasks[i]) + ": bid " +
               std::to_string(b.bids[i]) + ", construction gives " + std::to_string(bid);
      if (sc.warps_bids() && i > 0 && b.bids[i] > b.bids[i - 1])
        return "agent " + std::to_string(a) + ": warped bids increase along the bundle";
      cap = i == 0 ? bid : std::min(cap, bid);
      path.insert(path.begin() + ins.position, b.tasks[i]);
    }
    if (path != b.path) return "agent " + std::to_string(a) + ": path is not the insertions'";
  }
  return "";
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

// (a) Seed 66 is the exception (3 agents, 13 tasks, capacity 4). In step 1, agent 0 bids on task
// 8 while it holds task 10 (0.11633, after 10 in its bundle); agent 1, SGA's winner of 8, bids
// 0.11583. Agent 0 loses 10 to agent 1 in step 2 and resets 8, but in that same step agent 1
// hears the stale 0.11633, is outbid on 8 and fills its bundle behind 10 with task 11 (0.08354).
// In step 3 agent 0's rebuilt claim on 8 arrives at 0.11234, which agent 1 would beat with
// 0.11583 from [10], but its bundle is [10, 11] now and its warped bid on 8 is at most 0.08354:
// agent 0 keeps 8. Nothing in this needs a non-DMG score (agent 0's stale bid is below its bid
// on 8 alone, 0.2704): it is a bid made from a bundle the bidder then loses, reaching an agent
// before the release does; the start reading's DMG scores simply never produced one on these
// 200 seeds. So the exact equality is a property of most runs, not of the algorithm; the
// fixed point and the construction of every bundle are.
TEST(AllocationOracle, CbbaOverTheIdealMediumEqualsSequentialGreedyOnWarpedBidsBut1In200) {
  int equal = 0;
  std::string different;
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const auto s = random_scenario(seed);
    const RunResult r = run_ideal(s, AllocationAlgorithm::kCbba);
    ASSERT_TRUE(r.converged) << "seed " << seed;
    ASSERT_EQ(r.quality.conflicted_tasks, 0) << "seed " << seed;
    EXPECT_EQ(fixed_point_violation(s, r.bundles), "") << "seed " << seed;
    EXPECT_EQ(bundle_violation(s, r.bundles), "") << "seed " << seed;
    EXPECT_EQ(bundle_violation(s, agent::sequential_greedy(s)), "") << "seed " << seed << " (SGA)";
    if (equals_sga(s, r))
      ++equal;
    else
      different += " " + std::to_string(seed);
  }
  std::printf("CBBA ideal, path reading: %d/200 equal to SGA on warped bids; different:%s\n", equal,
              different.c_str());
  EXPECT_GE(equal, 199) << "different:" << different;
}

TEST(AllocationOracle, StartReadingCbbaOverTheIdealMediumEqualsSequentialGreedy) {
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    const auto s = random_scenario(seed, agent::DistanceReading::kStart);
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
    EXPECT_EQ(fixed_point_violation(s, r.bundles), "") << "seed " << seed;
    EXPECT_EQ(bundle_violation(s, r.bundles), "") << "seed " << seed;
    equal_to_sga += equals_sga(s, r);
  }
  // Not a property ACBBA promises (asynchronous claims, see (a)); printed for the record.
  std::printf("ACBBA ideal: 200/200 checked, %d/200 equal to SGA\n", equal_to_sga);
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

using agent::testing::Flight;
using agent::testing::fly;

struct FlownTally {
  int runs = 0, assigned = 0, late = 0, scenarios_late = 0, arrival_decreases = 0;
  int in_conflict = 0;  // allocations not conflict-free at the end
  double planned = 0.0, flown = 0.0;
  std::string failures;
};

// Flies every assignment of the run's summary (what tacc_allocate writes) and compares.
void fly_summary(const agent::Scenario& s, const RunOptions& o, const RunResult& r,
                 const std::string& what, FlownTally* t) {
  const idl::RunSummary sum = make_allocation_summary(s, o, "test", s.seed, r, 0.0);
  ++t->runs;
  t->in_conflict += r.quality.conflicted_tasks > 0;
  int late = 0;
  double flown_total = 0.0;
  for (const auto& as : sum.assignments()) {
    const Flight f = fly(s, as.agent(), as.path());
    t->assigned += as.path_size();
    late += f.late;
    flown_total += f.reward;
    t->planned += as.score();
    t->flown += f.reward;
    const double scale = std::max(std::abs(as.score()), std::abs(f.reward));
    if (std::abs(as.score() - f.reward) > 1e-9 * scale && t->failures.size() < 2000)
      t->failures += what + " agent " + std::to_string(as.agent()) + ": reported " +
                     std::to_string(as.score()) + ", flown " + std::to_string(f.reward) + "\n";
    for (int i = 0; i < as.arrival_s_size(); ++i) {
      if (i > 0 && as.arrival_s(i) < as.arrival_s(i - 1)) ++t->arrival_decreases;
      if (std::abs(as.arrival_s(i) - f.arrival_s[i]) > 1e-9 * std::max(1.0, f.arrival_s[i]) &&
          t->failures.size() < 2000)
        t->failures += what + " agent " + std::to_string(as.agent()) + ": arrival_s " +
                       std::to_string(as.arrival_s(i)) + ", flown " +
                       std::to_string(f.arrival_s[i]) + "\n";
    }
  }
  t->late += late;
  t->scenarios_late += late > 0;
  if (late != sum.metrics().late_tasks() && t->failures.size() < 2000)
    t->failures += what + ": late_tasks " + std::to_string(sum.metrics().late_tasks()) +
                   ", flown late " + std::to_string(late) + "\n";
  if (r.quality.conflicted_tasks == 0 &&
      std::abs(flown_total - sum.metrics().total_reward()) >
          1e-9 * std::max(1.0, std::abs(flown_total)) &&
      t->failures.size() < 2000)
    t->failures += what + ": total_reward " + std::to_string(sum.metrics().total_reward()) +
                   ", flown " + std::to_string(flown_total) + "\n";
}

FlownTally fly_all(agent::DistanceReading reading) {
  FlownTally t;
  for (uint64_t seed = 1; seed <= 250; ++seed) {
    const auto s = wide_scenario(seed, reading);
    for (auto algorithm :
         {AllocationAlgorithm::kSga, AllocationAlgorithm::kCbba, AllocationAlgorithm::kAcbba}) {
      RunOptions o;
      o.algorithm = algorithm;
      IdealMedium ideal(s.num_agents());
      fly_summary(s, o, run_allocation(s, ideal, o),
                  "seed " + std::to_string(seed) + " " + to_string(algorithm), &t);
    }
    RunOptions o;
    o.algorithm = AllocationAlgorithm::kAcbba;
    o.acbba_refresh_period_steps = 10;
    LossyMediumOptions lo;
    lo.seed = seed;
    LossyMedium lossy(s.num_agents(), lo);
    fly_summary(s, o, run_allocation(s, lossy, o), "seed " + std::to_string(seed) + " lossy", &t);
  }
  return t;
}

// (c) and (d) on 250 scenarios of the family, for SGA, CBBA, ACBBA (ideal) and ACBBA
// under 20% loss with the refresh: 1000 allocations.
TEST(AllocationOracle, PlannedPathsFlownAreOnTimeAndEarnWhatIsReported) {
  const FlownTally t = fly_all(agent::DistanceReading::kPath);
  std::printf(
      "path reading: %d allocations, %d assigned tasks, %d flown late, planned %.4f flown %.4f\n",
      t.runs, t.assigned, t.late, t.planned, t.flown);
  EXPECT_EQ(t.runs, 1000);
  EXPECT_EQ(t.in_conflict, 0);  // (b) on this family too, lossy runs included
  EXPECT_EQ(t.late, 0);
  EXPECT_EQ(t.arrival_decreases, 0);
  EXPECT_EQ(t.failures, "");
  EXPECT_GT(t.assigned, 5000);
}

// What the start reading's plans do when flown, the fault of issue 10 (kept for old results).
TEST(AllocationOracle, StartReadingPlansFlownAreLateAndEarnLessThanReported) {
  const FlownTally t = fly_all(agent::DistanceReading::kStart);
  std::printf(
      "start reading: %d allocations, %d assigned tasks, %d flown late in %d allocations; "
      "planned %.4f, flown %.4f (planned %.1f%% above flown); %d decreasing arrival_s\n",
      t.runs, t.assigned, t.late, t.scenarios_late, t.planned, t.flown,
      100.0 * (t.planned / t.flown - 1.0), t.arrival_decreases);
  EXPECT_GT(t.late, 0);
  EXPECT_GT(t.planned, 1.2 * t.flown);
  EXPECT_GT(t.arrival_decreases, 0);
}

// A limit found with the path reading, not repaired here (the tables are the papers'): over the
// ideal medium, ACBBA with 30 agents reaches a conflict-free allocation on every seed, but on a
// few it never falls silent. An agent claims a task, loses an earlier task of its bundle in the
// next step and releases the claim without making it again (with the path reading the task was
// worth its bid only next to the task it lost; under DMG a released task is worth as much or
// more, and is usually claimed again at once, which hides this). Its reset ("none", stamped now)
// and the other agents' relays of its old claim reach each receiver in the same step; row 28
// (sender: a third agent wins, receiver: none) updates whatever the timestamps, so whoever hears
// a relay after the reset takes the dead claim back and relays it again, and the claimant
// answers each relay with a fresh reset (row 16). Nobody holds the task in a conflict: t* is
// unaffected, but every agent sends one entry per step for the rest of the episode. Seeds
// 1-50: 4 never settle (23, 33, 43, 47); with the start reading, none.
TEST(AllocationOracle, AcbbaWith30AgentsIsConflictFreeOnAllButNeverFallsSilentOnAFew) {
  std::string silent_never;
  int settled = 0;
  for (uint64_t seed = 1; seed <= 50; ++seed) {
    agent::GeneratorOptions g;
    g.num_agents = 30;
    g.num_tasks = 60;
    g.side_m = 4000.0 * std::sqrt(3.0);
    g.seed = seed;
    g.episode_frames = 200;
    const auto s = *agent::resolve_scenario(agent::generate_scenario(g), seed);
    const RunResult r = run_ideal(s, AllocationAlgorithm::kAcbba);
    EXPECT_TRUE(r.converged) << "seed " << seed;
    EXPECT_LT(r.convergence_step, 20) << "seed " << seed;
    if (r.steps_run < r.episode_steps)
      ++settled;
    else
      silent_never += " " + std::to_string(seed);
  }
  std::printf("ACBBA ideal, 30 agents: %d/50 fall silent; never:%s\n", settled,
              silent_never.c_str());
  EXPECT_GE(settled, 45) << "never silent:" << silent_never;
}

}  // namespace
}  // namespace tacc::channel
