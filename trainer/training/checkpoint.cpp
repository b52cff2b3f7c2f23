#include "trainer/training/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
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

idl::AdamState adam_state_of(const Adam& a) {
  idl::AdamState s;
  for (double x : a.first_moment()) s.add_first_moment(x);
  for (double x : a.second_moment()) s.add_second_moment(x);
  s.set_steps(static_cast<uint64_t>(a.steps()));
  return s;
}

// One optimiser's state for a network of `parameters` parameters: sizes, finite moments, second
// moments >= 0, a step count an int holds.
Status check_adam(const idl::AdamState& s, int parameters) {
  if (s.first_moment_size() != parameters || s.second_moment_size() != parameters)
    return Error::corruption("moments of " + std::to_string(s.first_moment_size()) + " and " +
                             std::to_string(s.second_moment_size()) + " values for " +
                             std::to_string(parameters) + " parameters");
  for (double x : s.first_moment())
    if (!std::isfinite(x)) return Error::corruption("a non-finite first moment");
  for (double x : s.second_moment())
    if (!std::isfinite(x) || x < 0) return Error::corruption("a second moment not finite and >= 0");
  if (s.steps() > static_cast<uint64_t>(std::numeric_limits<int>::max()))
    return Error::corruption("steps " + std::to_string(s.steps()) + " out of range");
  return {};
}

// The learner's state, when the checkpoint has one, against the checkpoint's networks.
Status check_learner(const idl::TrainerCheckpoint& c) {
  if (!c.has_learner()) return {};
  const idl::LearnerState& l = c.learner();
  if (auto st = check_adam(l.actor(), c.policy().actor().parameters_size()); !st)
    return st.error().with_context("learner: actor");
  if (auto st = check_adam(l.critic(), c.critic().parameters_size()); !st)
    return st.error().with_context("learner: critic");
  if (auto st = check_adam(l.penalty(), c.penalty().parameters_size()); !st)
    return st.error().with_context("learner: penalty");
  if (l.rng_state_size() != 4 ||
      std::all_of(l.rng_state().begin(), l.rng_state().end(), [](uint64_t w) { return !w; }))
    return Error::corruption("learner: rng_state must be 4 words, not all 0");
  return {};
}

void restore_adam(const idl::AdamState& s, Adam& a) {
  a.restore(Eigen::Map<const Eigen::VectorXd>(s.first_moment().data(), s.first_moment_size()),
            Eigen::Map<const Eigen::VectorXd>(s.second_moment().data(), s.second_moment_size()),
            static_cast<int>(s.steps()));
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

// --select-average's running average, when the checkpoint has one: one finite weight within the
// policy reader's bound per parameter of the gate.
Status check_selection_average(const idl::TrainerCheckpoint& c) {
  if (c.selection_average_size() == 0) return {};
  if (!c.has_run() || !c.run().has_selection() || !(c.run().selection().average() > 0))
    return Error::corruption("selection_average: an average without a recorded decay (the run's "
                             "selection average is 0 or unrecorded)");
  if (c.selection_average_size() != c.policy().actor().parameters_size())
    return Error::corruption("selection_average: " + std::to_string(c.selection_average_size()) +
                             " weights for a gate of " +
                             std::to_string(c.policy().actor().parameters_size()));
  for (double w : c.selection_average())
    if (!std::isfinite(w) || std::fabs(w) > agent::kMaxPolicyWeight)
      return Error::corruption("selection_average: a weight not finite and within +-1e6");
  return {};
}

// Every count, index, shape and number of a checksummed checkpoint within its bounds.
Status check(const idl::TrainerCheckpoint& c) {
  if (c.iteration() > static_cast<uint32_t>(kMaxIterations))
    return Error::corruption("iteration " + std::to_string(c.iteration()) + " beyond " +
                             std::to_string(kMaxIterations));
  if (auto p = agent::GatePolicy::from_proto(c.policy()); !p) return p.error();
  // The trainer trains one network, without the news-fits rule (only a delivered file has it).
  if (c.policy().format_version() != agent::kPolicyFormatVersion)
    return Error::corruption("policy: an ensemble or a policy with the news-fits rule, which the "
                             "trainer does not train (format_version " +
                             std::to_string(c.policy().format_version()) + ")");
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
  if (auto st = check_learner(c); !st) return st;
  if (auto st = check_selection_average(c); !st) return st;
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
  idl::LearnerState& l = *c.mutable_learner();
  *l.mutable_actor() = adam_state_of(m.actor_optimizer());
  *l.mutable_critic() = adam_state_of(m.critic_optimizer());
  *l.mutable_penalty() = adam_state_of(m.penalty_optimizer());
  for (uint64_t w : m.rng().state()) l.add_rng_state(w);
  for (double w : run.selection_average) c.add_selection_average(w);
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
  if (auto st = check_learner(proto_); !st) return st;
  if (proto_.has_learner()) {
    const idl::LearnerState& l = proto_.learner();
    restore_adam(l.actor(), m.mutable_actor_optimizer());
    restore_adam(l.critic(), m.mutable_critic_optimizer());
    restore_adam(l.penalty(), m.mutable_penalty_optimizer());
    m.set_rng(Rng::from_state({l.rng_state(0), l.rng_state(1), l.rng_state(2), l.rng_state(3)}));
  }
  return {};
}

}  // namespace tacc::trainer
