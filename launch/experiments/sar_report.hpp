// The search-and-rescue study's table, side by side per budget and gate:
//   DIR/sar.csv  one row per run, every figure
//   DIR/sar.md   the Markdown table (printed by tacc_sar as well)
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "agent/scenario/scenario.hpp"
#include "launch/experiments/sar_flight.hpp"

namespace tacc::launch {

// A budget as it appears in names and tables: "0.5", "1" (printf %g).
std::string budget_name(double budget_s);

// The Markdown table of `outcomes` (in their order) for scenario `s` resolved with `seed`. Its
// last column is each run's verdict ("yes", or "no:" / "NOT A RESULT:" and the reasons); a
// failed run's figures are left out ("-"). Under the table, what made it (`made_by`, if any).
std::string sar_markdown(const agent::Scenario& s, uint64_t seed,
                         const std::vector<SarOutcome>& outcomes, const std::string& made_by = "");

// Writes DIR/sar.csv (every figure, then valid, failed and the reasons joined by "; ") and
// DIR/sar.md (the text of sar_markdown); returns the Markdown.
std::string write_sar_tables(const std::filesystem::path& dir, const agent::Scenario& s,
                             uint64_t seed, const std::vector<SarOutcome>& outcomes,
                             const std::string& made_by = "");

}  // namespace tacc::launch
