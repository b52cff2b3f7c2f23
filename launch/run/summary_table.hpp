// The table tacc_launch prints after a run: whether the run is valid (and why not), the headline
// figures of DIR/summary.json (not for a run that failed: they are not a result) and one row per
// node (a lost node with why it was lost).
#pragma once

#include <cstdio>
#include <filesystem>

namespace tacc::launch {

// Prints the table of the summary at `summary_path` to `out`; nothing if it cannot be read.
void print_summary_table(const std::filesystem::path& summary_path, std::FILE* out = stdout);

}  // namespace tacc::launch
