// The settings that shape a training run, as its checkpoint records them, and what --resume does
// with them: every setting whose flag is not given comes from the checkpoint, and a flag given
// with another value than the checkpoint's is refused with both values. Shaping: the scenario
// (its digest), --seed, --reward, --aggregation, --algorithm, --episodes-per-iteration,
// --unconstrained, --cost-limit-bytes (c_sup), --cost-before-tstar, --select-every,
// --select-seeds, how the selection chooses (--select-rule, --select-tolerance,
// --select-thresholds; --select-keep-candidates, a switch, is kept when either the checkpoint
// or the resumed command has it; a checkpoint from before these were recorded takes the flags as
// given) and the learner's
// hyperparameters (the learning flags: --actor-hidden, --actor-layers, --critic-hidden,
// --critic-layers, --actor-lr, --critic-lr, --clip, --entropy, --gae-lambda, --gamma, --epochs,
// --minibatch; the other hyperparameters have no flags and a resumed run keeps the checkpoint's). --iterations is the run's
// total: not given, the checkpoint's; given, at least the iterations done. The other flags
// (--threads, --checkpoint-every, --mode and the DDS flags, --quiet) do not change the run's
// outcome and may differ.
#pragma once

#include <string>

#include "agent/common/status.hpp"
#include "idl/policy.pb.h"
#include "trainer/rl/mocpo.hpp"
#include "trainer/training/checkpoint.hpp"
#include "trainer/training/training_run.hpp"

namespace tacc::trainer {

// The learner's hyperparameters (all of MocpoOptions but the shapes, seed, c_sup, algorithm and
// constrained, which the checkpoint has elsewhere), and back into `o`.
idl::LearningSettings learning_settings(const MocpoOptions& o);
void apply_learning_settings(const idl::LearningSettings& s, MocpoOptions& o);

// Bounds of the recorded settings (the flags' bounds; hyperparameters finite, counts within
// reason). Errors: corruption naming the field.
Status check_run_settings(const idl::TrainerRunSettings& s);

// What the checkpoint records of `o` (learning settings are added by Checkpoint::of).
idl::TrainerRunSettings run_settings(const TrainingOptions& o, const std::string& scenario_file,
                                     const std::string& scenario_digest);

// How `o`'s selection chooses, as flags: "--select-rule event-tstar --select-tolerance 1,1,0
// --select-thresholds 0.5" (the tolerance only under event-tstar, whose bound it is); and the
// features it drops, "none" or "queue_fill,last_delivered".
std::string selection_settings_text(const TrainingOptions& o);
std::string dropped_features_text(const TrainingOptions& o);

// The options of a run resumed from `c`: `given` with every shaping setting whose flag is not in
// given.given_flags taken from the checkpoint (the scenario file too, when --scenario is not
// given: the checkpoint's, or for an older checkpoint its policy's provenance's). Errors: invalid
// argument, "--seed 2 contradicts the checkpoint's 1 (...)", for the first contradicting flag;
// "--iterations ..." below the iterations done; no --scenario and a checkpoint that does not record
// its scenario.
Result<TrainingOptions> resumed_options(const TrainingOptions& given, const Checkpoint& c);

// Whether the scenario read for a resumed run is the checkpoint's (by digest; older checkpoints
// by their policy's provenance, if it has one). Errors: invalid argument naming --scenario, the
// file and both digests.
Status check_resumed_scenario(const Checkpoint& c, const std::string& scenario_path,
                              const std::string& digest);

}  // namespace tacc::trainer
