// tacc_trainer's command line, parsed into TrainingOptions and the deployment's settings. The
// flags and their defaults are in trainer_tool_flags() (tacc_trainer --help).
#pragma once

#include <string>

#include "agent/common/cli_flags.hpp"
#include "agent/common/status.hpp"
#include "trainer/training/training_run.hpp"

namespace tacc::trainer {

struct TrainerCommand {
  TrainingOptions training;
  bool dds = false;           // --mode dds: episodes hosted by tacc_agent processes over DDS
  std::string profile;        // --profile: DDS participant profile file ("": loopback default)
  bool security = false;      // --security on: DDS Security for the agents and the learner
  // --hosts: the hosts file placing the agents of every swarm (launch/run/hosts_file.hpp); "":
  // every agent on this machine, on loopback. Makes --security default to on.
  std::string hosts;
  int domain = -1;            // --domain (-1: a free one)
  int swarms = 1;             // --swarms: swarms in parallel, each on a DDS domain of its own
  // --restarts: independent runs of which the best selected policy is kept (restarts.hpp); with
  // --resume the count DIR's restart folders hold, `restarts_given` saying whether it was given.
  int restarts = 1;
  bool restarts_given = false;
  double dds_timeout_s = 60;  // --dds-timeout-s
  bool quiet = false;         // --quiet: no progress lines
  bool version = false;       // --version: nothing to run
  bool help = false;          // -h/--help: nothing to run
};

// --swarms at most: the episodes of an iteration are at most 64, one swarm runs at least one.
inline constexpr int kMaxSwarms = 64;
// Whether `swarms` swarms have an episode each among an iteration's `episodes` (resuming, the
// checkpoint's). Errors: invalid argument ("--swarms: 5 swarms for 4 episodes per iteration
// would leave swarms idle").
Status check_swarms_for_episodes(int swarms, int episodes);

// The learning flags (network sizes and the learner's hyperparameters, into
// TrainingOptions::learner), recorded in the checkpoint and the policy; a resume refuses one that
// contradicts the checkpoint (run_settings.hpp).
inline constexpr const char* kLearningFlags[] = {
    "actor-hidden", "actor-layers", "critic-hidden", "critic-layers", "actor-lr", "critic-lr",
    "clip",         "entropy",      "gae-lambda",    "gamma",         "epochs",   "minibatch",
    "episode-weights"};

// The learning flags' rows of a tool's flag table, their defaults MocpoOptions'
// (trainer/rl/mocpo.hpp); tacc_experiment has them too and passes them on to its trainers.
std::vector<FlagSpec> learning_flags();
// The learning flags into `o` (its defaults where not given). Errors: invalid argument naming
// the flag.
Status parse_learning_flags(const Flags& flags, MocpoOptions& o);

// Errors: invalid argument, the message naming the flag ("--mode: must be inprocess or dds, got
// 'x'"); the first one in the order of the flags' checks. training.trained_by is left empty.
// --version sets `version`, -h/--help `help`, and neither checks anything else.
Result<TrainerCommand> parse_trainer_flags(int argc, char** argv);

// The flags tacc_trainer accepts (its usage line, printed after a flag error, and --help are
// made from them).
const ToolFlags& trainer_tool_flags();

}  // namespace tacc::trainer
