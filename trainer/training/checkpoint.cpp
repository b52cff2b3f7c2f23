#include "trainer/training/checkpoint.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "agent/gate/gate_policy.hpp"
#include "trainer/env/inprocess.hpp"
#include "trainer/training/run_settings.hpp"

namespace tacc::trainer {
namespace {

namespace fs = std::filesystem;

// As std::filesystem::path prints itself (in quotes): the messages users have seen.
std::string quoted(const fs::path& p) {
  std::ostringstream s;
  s << p;
  return s.str();
}

idl::NetworkWeights weights_of(const agent::Mlp& m) {
  idl::NetworkWeights w;
  w.set_inputs(m.shape().inputs);
  w.set_hidden(m.shape().hidden);
  w.set_layers(m.shape().layers);
  for (int i = 0; i < m.parameters().size(); ++i) w.add_parameters(m.parameters()(i));
  return w;
}

Status load_weights(const idl::NetworkWeights& w, agent::Mlp& m) {
  if (static_cast<int>(w.inputs()) != m.shape().inputs ||
      static_cast<int>(w.hidden()) != m.shape().hidden ||
      static_cast<int>(w.layers()) != m.shape().layers)
    return Error::corruption("network shape differs from this trainer's");
  return m.set_parameters(
      Eigen::Map<const Eigen::VectorXd>(w.parameters().data(), w.parameters_size()));
}

// A network of the shapes the gate's reader accepts whose parameters fill that shape, all finite.
Status check_weights(const idl::NetworkWeights& w) {
  if (w.inputs() != static_cast<uint32_t>(agent::kObservationSize) || w.hidden() < 1 ||
      w.hidden() > 4096 || w.layers() < 1 || w.layers() > 8)
    return Error::corruption("shape " + std::to_string(w.inputs()) + "x" +
                             std::to_string(w.hidden()) + "x" + std::to_string(w.layers()) +
                             " out of bounds");
  const agent::MlpShape shape{static_cast<int>(w.inputs()), static_cast<int>(w.hidden()),
                              static_cast<int>(w.layers())};
  if (w.parameters_size() != shape.num_parameters())
    return Error::corruption("has " + std::to_string(w.parameters_size()) +
                             " parameters, its shape needs " +
                             std::to_string(shape.num_parameters()));
  for (double p : w.parameters())
    if (!std::isfinite(p)) return Error::corruption("non-finite parameter");
  return {};
}

Status check_selection(const idl::SelectionState& s, uint32_t iteration) {
  if (!s.has_best()) return {};
  if (s.best_iteration() < 1 || s.best_iteration() > iteration)
    return Error::corruption("selection: best_iteration " + std::to_string(s.best_iteration()) +
                             " not within 1.." + std::to_string(iteration));
  for (double v :
       {s.best_reward(), s.best_cost_kb(), s.best_convergence_frame(), s.best_transmit_share()})
    if (!std::isfinite(v)) return Error::corruption("selection: non-finite score");
  if (auto p = agent::GatePolicy::from_proto(s.best_policy()); !p)
    return p.error().with_context("selection: best_policy");
  return {};
}

// Every count, index, shape and number of a checksummed checkpoint within its bounds.
Status check(const idl::TrainerCheckpoint& c) {
  if (c.iteration() > static_cast<uint32_t>(kMaxIterations))
    return Error::corruption("iteration " + std::to_string(c.iteration()) + " beyond " +
                             std::to_string(kMaxIterations));
  if (auto p = agent::GatePolicy::from_proto(c.policy()); !p) return p.error();
  if (auto st = check_weights(c.critic()); !st) return st.error().with_context("critic");
  if (auto st = check_weights(c.penalty()); !st) return st.error().with_context("penalty");
  if (!std::isfinite(c.lambda()) || c.lambda() < 0)
    return Error::corruption("lambda " + std::to_string(c.lambda()) + " not finite and >= 0");
  if (c.has_lambda_integral() && (!std::isfinite(c.lambda_integral()) || c.lambda_integral() < 0))
    return Error::corruption("lambda_integral not finite and >= 0");
  if (!std::isfinite(c.cost_limit()) || c.cost_limit() < 0)
    return Error::corruption("cost_limit not finite and >= 0");
  if (!parse_aggregation(c.aggregation()))
    return Error::corruption("aggregation '" + c.aggregation() + "' unknown");
  if (!c.algorithm().empty() && !parse_algorithm(c.algorithm()))
    return Error::corruption("algorithm '" + c.algorithm() + "' unknown");
  if (!c.reward().empty() && !parse_reward(c.reward()))
    return Error::corruption("reward '" + c.reward() + "' unknown");
  if (c.has_run())
    if (auto st = check_run_settings(c.run()); !st) return st.error().with_context("run");
  return check_selection(c.selection(), c.iteration());
}

}  // namespace

std::string checkpoint_checksum(const idl::TrainerCheckpoint& c) {
  idl::TrainerCheckpoint unsummed = c;
  unsummed.clear_checksum();
  return agent::fnv1a_hex(unsummed.SerializeAsString());
}

Checkpoint Checkpoint::of(const Mocpo& m, int iteration, const CheckpointRun& run,
                          const std::string& trained_by) {
  idl::TrainerCheckpoint c;
  *c.mutable_policy() = m.policy().to_proto(iteration, trained_by);
  *c.mutable_critic() = weights_of(m.critic());
  *c.mutable_penalty() = weights_of(m.penalty());
  c.set_lambda(m.lambda());
  c.set_lambda_integral(m.lambda_integral());
  c.set_iteration(iteration);
  c.set_seed(run.seed);
  c.set_aggregation(to_string(run.aggregation));
  c.set_cost_limit(run.cost_limit_kb);
  c.set_algorithm(to_string(m.options().algorithm));
  c.set_reward(run.reward);
  *c.mutable_run() = run.settings;
  *c.mutable_run()->mutable_learning() = learning_settings(m.options());
  *c.mutable_selection() = run.selection;
  c.set_checksum(checkpoint_checksum(c));
  return Checkpoint(std::move(c));
}

Result<Checkpoint> Checkpoint::parse(std::string_view bytes, const std::string& name) {
  if (bytes.size() > kMaxCheckpointBytes)
    return Error::corruption(name + ": larger than " + std::to_string(kMaxCheckpointBytes) +
                             " bytes (not a checkpoint)");
  idl::TrainerCheckpoint c;
  if (!c.ParseFromArray(bytes.data(), static_cast<int>(bytes.size())))
    return Error::corruption(name + " missing or unreadable");
  if (c.checksum() != checkpoint_checksum(c))
    return Error::corruption(name + ": checksum mismatch (corrupted)");
  if (auto st = check(c); !st) return st.error().with_context(name);
  return Checkpoint(std::move(c));
}

Result<Checkpoint> Checkpoint::load(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error::not_found(quoted(path) + " missing or unreadable");
  std::string bytes(kMaxCheckpointBytes + 1, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (in.bad()) return Error::corruption(quoted(path) + " missing or unreadable");
  bytes.resize(static_cast<size_t>(in.gcount()));
  return parse(bytes, quoted(path));
}

Status Checkpoint::save(const fs::path& dir) const {
  const fs::path tmp = dir / "checkpoint.pb.tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!proto_.SerializeToOstream(&out)) return Error::io_error(tmp.string() + ": cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, dir / "checkpoint.pb", ec);
  if (ec) return Error::io_error(tmp.string() + ": cannot replace checkpoint.pb: " + ec.message());
  return {};
}

Status Checkpoint::restore(Mocpo& m) const {
  auto policy = agent::GatePolicy::from_proto(proto_.policy());
  if (!policy) return policy.error();
  if (auto st = load_weights(proto_.critic(), m.mutable_critic()); !st)
    return st.error().with_context("critic");
  if (auto st = load_weights(proto_.penalty(), m.mutable_penalty()); !st)
    return st.error().with_context("penalty");
  const std::string algo = proto_.algorithm().empty() ? "mocpo" : proto_.algorithm();
  if (algo != to_string(m.options().algorithm))
    return Error::invalid_argument("the checkpoint was trained with --algorithm " + algo);
  m.policy() = std::move(*policy);
  // Older checkpoints have no integral: lambda itself was the integral then.
  m.set_lambda_state(proto_.lambda(),
                     proto_.has_lambda_integral() ? proto_.lambda_integral() : proto_.lambda());
  return {};
}

}  // namespace tacc::trainer
