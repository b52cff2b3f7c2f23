#include "trainer/training/checkpoint.hpp"

#include <fstream>
#include <sstream>

#include "agent/gate/gate_policy.hpp"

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
  c.set_checksum(checkpoint_checksum(c));
  return Checkpoint(std::move(c));
}

Result<Checkpoint> Checkpoint::load(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error::not_found(quoted(path) + " missing or unreadable");
  idl::TrainerCheckpoint c;
  if (!c.ParseFromIstream(&in)) return Error::corruption(quoted(path) + " missing or unreadable");
  if (c.checksum() != checkpoint_checksum(c))
    return Error::corruption(quoted(path) + ": checksum mismatch (corrupted)");
  return Checkpoint(std::move(c));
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
