// The command lines of tacc_experiment and tacc_sar: their flags, from which the usage lines and
// --help are made; experiment_options() and sar_options() turn them into the runs' options.
#pragma once

#include "agent/common/cli_flags.hpp"

namespace tacc::launch {

// The flags tacc_experiment accepts (experiment_options(), experiment_run.hpp).
const ToolFlags& experiment_tool_flags();
// The flags tacc_sar accepts (sar_options(), sar_study.hpp).
const ToolFlags& sar_tool_flags();

}  // namespace tacc::launch
