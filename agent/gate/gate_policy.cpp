#include "agent/gate/gate_policy.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "agent/gate/bernoulli.hpp"
#include "agent/scenario/bounded_file.hpp"

namespace tacc::agent {

std::string policy_checksum(const idl::Policy& p) {
  idl::Policy copy = p;
  copy.clear_checksum();
  std::string bytes;
  copy.SerializeToString(&bytes);  // deterministic for a given message (no maps)
  return fnv1a_hex(bytes);
}

std::string fnv1a_hex(const std::string& bytes) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

GatePolicy GatePolicy::initial(const MlpShape& shape, uint64_t seed, FeatureSet set) {
  GatePolicy g(shape);
  g.feature_set_ = set;
  g.actor_.initialize(seed, 0.01);
  return g;
}

GatePolicy GatePolicy::without_feature(int index) const {
  GatePolicy g = *this;
  for (GatePolicy& m : g.members_) m = m.without_feature(index);
  const int hidden = actor_.shape().hidden;
  // Layer 0's weights come first, hidden x inputs in column-major order: column `index` is
  // the feature's.
  if (index >= 0 && index < actor_.shape().inputs)
    g.mutable_actor().mutable_parameters().segment(static_cast<Eigen::Index>(index) * hidden,
                                                   hidden).setZero();
  return g;
}

GatePolicy GatePolicy::with_greedy_threshold(double threshold) const {
  GatePolicy g = *this;
  for (GatePolicy& m : g.members_) m = m.with_greedy_threshold(threshold);
  // The output layer's bias is the last parameter (mlp.hpp): adding log((1-t)/t) to the logit
  // moves the greedy rule "logit > 0" to "P(transmit) > t".
  if (threshold != 0.5) {
    Eigen::VectorXd& p = g.mutable_actor().mutable_parameters();
    p(p.size() - 1) += std::log((1.0 - threshold) / threshold);
  }
  return g;
}

GatePolicy GatePolicy::with_news_fits(bool on) const {
  GatePolicy g = *this;
  g.news_fits_ = on;
  g.checksum_.clear();
  return g;
}

Status GatePolicy::set_normalization(const Observation& mean, const Observation& variance,
                                     double count) {
  if (!mean.allFinite() || !variance.allFinite() || (variance.array() <= 0).any())
    return Error::corruption("normalisation needs finite means and positive variances");
  mean_ = mean;
  variance_ = variance;
  inv_std_ = variance.array().rsqrt();
  count_ = count;
  checksum_.clear();
  member_files_.clear();  // the first member is this network: written again from the networks
  return {};
}

Result<GatePolicy> GatePolicy::from_proto(const idl::Policy& p) {
  auto fail = [](const std::string& why) { return Error::corruption("policy refused: " + why); };
  const bool v2 = p.format_version() == kPolicyEnsembleFormatVersion;
  if (p.format_version() != kPolicyFormatVersion && !v2)
    return fail("format_version " + std::to_string(p.format_version()) + ", this build reads " +
                std::to_string(kPolicyFormatVersion) + " and " +
                std::to_string(kPolicyEnsembleFormatVersion));
  const bool extended = p.members_size() > 0 || p.news_fits();
  if (v2 != extended)
    return fail(v2 ? "format_version 2 without members or news_fits"
                   : "format_version 1 cannot carry members or news_fits");
  if (p.architecture() != kPolicyArchitecture)
    return fail("architecture '" + p.architecture() + "'");
  if (p.checksum() != policy_checksum(p))
    return fail("checksum mismatch (corrupted or edited file)");
  if (p.feature_set() > static_cast<uint32_t>(kLatestFeatureSet))
    return fail("feature_set " + std::to_string(p.feature_set()) + ", this build reads 1 to " +
                std::to_string(static_cast<int>(kLatestFeatureSet)));
  // 0 (absent) is the first set: every file written before the set was recorded.
  const FeatureSet set = p.feature_set() == 0
                             ? FeatureSet::kV1
                             : *feature_set_of(static_cast<int>(p.feature_set()));
  const auto& names = feature_names(set);
  if (p.observation_spec_size() != feature_count(set))
    return fail("observation_spec has " + std::to_string(p.observation_spec_size()) +
                " features, expected " + std::to_string(feature_count(set)));
  for (int i = 0; i < feature_count(set); ++i)
    if (p.observation_spec(i) != names[i])
      return fail("observation_spec[" + std::to_string(i) + "] is '" + p.observation_spec(i) +
                  "', expected '" + std::string(names[i]) + "' (feature set " +
                  std::to_string(static_cast<int>(set)) + ")");
  const auto& a = p.actor();
  if (a.inputs() != static_cast<uint32_t>(kObservationSize) || a.hidden() < 1 ||
      a.hidden() > kMaxPolicyHidden || a.layers() < 1 || a.layers() > kMaxPolicyLayers)
    return fail("actor shape " + std::to_string(a.inputs()) + "x" + std::to_string(a.hidden()) +
                "x" + std::to_string(a.layers()));
  const MlpShape shape{static_cast<int>(a.inputs()), static_cast<int>(a.hidden()),
                       static_cast<int>(a.layers())};
  if (a.parameters_size() != shape.num_parameters())
    return fail("actor has " + std::to_string(a.parameters_size()) +
                " parameters, its shape needs " + std::to_string(shape.num_parameters()));
  for (int i = 0; i < a.parameters_size(); ++i) {
    const double w = a.parameters(i);
    if (!std::isfinite(w)) return fail("actor.parameters[" + std::to_string(i) + "] is non-finite");
    if (std::abs(w) > kMaxPolicyWeight)
      return fail("actor.parameters[" + std::to_string(i) + "] is " + std::to_string(w) +
                  ", beyond +-1e6");
  }
  GatePolicy g(shape);
  g.feature_set_ = set;
  Eigen::VectorXd params =
      Eigen::Map<const Eigen::VectorXd>(a.parameters().data(), a.parameters_size());
  if (auto st = g.actor_.set_parameters(params); !st) return fail(st.message());
  const auto& n = p.normalization();
  if (n.mean_size() != kObservationSize || n.variance_size() != kObservationSize)
    return fail("normalisation statistics do not match the observation size");
  Observation mean, var;
  for (int i = 0; i < kObservationSize; ++i) {
    mean(i) = n.mean(i);
    var(i) = n.variance(i);
    if (!(std::abs(mean(i)) <= kMaxPolicyMean))
      return fail("normalization.mean[" + std::to_string(i) +
                  "]: needs finite means within +-1e12");
    if (!(var(i) >= kMinPolicyVariance && var(i) <= kMaxPolicyVariance))
      return fail("normalization.variance[" + std::to_string(i) + "] is " + std::to_string(var(i)) +
                  ": needs positive variances in [1e-12, 1e12]");
  }
  if (!(n.count() >= 0 && std::isfinite(n.count())))
    return fail("normalization.count must be finite and >= 0");
  if (auto st = g.set_normalization(mean, var, n.count()); !st) return fail(st.message());
  g.news_fits_ = p.news_fits();
  if (p.members_size() > 0) {
    if (p.members_size() < 2 || p.members_size() > kMaxEnsembleMembers)
      return fail("an ensemble has 2 to " + std::to_string(kMaxEnsembleMembers) +
                  " members, this one " + std::to_string(p.members_size()));
    for (int i = 0; i < p.members_size(); ++i) {
      const std::string which = "members[" + std::to_string(i) + "]: ";
      const idl::Policy& mp = p.members(i);
      if (mp.format_version() != kPolicyFormatVersion)
        return fail(which + "a member is a single policy of format_version 1, not " +
                    std::to_string(mp.format_version()));
      auto m = from_proto(mp);
      if (!m) return fail(which + m.error().message);
      if (m->feature_set_ != g.feature_set_)
        return fail(which + "feature set " + std::to_string(static_cast<int>(m->feature_set_)) +
                    ", the ensemble's is " + std::to_string(static_cast<int>(g.feature_set_)));
      if (i == 0) {
        if (m->actor_.shape().num_parameters() != g.actor_.shape().num_parameters() ||
            m->actor_.parameters() != g.actor_.parameters() || m->mean_ != g.mean_ ||
            m->variance_ != g.variance_)
          return fail(which + "differs from the policy's own network (the first member)");
        continue;
      }
      g.members_.push_back(std::move(*m));
    }
    g.member_files_.assign(p.members().begin(), p.members().end());
  }
  g.checksum_ = p.checksum();
  g.provenance_ = p.provenance();
  g.learning_ = p.learning();
  return g;
}

Result<GatePolicy> GatePolicy::ensemble(const std::vector<idl::Policy>& members) {
  if (members.size() < 2 || members.size() > static_cast<size_t>(kMaxEnsembleMembers))
    return Error::invalid_argument("an ensemble has 2 to " + std::to_string(kMaxEnsembleMembers) +
                                   " members, not " + std::to_string(members.size()));
  for (size_t i = 0; i < members.size(); ++i) {
    const std::string which = "member " + std::to_string(i + 1) + ": ";
    if (members[i].format_version() != kPolicyFormatVersion)
      return Error::invalid_argument(which + "not a single policy (format_version " +
                                     std::to_string(members[i].format_version()) + ")");
    auto m = from_proto(members[i]);
    if (!m) return Error::corruption(which + m.error().message);
  }
  idl::Policy top = members[0];
  top.clear_provenance();
  top.clear_trained_by();
  top.set_format_version(kPolicyEnsembleFormatVersion);
  for (const idl::Policy& m : members) *top.add_members() = m;
  top.set_checksum(policy_checksum(top));
  auto g = from_proto(top);
  if (!g) return Error::invalid_argument(g.error().message);  // feature sets that differ
  g->checksum_.clear();  // made in memory
  return g;
}

Result<GatePolicy> GatePolicy::parse(const std::string& bytes) {
  if (bytes.size() > kMaxPolicyFileBytes)
    return Error::corruption("policy refused: larger than the limit of " +
                             std::to_string(kMaxPolicyFileBytes) + " bytes");
  idl::Policy p;
  if (!p.ParseFromString(bytes)) return Error::corruption("policy refused: not a Policy message");
  return from_proto(p);
}

Result<GatePolicy> GatePolicy::load(const std::string& path) {
  auto bytes = read_bounded_file(path, kMaxPolicyFileBytes, "policy");
  if (!bytes) {
    if (bytes.error().code == Code::kNotFound) return bytes.error();
    return Error::corruption(bytes.error().message);  // too large: a corrupt policy file
  }
  auto g = parse(*bytes);
  if (!g) return g.error().with_context(path);
  return g;
}

idl::Policy GatePolicy::to_proto(uint64_t version, const std::string& trained_by) const {
  idl::Policy p = single_proto(version, trained_by);
  if (members_.empty() && !news_fits_) return p;
  p.set_format_version(kPolicyEnsembleFormatVersion);
  if (!members_.empty()) {
    if (member_files_.size() == members_.size() + 1) {
      for (const idl::Policy& m : member_files_) *p.add_members() = m;
    } else {  // changed since read: written from the networks
      *p.add_members() = single_proto(version, trained_by);
      for (const GatePolicy& m : members_) *p.add_members() = m.single_proto(version, trained_by);
    }
  }
  p.set_news_fits(news_fits_);
  p.set_checksum(policy_checksum(p));
  return p;
}

idl::Policy GatePolicy::single_proto(uint64_t version, const std::string& trained_by) const {
  idl::Policy p;
  p.set_format_version(kPolicyFormatVersion);
  p.set_architecture(kPolicyArchitecture);
  for (auto name : feature_names(feature_set_)) p.add_observation_spec(std::string(name));
  // Files of the first set stay as they were written before the field existed.
  if (feature_set_ != FeatureSet::kV1) p.set_feature_set(static_cast<uint32_t>(feature_set_));
  for (int i = 0; i < kObservationSize; ++i) {
    p.mutable_normalization()->add_mean(mean_(i));
    p.mutable_normalization()->add_variance(variance_(i));
  }
  p.mutable_normalization()->set_count(count_);
  auto* a = p.mutable_actor();
  a->set_inputs(actor_.shape().inputs);
  a->set_hidden(actor_.shape().hidden);
  a->set_layers(actor_.shape().layers);
  for (int i = 0; i < actor_.parameters().size(); ++i) a->add_parameters(actor_.parameters()(i));
  p.set_version(version);
  p.set_trained_by(trained_by);
  *p.mutable_provenance() = provenance_;
  if (learning_.ByteSizeLong() > 0) *p.mutable_learning() = learning_;
  p.set_checksum(policy_checksum(p));
  return p;
}

Status GatePolicy::save(const std::string& path, uint64_t version,
                        const std::string& trained_by) const {
  std::string bytes;
  if (!to_proto(version, trained_by).SerializeToString(&bytes))
    return Error::io_error("cannot serialise the policy");
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << bytes;
    if (!out) return Error::io_error(tmp + ": cannot write");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    return Error::io_error(path + ": cannot replace");
  return {};
}

uint64_t GatePolicy::next_revision() {
  static std::atomic<uint64_t> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}

void GatePolicy::fill(Workspace& ws) const {
  const MlpShape& s = actor_.shape();
  const Eigen::VectorXd& p = actor_.parameters();
  ws.w_.clear();
  ws.b_.clear();
  ws.a_.assign(s.layers + 1, Eigen::VectorXf());
  int at = 0, in = s.inputs;
  for (int l = 0; l <= s.layers; ++l) {
    const int rows = l < s.layers ? s.hidden : 1;
    ws.w_.push_back(Eigen::Map<const Eigen::MatrixXd>(p.data() + at, rows, in).cast<float>());
    at += rows * in;
    ws.b_.push_back(Eigen::Map<const Eigen::VectorXd>(p.data() + at, rows).cast<float>());
    at += rows;
    ws.a_[l].resize(l == 0 ? s.inputs : s.hidden);
    in = rows;
  }
  ws.revision_ = revision_;
}

double GatePolicy::transmit_probability(const Observation& o, Workspace& ws) const {
  if (ws.revision_ != revision_) fill(ws);
  const int L = actor_.shape().layers;
  ws.a_[0] = normalize(o).cast<float>();
  for (int l = 0; l < L; ++l) {
    Eigen::VectorXf& out = ws.a_[l + 1];
    out.noalias() = ws.w_[l] * ws.a_[l];
    out = (out + ws.b_[l]).array().tanh();
  }
  const double logit = ws.w_[L].row(0).dot(ws.a_[L]) + ws.b_[L](0);
  double p = bernoulli::sigmoid(logit);
  if (members_.empty()) return p;
  if (ws.members_.size() != members_.size()) ws.members_.resize(members_.size());
  for (size_t i = 0; i < members_.size(); ++i)
    p += members_[i].transmit_probability(o, ws.members_[i]);
  return p / static_cast<double>(1 + members_.size());
}

bool GatePolicy::decide(const Observation& o, Rng& rng, bool greedy, Workspace& ws) const {
  return bernoulli::draw(transmit_probability(o, ws), rng, greedy);
}

double GatePolicy::transmit_probability(const Observation& o) const {
  thread_local Workspace ws;
  return transmit_probability(o, ws);
}

bool GatePolicy::decide(const Observation& o, Rng& rng, bool greedy) const {
  thread_local Workspace ws;
  return decide(o, rng, greedy, ws);
}

}  // namespace tacc::agent
