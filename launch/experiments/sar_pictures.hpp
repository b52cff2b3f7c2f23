// Fig. 5's two pictures for one budget, the runs (ACBBA, TACC) side by side: the map (obstacles,
// UAV paths, survivors by status) and the task time schedule. Written as gnuplot data files and a
// script that tacc_sar hands to gnuplot:
//   DIR/<gate>_<B>s/{paths,tasks,schedule}.dat, DIR/obstacles.dat, DIR/pictures_<B>s.gp
//   drawing DIR/paths_<B>s.png and DIR/schedule_<B>s.png.
#pragma once

#include <filesystem>
#include <vector>

#include "agent/scenario/scenario.hpp"
#include "launch/experiments/sar_flight.hpp"

namespace tacc::launch {

// The gnuplot script of budget `budget_s` in `dir`.
std::filesystem::path pictures_script(const std::filesystem::path& dir, double budget_s);

// Writes the data files and pictures_script(dir, budget_s) for `runs` (all of that budget; each
// run's directory DIR/<gate>_<B>s must exist).
void write_sar_pictures(const agent::Scenario& s, const std::filesystem::path& dir, double budget_s,
                        const std::vector<const SarOutcome*>& runs);

}  // namespace tacc::launch
