// What the trainer reports per iteration: a row of DIR/training.csv and the progress line.
#pragma once

#include <string>

#include "idl/provenance.pb.h"
#include "trainer/training/episode_source.hpp"

namespace tacc::trainer {

// The header line of training.csv (with its newline).
extern const char* const kTrainingCsvHeader;

// What a fresh training.csv starts with, before its header: the provenance of the run that
// started it, one "# name: value" line per field that is set (tool_version, command_line,
// launched_by, scenario_file, scenario_digest, seed), each with its newline. Readers skip lines
// that start with '#' (gnuplot does; pandas with comment='#'). A resumed run cuts the file back
// to its checkpoint's iteration, adds "# resumed after iteration K: <command line>" and appends
// rows; its provenance is also in the policies it writes.
std::string training_csv_preamble(const idl::Provenance& provenance);

// One iteration: means over its episodes, the update's figures and the run's clock.
struct IterationRecord {
  int iteration = 0;  // 1-based
  int episodes = 0;
  int samples = 0;                 // after aggregation (UpdateStats::samples)
  double episode_reward = 0.0;     // mean EpisodeOutcome::mean_reward
  double conflict_ratio = 0.0;     // mean, at the episodes' ends
  double bytes_per_frame = 0.0;    // mean
  double convergence_frame = 0.0;  // mean t*
  double converged_share = 0.0;    // share of conflict-free episodes
  double lambda = 0.0;             // after the update
  double mean_cost_kb = 0.0;       // J_c of the batch
  double approx_kl = 0.0, entropy = 0.0;
  double transmit_share = 0.0;   // share of the decisions that transmitted
  double wall_s = 0.0;           // since the run (this process) started
  double decisions_per_s = 0.0;  // decisions over the time spent collecting them
  ExperienceLosses losses;       // so far
};

// The training.csv row (with its newline).
std::string training_csv_row(const IterationRecord& r);

// "iter 3/100  samples ...  N s left": `last_iteration` the run's last, `seconds_left` the
// estimate, `note` the episode source's (EpisodeSource::progress_note). No newline.
std::string progress_line(const IterationRecord& r, int last_iteration, double seconds_left,
                          const std::string& note);

}  // namespace tacc::trainer
