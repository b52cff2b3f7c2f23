// The search-and-rescue study (section V, Fig. 5). For every budget B (the time the swarm has to
// communicate and schedule) and for ACBBA (always-transmit) and TACC (the learned gate), runs the
// scenario as agent processes over DDS on the realtime clock for B seconds (tacc_launch --clock
// realtime --frames B / frame), flies the allocation the swarm holds at the cut
// (launch/experiments/sar_flight.hpp) and writes
//   DIR/sar.csv, DIR/sar.md                        the side-by-side table (sar_report.hpp)
//   DIR/paths_<B>s.png, DIR/schedule_<B>s.png      Fig. 5's two pictures (sar_pictures.hpp)
//   DIR/<gate>_<B>s/                               each run (tacc_launch's run directory)
//   DIR/<gate>_<B>s.log                            tacc_launch's output
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agent/common/cli_flags.hpp"
#include "agent/common/status.hpp"
#include "agent/scenario/scenario.hpp"
#include "launch/experiments/sar_flight.hpp"

namespace tacc::launch {

struct SarOptions {
  std::string scenario;                 // the scenario file (required)
  std::string policy;                   // TACC's gate policy file (required)
  std::filesystem::path out;            // the study's directory (required)
  std::vector<double> budgets{0.5, 1};  // seconds, each in (0, 3600]
  std::optional<uint64_t> seed;         // empty: the scenario file's
  bool quiet = false;                   // no progress line per run
  // Where tacc_launch is; empty: next to the running program.
  std::filesystem::path bin_dir;
  // Progress and problems, one line each; empty: log::info("sar", ...).
  std::function<void(const std::string&)> report;
  // tacc_sar's command line: recorded in sar.md and told to the runs (TACC_LAUNCHED_BY).
  std::string command_line;
};

// "0.5,1": each budget a number of seconds in (0, 3600]. Errors name --budgets.
Result<std::vector<double>> parse_budgets(const std::string& list);

// tacc_sar's flags (scenario, policy, out, budgets, seed; quiet) as options. Errors are the
// flags'; --scenario, --policy and --out are required. `report` is left empty.
Result<SarOptions> sar_options(const Flags& flags);

class SarStudy {
 public:
  // Loads and resolves the scenario, checks the policy and creates the directory. Errors about a
  // flag name it first ("--gate: ..."); bad input is invalid argument, not found or corruption.
  static Result<std::unique_ptr<SarStudy>> create(const SarOptions& options);

  // Every run, then the tables and pictures. `interrupted` becoming non-zero stops it (the run
  // under way gets SIGINT). A run that could not do its job (its summary's `failed`: every node
  // lost, the realtime clock fell behind) is reported, shown as not a result in the tables, and
  // the study goes on; an invalid run is reported with its reasons. Problems have been reported
  // (options.report) when it returns: interrupted; unavailable (a run failed otherwise or its
  // summary is unreadable: the study stops; or, after the tables, some runs failed). Call once.
  Status run(const std::atomic<int>* interrupted);

  const std::string& markdown() const { return markdown_; }  // sar.md's text, after run()
  bool pictures_drawn() const { return pictures_; }          // gnuplot drew every picture
  const std::filesystem::path& out_dir() const { return out_; }
  const std::vector<SarOutcome>& outcomes() const { return outcomes_; }

 private:
  SarStudy() = default;
  void report(const std::string& line) const;
  std::string provenance_line() const;  // "tacc_sar VERSION: `command`", for sar.md

  SarOptions options_;
  std::filesystem::path scenario_path_, policy_, out_;
  uint64_t seed_ = 0;
  agent::Scenario scenario_;
  std::vector<SarOutcome> outcomes_;
  std::string markdown_;
  bool pictures_ = false;
};

}  // namespace tacc::launch
