// tacc_trainer's command line, parsed into TrainingOptions and the deployment's settings. The
// flags are documented at the top of trainer/tacc_trainer_main.cpp.
#pragma once

#include <string>

#include "agent/common/status.hpp"
#include "trainer/training/training_run.hpp"

namespace tacc::trainer {

struct TrainerCommand {
  TrainingOptions training;
  bool dds = false;           // --mode dds: episodes hosted by tacc_agent processes over DDS
  std::string profile;        // --profile: DDS participant profile file ("": loopback default)
  int domain = -1;            // --domain (-1: a free one)
  double dds_timeout_s = 60;  // --dds-timeout-s
  bool quiet = false;         // --quiet: no progress lines
  bool version = false;       // --version: nothing to run
};

// Errors: invalid argument, the message naming the flag ("--mode: must be inprocess or dds, got
// 'x'"); the first one in the order of the flags' checks. training.trained_by is left empty.
// --version sets `version` and checks nothing else.
Result<TrainerCommand> parse_trainer_flags(int argc, char** argv);

// The usage text printed after a flag error.
extern const char* const kTrainerUsage;

}  // namespace tacc::trainer
