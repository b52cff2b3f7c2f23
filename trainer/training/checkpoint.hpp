// The trainer's checkpoint, DIR/checkpoint.pb (idl::TrainerCheckpoint): the policy, the critic and
// penalty networks, lambda and its integral, the iterations done, every setting that shapes the
// run (trainer/training/run_settings.hpp) and the checkpoint selection's best so far, sealed by an
// FNV-1a 64 checksum of the message with its checksum field empty. tacc_trainer --resume continues
// from it; a checkpoint that fails any check is refused, never half-used.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "agent/common/status.hpp"
#include "idl/policy.pb.h"
#include "trainer/rl/experience.hpp"
#include "trainer/rl/mocpo.hpp"

namespace tacc::trainer {

// The largest checkpoint file read: 16 MiB (a checkpoint of the trainer's networks is about
// 100 kB; the policy reader's shape bound, 8 layers of 4096, would need far more, and is refused).
inline constexpr size_t kMaxCheckpointBytes = size_t{16} << 20;
// The most iterations a run may have (the --iterations bound); a checkpoint beyond it is corrupt.
inline constexpr int kMaxIterations = 1'000'000;

// The run settings of TrainingOptions' defaults (run_settings.hpp's run_settings fills them from
// the options a run was given).
idl::TrainerRunSettings default_run_settings();

// What a checkpoint records of the run besides the learner's state.
struct CheckpointRun {
  uint64_t seed = 1;                                          // the run's --seed
  Aggregation aggregation = Aggregation::kSplice;             // --aggregation
  double cost_limit_kb = 0.0;                                 // c_sup, kB per decision
  std::string reward = "conflicts";                           // --reward: eq3 | conflicts
  idl::TrainerRunSettings settings = default_run_settings();  // the rest (run_settings.hpp)
  idl::SelectionState selection;                              // the selection's best so far
  // --select-average's running average of the gate's weights (empty: none)
  std::vector<double> selection_average;
};

// The checksum a checkpoint carries: FNV-1a 64 (hex) of `c` with its checksum field cleared.
std::string checkpoint_checksum(const idl::TrainerCheckpoint& c);

class Checkpoint {
 public:
  // The state of `mocpo` after `iteration` completed iterations, checksummed; the policy in it
  // records `trained_by` (the command line) and `iteration` as its version.
  static Checkpoint of(const Mocpo& mocpo, int iteration, const CheckpointRun& run,
                       const std::string& trained_by);
  // The one reader of checkpoint bytes (files and fuzzing): at most kMaxCheckpointBytes, a
  // TrainerCheckpoint with a matching checksum, and every count, index, shape and number within
  // its bounds (iteration 0..kMaxIterations, networks of the shapes their parameters fill, a
  // valid policy, known names, finite lambda and c_sup, the selection's best at or before the
  // iteration). Errors: corruption, the message starting with `name`.
  static Result<Checkpoint> parse(std::string_view bytes, const std::string& name);
  // Reads `path` (at most kMaxCheckpointBytes + 1 bytes) and parses it. Errors: not found (cannot
  // open), corruption (as parse: a flipped byte, a truncated or oversized file); the message
  // names the file.
  static Result<Checkpoint> load(const std::filesystem::path& path);
  // Wraps a message as it is (no checks: for tests and tools that build one).
  explicit Checkpoint(idl::TrainerCheckpoint proto) : proto_(std::move(proto)) {}

  // Writes dir/checkpoint.pb through dir/checkpoint.pb.tmp and a rename, so that an interrupted
  // write leaves the previous checkpoint whole. Errors: I/O.
  Status save(const std::filesystem::path& dir) const;

  // Puts the policy, critic, penalty, lambda and its integral into `mocpo` (checkpoints without an
  // integral, from before the PI Lagrangian, restore lambda as the integral), and the optimisers'
  // moments and the minibatch stream when the checkpoint has them (written since they were
  // added: then a resumed run makes the uninterrupted run's updates). Errors: corruption
  // (the policy is refused, a network's shape differs from mocpo's), invalid argument (trained with
  // another algorithm than mocpo's). On error `mocpo` may be partly restored: discard it.
  Status restore(Mocpo& mocpo) const;

  // Iterations completed, 0..kMaxIterations once parsed.
  int iteration() const { return static_cast<int>(proto_.iteration()); }
  double cost_limit_kb() const { return proto_.cost_limit(); }
  const idl::TrainerCheckpoint& proto() const { return proto_; }

 private:
  idl::TrainerCheckpoint proto_;
};

}  // namespace tacc::trainer
