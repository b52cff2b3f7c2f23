// The files a training run keeps in its folder, DIR: training.csv, checkpoint.pb, policy.pb,
// best_policy.pb, selection.csv, swarms.csv (--swarms K > 1) (and their .tmp while they are
// replaced), logs/ (--mode dds), and restarts.csv and the restart_r/ folders (--restarts K).
// A fresh run refuses a folder that holds any of them unless told to replace the run (--force),
// so that no file of an old run is left beside a new one; a resumed run cuts its CSV files back
// to the checkpoint's iteration, so that a crash between checkpoints never repeats or loses a row.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "agent/common/status.hpp"

namespace tacc::trainer {

// The r of a --restarts folder name, "restart_r" with r in 1..99 written without leading zeros
// (trainer/training/restarts.hpp); nullopt for any other name.
std::optional<int> restart_folder_index(const std::string& name);

// The names of the run files (and logs/) that `dir` holds, in a fixed order; none if `dir` does
// not exist.
std::vector<std::string> run_files_in(const std::filesystem::path& dir);

// Before a fresh run: with `force` removes the run files from `dir` (nothing else); without it a
// folder that holds any is refused. Errors: invalid argument ("DIR holds a run (training.csv,
// checkpoint.pb): --resume continues it, --force replaces it"), I/O (a file that cannot be
// removed).
Status claim_run_folder(const std::filesystem::path& dir, bool force);

// Cuts the CSV file `path` back to the rows whose first column (an iteration) is at most
// `iteration`, keeping its "#" lines and its header; a last line without its newline (a write cut
// short) goes too. The file is replaced through `path`.tmp and a rename. Returns the iterations
// of the rows kept, in order. Errors: not found, corruption (a row whose first column is not an
// iteration, rows out of order), I/O. `repeated`: several rows may have one iteration (swarms.csv
// has a row per swarm), their iterations are listed once each.
Result<std::vector<int>> cut_rows_after(const std::filesystem::path& path, int iteration,
                                        bool repeated = false);

}  // namespace tacc::trainer
