// tacc_eval's command line: the flags, their ranges and defaults, into EvaluationOptions.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <utility>

#include "agent/common/cli_flags.hpp"
#include "agent/common/status.hpp"
#include "trainer/eval/evaluation.hpp"

namespace tacc::trainer {

struct EvalCommand {
  EvaluationOptions evaluation;  // gate_name: --gate spelled canonically ("acbba" for "full")
  std::filesystem::path out;     // --out: where summary.json is written
  // --matrix FILE: the hold-out matrix of FILE (trainer/eval/matrix.hpp) instead of one gate;
  // matrix_seeds, when --seeds was given, override the file's.
  std::string matrix_path;
  std::optional<std::pair<uint64_t, uint64_t>> matrix_seeds;
  int matrix_threads = 2;
  bool help = false;     // -h/--help: nothing to run
  bool version = false;  // --version: nothing to run
};

// The flags tacc_eval accepts (its usage line and --help are made from them).
const ToolFlags& eval_tool_flags();

// Parses argv (argv[0] is the program). Errors name the flag: kInvalidArgument with the usage
// after the message for the flags, --gate's as agent::parse_gate_flag gives them (a policy file
// that is missing or refused: kNotFound, kCorruption). -h/--help and --version check nothing else.
// Reads no file but a --gate policy:FILE.
Result<EvalCommand> parse_eval_flags(int argc, char** argv);

}  // namespace tacc::trainer
