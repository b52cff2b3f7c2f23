// The files tacc_allocate leaves: DIR/scenario.json (the resolved scenario) and DIR/summary.json.
#pragma once

#include <filesystem>

#include "agent/common/status.hpp"
#include "agent/scenario/scenario.hpp"
#include "idl/run_summary.pb.h"

namespace tacc::channel {

// Creates `dir` (and its parents) and writes both files into it. kIoError naming the directory:
// "cannot create DIR: reason" or "cannot write into DIR" (DIR quoted).
Status write_allocation_summary(const std::filesystem::path& dir, const agent::Scenario& scenario,
                                const idl::RunSummary& summary);

}  // namespace tacc::channel
