// Restarts (tacc_trainer --restarts K): K independent training runs of one command, and the best
// of their selected policies. One run's outcome depends on its seed more than its CIs say (README,
// the general gate's Roadmap item: of six seeds of one command, two learned gates that are slow at
// congestion, and their picks were the dear ones on the selection draws), so the command trains K
// and keeps the one its own selection rule prefers.
//
// Restart r (1..K) of a run with seed S trains with seed K (S - 1) + r, in DIR/restart_r/: a whole
// run of its own (training.csv, checkpoints, selection files, best_policy.pb), the same as a
// single run with that seed and DIR/restart_r as its folder (the same rows and weights: a run's
// outcome does not depend on its threads). So --restarts 1 is the single run, and the restarts of
// seeds 1, 2, ... are the seeds 1..K, K+1..2K, ... The restarts run all at once, sharing the
// command's T threads (each on max(1, T / K) of them). At the end every restart's
// best_policy.pb is judged once more on the selection seeds, by the selection rule (event-tstar:
// the cheapest within the event gate's bound, else the one least beyond; reward: the highest
// reward within the cost limit), the first restart winning ties; the winner is copied to
// DIR/best_policy.pb and DIR/restarts.csv lists every restart:
//   restart,seed,iteration,convergence_frame,bytes_per_decision,converged_share,transmit_share,
//   qualifies,within_reference,excess,chosen
// (iteration 0 and the rest empty for a restart that kept no candidate). --resume resumes every
// restart from its own checkpoint (one killed before its first starts afresh); the restarts'
// count comes from DIR's restart_r folders, and a --restarts that differs is refused.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>

#include "agent/common/status.hpp"
#include "trainer/training/training_run.hpp"

namespace tacc::trainer {

inline constexpr int kMaxRestarts = 64;

// The seed of restart r (1..restarts) of a run with seed `seed` (>= 1): restarts (seed - 1) + r.
uint64_t restart_seed(uint64_t seed, int restarts, int r);
// DIR/restart_r.
std::filesystem::path restart_dir(const std::filesystem::path& dir, int r);
// How many restart_r folders DIR holds (restart_1..restart_n, consecutive from 1); 0 if none.
// Errors: invalid argument (a gap: restart_1 and restart_3 without restart_2).
Result<int> restarts_in(const std::filesystem::path& dir);

// How many restarts a command runs: a fresh one `given` (1: a single run); a resumed one as many
// as DIR holds (none: 1), and a `given_explicitly` count that differs is refused ("--resume:
// --restarts 3 contradicts DIR, which holds 2 restarts").
Result<int> restarts_to_run(const std::filesystem::path& dir, bool resume, int given,
                            bool given_explicitly);

// Trains `restarts` (2..kMaxRestarts) restarts of the run `options` describes (in process) and
// keeps the best, as above. `options.out_dir` is DIR; a fresh run claims it as a single run does
// (a DIR holding a run is refused unless options.force). Errors: those of the restarts' runs,
// each named ("restart 2: ..."), interrupted (after every restart checkpointed), I/O.
Status run_restarts(const TrainingOptions& options, int restarts, TrainingOutput output,
                    const std::atomic<bool>* stop);

}  // namespace tacc::trainer
