// The hold-out matrix (tacc_eval --matrix FILE): scenario variants x gates x seeds, evaluated
// in-process (every node virtual, the same frame engine as tacc_eval), with always-transmit ACBBA
// and the event gate as the references of every row and each variant's convergence floor.
//
// The matrix file is idl/eval_matrix.proto's EvalMatrix in JSON: a name, the gates, the seed
// range, and the variants (a name and a scenario file each; files relative to the matrix file).
// Per (variant, gate): converged episodes; t* with the censored episodes counted at the episode
// length and named (so a mean with censored seeds is a lower bound, never a silent average);
// bytes per frame; the conflict ratio averaged over the episode; each as the mean over the seeds
// with its 95% CI (trainer/eval/statistics.hpp) and its change vs the event gate and vs ACBBA on
// the same seeds. The floor of a variant: the `always` gate (the protocol's own traffic) on the
// same scenario with an ideal medium (ideal_medium() below) with the same compute delays: the
// protocol's own pace, a reference and not a bound (a gate that holds back changes the order in
// which bids arrive and can converge sooner); every row carries it and its distance to it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "agent/common/status.hpp"
#include "agent/node/agent_node.hpp"
#include "idl/eval_matrix.pb.h"
#include "idl/scenario.pb.h"

namespace tacc::trainer {

struct MatrixGate {
  std::string name;  // as written in the matrix file ("acbba", "event", "policy:FILE")
  agent::GateOptions gate;
};

struct MatrixVariantSpec {
  std::string name;
  std::string scenario_path;  // resolved against the matrix file's folder
  idl::Scenario scenario;     // loaded and checked (resolves with the first seed)
};

struct MatrixSpec {
  std::string name;
  std::vector<MatrixGate> gates;  // acbba first, event second, then the file's others in order
  std::vector<MatrixVariantSpec> variants;
  uint64_t first_seed = 1;
  uint64_t last_seed = 20;
  bool sampled = false;
};

// Reads and checks a matrix file: errors name what is wrong (not_found for a missing file, the
// scenario's or policy's own errors with the variant or gate as context, invalid_argument for
// everything else: no variants, a duplicate name, bad seeds, a bad gate).
Result<MatrixSpec> load_matrix(const std::string& path);

// The scenario with an ideal medium: no loss (no outage, shadowing, obstacle loss or interference,
// unlimited range, a transmit power that makes every bit error rate 0) and no congestion (one
// slot per message, at least two slots per agent per frame, queues of 1024); agents, tasks, compute
// delays, refresh and floor unchanged.
idl::Scenario ideal_medium(const idl::Scenario& scenario);

// One finished episode (for DIR/episodes.csv and the tests).
struct MatrixEpisode {
  std::string variant;
  std::string gate;  // "floor" for the convergence floor's episodes
  uint64_t seed = 0;
  bool converged = false;
  int convergence_frame = 0;
  double bytes_per_frame = 0.0;
  double mean_conflict_ratio = 0.0;
  // bytes_per_frame before t* and from t* on (MatrixRow's split); -1 for a phase without frames.
  double bytes_per_frame_before_convergence = -1.0;
  double bytes_per_frame_after_convergence = -1.0;
};

// Called after each finished episode with the count done and the total (one call at a time is not
// guaranteed: from the worker threads).
using MatrixProgress = std::function<void(int done, int total)>;

// Runs every (variant, gate, seed) and the floors on `threads` threads. Deterministic in the spec
// whatever `threads`. `episodes` (optional) receives every episode in (variant, gate, seed) order.
idl::MatrixResult run_matrix(const MatrixSpec& spec, int threads,
                             std::vector<MatrixEpisode>* episodes = nullptr,
                             const MatrixProgress& progress = {});

// A CSV field as RFC 4180 writes it: as it is, or in double quotes (quotes doubled) when it
// holds a comma, a quote or a line break (a gate `ensemble:A.pb,B.pb` has commas).
std::string csv_field(const std::string& text);

// Writes dir/matrix.json, dir/matrix.csv, dir/matrix.md and dir/episodes.csv (creating dir).
Status write_matrix(const std::filesystem::path& dir, const idl::MatrixResult& result,
                    const std::vector<MatrixEpisode>& episodes);

// One cell's statistic: the mean of x with its 95% CI and the change against the event gate's
// and ACBBA's values of the same variant, each left unset when that baseline has no value or a
// mean of 0 (no change is defined there).
idl::MatrixStat matrix_stat(const std::vector<double>& x, const std::vector<double>& event,
                            const std::vector<double>& acbba);

// The Markdown table (matrix.md's body): one line per (variant, gate).
std::string matrix_markdown(const idl::MatrixResult& result);
// The second table of matrix.md: each row's B/frame before t* and from t* on.
std::string phases_markdown(const idl::MatrixResult& result);

}  // namespace tacc::trainer
