#include "launch/experiments/sar_flight.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "channel_emulator/engine/emulation.hpp"
#include "launch/experiments/sar_pictures.hpp"
#include "launch/experiments/sar_report.hpp"

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::launch {
namespace {

// Two UAVs and four survivors, laid out for figures that can be worked out by hand:
//   UAV 0 at (0, 0), 10 m/s; UAV 1 at (100, 0), 5 m/s.
//   survivor 0 at (30, 40): service 2 s, deadline 10 s   (50 m from UAV 0)
//   survivor 1 at (30, 100): service 1 s, deadline 8 s   (60 m from survivor 0)
//   survivor 2 at (100, 50): service 0, no deadline       (50 m from UAV 1)
//   survivor 3 at (500, 500): deadline 100 s, on nobody's path
agent::Scenario two_uavs() {
  agent::Scenario s;
  s.name = "hand";
  s.agents.resize(2);
  s.agents[0] = {0, {0, 0}, 10.0, 2, agent::NodeKind::kProcess};
  s.agents[1] = {1, {100, 0}, 5.0, 2, agent::NodeKind::kProcess};
  s.tasks.resize(4);
  for (int k = 0; k < 4; ++k) s.tasks[k].id = k;
  s.tasks[0].position = {30, 40};
  s.tasks[0].service_time_s = 2;
  s.tasks[0].deadline_s = 10;
  s.tasks[1].position = {30, 100};
  s.tasks[1].service_time_s = 1;
  s.tasks[1].deadline_s = 8;
  s.tasks[2].position = {100, 50};
  s.tasks[3].position = {500, 500};
  s.tasks[3].deadline_s = 100;
  return s;
}

idl::RunSummary allocation(const std::vector<std::pair<int, std::vector<int>>>& paths) {
  idl::RunSummary sum;
  for (const auto& [agent, path] : paths) {
    auto* a = sum.add_assignments();
    a->set_agent(agent);
    for (int t : path) a->add_path(t);
  }
  return sum;
}

TEST(SarFlight, EachUavFliesItsPathInOrderFromItsStartAtItsSpeed) {
  // UAV 0: survivors 0 then 1; UAV 1: survivor 2 then survivor 0 (a conflict point).
  const auto o = fly_allocation(two_uavs(), allocation({{0, {0, 1}}, {1, {2, 0}}}), 1.0);
  ASSERT_EQ(o.visits.size(), 4u);
  // UAV 0 leaves at 1 s: 50 m at 10 m/s -> arrives at 6 s, serves 2 s; 60 m more -> 14 s.
  EXPECT_EQ(o.visits[0].agent, 0);
  EXPECT_EQ(o.visits[0].task, 0);
  EXPECT_DOUBLE_EQ(o.visits[0].arrive_s, 6.0);
  EXPECT_DOUBLE_EQ(o.visits[0].leave_s, 8.0);
  EXPECT_EQ(o.visits[1].task, 1);
  EXPECT_DOUBLE_EQ(o.visits[1].arrive_s, 14.0);
  EXPECT_DOUBLE_EQ(o.visits[1].leave_s, 15.0);
  // UAV 1: 50 m at 5 m/s -> 11 s (no service time); then sqrt(70^2 + 10^2) m to survivor 0.
  EXPECT_EQ(o.visits[2].agent, 1);
  EXPECT_DOUBLE_EQ(o.visits[2].arrive_s, 11.0);
  EXPECT_DOUBLE_EQ(o.visits[2].leave_s, 11.0);
  const double second = 11.0 + std::sqrt(5000.0) / 5.0;
  EXPECT_NEAR(o.visits[3].arrive_s, second, 1e-9);
  EXPECT_NEAR(o.visits[3].leave_s, second + 2.0, 1e-9);
  EXPECT_NEAR(o.makespan_s, second + 2.0, 1e-9);
}

TEST(SarFlight, TheFirstToArriveServesAndDeadlinesAreJudgedByIt) {
  const auto o = fly_allocation(two_uavs(), allocation({{0, {0, 1}}, {1, {2, 0}}}), 1.0);
  EXPECT_EQ(o.holders, (std::vector<int>{2, 1, 1, 0}));
  EXPECT_DOUBLE_EQ(o.first_arrival[0], 6.0);  // UAV 0, not UAV 1 at 25.1 s
  EXPECT_DOUBLE_EQ(o.first_arrival[1], 14.0);
  EXPECT_TRUE(std::isinf(o.first_arrival[3]));
  EXPECT_EQ(o.conflict_points, 1);
  EXPECT_FALSE(o.conflict_free);
  EXPECT_EQ(o.unassigned, 1);
  EXPECT_EQ(o.served, 3);
  // Deadlines: survivor 0 in time (6 <= 10, although UAV 1 comes late), survivor 1 late
  // (14 > 8), survivor 3 never reached.
  EXPECT_EQ(o.with_deadline, 3);
  EXPECT_EQ(o.served_by_deadline, 1);
}

TEST(SarFlight, ArrivingAtTheDeadlineIsInTimeAndALaterStartMakesItLate) {
  agent::Scenario s = two_uavs();
  s.tasks[0].deadline_s = 6.0;
  auto o = fly_allocation(s, allocation({{0, {0}}}), 1.0);
  EXPECT_EQ(o.served_by_deadline, 1);
  EXPECT_TRUE(o.conflict_free);
  EXPECT_EQ(o.unassigned, 3);
  o = fly_allocation(s, allocation({{0, {0}}}), 1.5);  // the budget took half a second more
  EXPECT_DOUBLE_EQ(o.first_arrival[0], 6.5);
  EXPECT_EQ(o.served_by_deadline, 0);
}

TEST(SarFlight, UnknownAgentsAndTasksAreSkippedAndTheRunsFiguresKept) {
  auto sum = allocation({{0, {7, 2, -1}}, {5, {0}}, {-1, {1}}});
  sum.add_lost_nodes(1);
  sum.mutable_metrics()->set_overhead_bytes_per_step(123.5);
  const auto o = fly_allocation(two_uavs(), sum, 0.0);
  ASSERT_EQ(o.visits.size(), 1u);
  EXPECT_EQ(o.visits[0].task, 2);
  // From (0, 0) to (100, 50) at 10 m/s.
  EXPECT_NEAR(o.visits[0].arrive_s, std::sqrt(12500.0) / 10.0, 1e-9);
  EXPECT_EQ(o.lost_nodes, 1);
  EXPECT_DOUBLE_EQ(o.overhead, 123.5);
}

TEST(SarReport, TheTableHasOneRowPerRunInTheGivenOrder) {
  auto sum = allocation({{0, {0, 1}}, {1, {2, 0}}});
  sum.set_valid(true);
  auto o = fly_allocation(two_uavs(), sum, 1.0);
  o.gate = "acbba";
  o.budget_s = 0.5;
  o.frames = 22;
  o.overhead = 812.4;
  const std::string md = sar_markdown(two_uavs(), 3, {o}, "tacc_sar 0.1.0: `tacc_sar --seed 3`");
  EXPECT_EQ(md.substr(0, md.find('\n')),
            "# hand (seed 3): 2 UAVs, 4 survivors, agent processes on the realtime clock");
  EXPECT_NE(md.find("| 0.5 s | acbba | 22 | no | 1 | 1 | 1/3 | 27 s | 812 | yes |\n"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("\nMade by tacc_sar 0.1.0: `tacc_sar --seed 3`.\n"), std::string::npos) << md;
  EXPECT_EQ(budget_name(1), "1");
  EXPECT_EQ(budget_name(0.25), "0.25");
}

// Issue 11: "tacc_sar --seed 2 --budgets 0.5 once showed TACC 'not conflict-free, 7 unassigned':
// the run lagged 1.3 s behind a 0.5 s budget with 194 missing uplinks; sar.md shows none of it."
TEST(SarReport, ARunThatIsNotAResultSaysSoInsteadOfItsFigures) {
  auto sum = allocation({{0, {0, 1}}, {1, {2}}});
  sum.set_valid(false);
  sum.set_failed(true);
  sum.add_invalid_reasons("the realtime clock fell 1.300 s behind the wall clock (bound 0.110 s)");
  sum.add_invalid_reasons("194 of 220 uplinks (88.2%) missed their frame; bound 5%");
  auto failed = fly_allocation(two_uavs(), sum, 0.5);
  failed.gate = "tacc";
  failed.budget_s = 0.5;
  failed.frames = 22;
  EXPECT_FALSE(failed.valid);
  EXPECT_TRUE(failed.failed);
  ASSERT_EQ(failed.invalid_reasons.size(), 2u);
  sum.set_failed(false);
  sum.clear_invalid_reasons();
  sum.add_invalid_reasons("1 of 2 node lost during the run: 1 at frame 9 (no uplink)");
  auto invalid = fly_allocation(two_uavs(), sum, 0.5);
  invalid.gate = "acbba";
  invalid.budget_s = 0.5;
  invalid.frames = 22;
  const std::string md = sar_markdown(two_uavs(), 3, {invalid, failed});
  EXPECT_NE(
      md.find("| 0.5 s | tacc | 22 | - | - | - | - | - | - | NOT A RESULT: the realtime clock "
              "fell 1.300 s behind the wall clock (bound 0.110 s); 194 of 220 uplinks (88.2%) "
              "missed their frame; bound 5% |\n"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("| no: 1 of 2 node lost during the run: 1 at frame 9 (no uplink) |\n"),
            std::string::npos)
      << md;

  const auto dir = std::filesystem::temp_directory_path() /
                   ("tacc_sar_report_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  write_sar_tables(dir, two_uavs(), 3, {invalid, failed});
  std::ifstream in(dir / "sar.csv");
  std::string header, first, second;
  std::getline(in, header);
  std::getline(in, first);
  std::getline(in, second);
  EXPECT_NE(header.find(",lost_nodes,valid,failed,invalid_reasons"), std::string::npos) << header;
  EXPECT_NE(first.find(",0,0,\"1 of 2 node lost during the run: 1 at frame 9 (no uplink)\""),
            std::string::npos)
      << first;
  EXPECT_NE(second.find(",0,1,\"the realtime clock fell"), std::string::npos) << second;
  std::filesystem::remove_all(dir);
}

// The emulator's allocation of the shipped SAR scenario (virtual nodes, the path reading), flown
// from time 0 by the study's flight model: every survivor on a path is reached by its deadline,
// at the summary's arrival_s, and summary.json says late_tasks 0. Seeds 1-5.
TEST(SarFlight, TheEmulatorsPlanFlownFromTimeZeroIsOnTimeAtItsArrivalTimes) {
  namespace fs = std::filesystem;
  auto file = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) +
                                        "/launch/scenarios/sar_10uav_20tasks.json");
  ASSERT_TRUE(file.ok());
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const auto s = *agent::resolve_scenario(*file, seed);
    ASSERT_EQ(s.distance_reading, agent::DistanceReading::kPath);
    const fs::path dir =
        fs::temp_directory_path() / ("tacc_sar_flight_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    channel::EmulationOptions o;
    o.out = dir;
    o.seed = seed;
    o.quiet = true;
    std::vector<int> ids(s.num_agents());
    for (int i = 0; i < s.num_agents(); ++i) ids[i] = i;
    std::vector<std::unique_ptr<channel::NodeHost>> hosts;
    hosts.push_back(std::make_unique<channel::VirtualHost>(s, ids, seed));
    auto sum = channel::run_emulation(
        s, o, std::vector<agent::NodeKind>(s.num_agents(), agent::NodeKind::kVirtual),
        std::move(hosts));
    fs::remove_all(dir);
    ASSERT_TRUE(sum.ok()) << sum.error().message;
    ASSERT_TRUE(sum->converged()) << "seed " << seed;
    EXPECT_EQ(sum->metrics().late_tasks(), 0) << "seed " << seed;
    const SarOutcome flown = fly_allocation(s, *sum, 0.0);
    int with_deadline_on_paths = 0;
    for (int k = 0; k < s.num_tasks(); ++k)
      with_deadline_on_paths += s.tasks[k].deadline_s && flown.holders[k] > 0;
    EXPECT_EQ(flown.served_by_deadline, with_deadline_on_paths) << "seed " << seed;
    size_t v = 0;
    for (const auto& as : sum->assignments())
      for (int i = 0; i < as.path_size(); ++i, ++v) {
        ASSERT_LT(v, flown.visits.size());
        EXPECT_NEAR(flown.visits[v].arrive_s, as.arrival_s(i), 1e-9) << "seed " << seed;
      }
  }
}

// The pictures' script: the overhead and deadlines met in both panels' titles, one labelled
// colour per UAV, the interference zones drawn, the schedule ticking only the UAVs there are.
TEST(SarPictures, EveryPanelSaysItsOverheadAndEachUavHasItsColourAndLabel) {
  namespace fs = std::filesystem;
  agent::Scenario s = two_uavs();
  s.side_m = 600;
  s.interference_zones.push_back({{200, 300}, 80, 12});
  auto sum = allocation({{0, {0, 1}}, {1, {2, 0}}});
  sum.set_valid(true);
  SarOutcome o = fly_allocation(s, sum, 1.0);
  o.gate = "acbba";
  o.overhead = 812.4;
  const fs::path dir = fs::temp_directory_path() / ("tacc_sar_pictures_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "acbba_0.5s");
  write_sar_pictures(s, dir, 0.5, {&o});
  std::ifstream in(pictures_script(dir, 0.5));
  const std::string gp((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(gp.find("set title 'acbba: conflicts, 1 unassigned, 1/3 by deadline, 812 B/frame'"),
            std::string::npos)
      << gp;
  EXPECT_NE(gp.find("set title 'acbba: 1/3 by deadline, 812 B/frame'"), std::string::npos) << gp;
  EXPECT_NE(gp.find("set xlabel 'x (m)'"), std::string::npos);
  EXPECT_NE(gp.find("set ytics 0,1,1\n"), std::string::npos) << gp;
  EXPECT_NE(gp.find("title 'interference zone'"), std::string::npos);
  std::ifstream zones(dir / "zones.dat");
  double x = 0, y = 0, r = 0;
  ASSERT_TRUE(zones >> x >> y >> r);
  EXPECT_EQ(r, 80);
  std::ifstream uavs(dir / "uavs.dat");
  std::string label0, label1;
  uint32_t colour0 = 0, colour1 = 0;
  ASSERT_TRUE(uavs >> x >> y >> label0 >> colour0 >> x >> y >> label1 >> colour1);
  EXPECT_EQ(label0, "UAV0");
  EXPECT_EQ(label1, "UAV1");
  EXPECT_NE(colour0, colour1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tacc::launch
