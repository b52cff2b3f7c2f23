// The trainer's checkpoint, DIR/checkpoint.pb (idl::TrainerCheckpoint): the policy, the critic and
// penalty networks, lambda and its integral, the iterations done and what the run was started with,
// sealed by an FNV-1a 64 checksum of the message with its checksum field empty. tacc_trainer
// --resume continues from it; a checkpoint that fails any check is refused, never half-used.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "agent/common/status.hpp"
#include "idl/policy.pb.h"
#include "trainer/rl/experience.hpp"
#include "trainer/rl/mocpo.hpp"

namespace tacc::trainer {

// What a checkpoint records of the run besides the learner's state.
struct CheckpointRun {
  uint64_t seed = 1;                               // the run's --seed
  Aggregation aggregation = Aggregation::kSplice;  // --aggregation
  double cost_limit_kb = 0.0;                      // c_sup, kB per decision
  std::string reward = "eq3";                      // --reward: eq3 | conflicts
};

// The checksum a checkpoint carries: FNV-1a 64 (hex) of `c` with its checksum field cleared.
std::string checkpoint_checksum(const idl::TrainerCheckpoint& c);

class Checkpoint {
 public:
  // The state of `mocpo` after `iteration` completed iterations, checksummed; the policy in it
  // records `trained_by` (the command line) and `iteration` as its version.
  static Checkpoint of(const Mocpo& mocpo, int iteration, const CheckpointRun& run,
                       const std::string& trained_by);
  // Reads and verifies `path`. Errors: not found (cannot open), corruption (does not parse, or
  // fails its checksum: a flipped byte, a truncated file); the message names the file.
  static Result<Checkpoint> load(const std::filesystem::path& path);
  // Wraps a message as it is (no checks: for tests and tools that build one).
  explicit Checkpoint(idl::TrainerCheckpoint proto) : proto_(std::move(proto)) {}

  // Writes dir/checkpoint.pb through dir/checkpoint.pb.tmp and a rename, so that an interrupted
  // write leaves the previous checkpoint whole. Errors: I/O.
  Status save(const std::filesystem::path& dir) const;

  // Puts the policy, critic, penalty, lambda and its integral into `mocpo` (checkpoints without an
  // integral, from before the PI Lagrangian, restore lambda as the integral). Errors: corruption
  // (the policy is refused, a network's shape differs from mocpo's), invalid argument (trained with
  // another algorithm than mocpo's). On error `mocpo` may be partly restored: discard it.
  Status restore(Mocpo& mocpo) const;

  int iteration() const { return static_cast<int>(proto_.iteration()); }
  double cost_limit_kb() const { return proto_.cost_limit(); }
  const idl::TrainerCheckpoint& proto() const { return proto_; }

 private:
  idl::TrainerCheckpoint proto_;
};

}  // namespace tacc::trainer
