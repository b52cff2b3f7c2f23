// The learned communication gate: observation -> normalisation -> MLP -> P(transmit), a
// Bernoulli decision (sampled in training, sampled or greedy in evaluation). Loaded from a
// Protobuf Policy file whose format, architecture, observation spec, shapes, normalisation and
// checksum are all checked; a bad file is refused with the reason and the caller keeps the
// policy it had. Thread-compatible (decide() uses a per-object workspace).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>
#include <string_view>

#include "agent/common/random.hpp"
#include "agent/common/status.hpp"
#include "agent/gate/mlp.hpp"
#include "idl/policy.pb.h"

namespace tacc::agent {

// The observation of one decision (definitions in agent/gate/observation.hpp).
inline constexpr int kObservationSize = 12;
using Observation = Eigen::Matrix<double, kObservationSize, 1>;
// Feature names, in input order: the Policy file's observation_spec must equal this list.
extern const std::array<std::string_view, kObservationSize> kObservationSpec;

inline constexpr uint32_t kPolicyFormatVersion = 1;
inline constexpr const char* kPolicyArchitecture = "mlp-tanh-bernoulli";

class GatePolicy {
 public:
  // A fresh policy with seeded weights (P(transmit) close to 0.5 everywhere) and identity
  // normalisation.
  static GatePolicy initial(const MlpShape& shape, uint64_t seed);
  static Result<GatePolicy> from_proto(const idl::Policy& p);
  static Result<GatePolicy> load(const std::string& path);

  idl::Policy to_proto(uint64_t version = 0, const std::string& trained_by = "") const;
  Status save(const std::string& path, uint64_t version = 0,
              const std::string& trained_by = "") const;

  // P(transmit | observation).
  double transmit_probability(const Observation& o) const;
  // The gate's action: a Bernoulli draw, or the more likely action when greedy.
  bool decide(const Observation& o, Rng& rng, bool greedy) const;

  const Mlp& actor() const { return actor_; }
  // Invalidates the single-precision copy used for inference; call again after every change.
  Mlp& mutable_actor() {
    fast_valid_ = false;
    return actor_;
  }
  const Observation& mean() const { return mean_; }
  const Observation& inv_std() const { return inv_std_; }
  // Sets the normalisation (variance > 0 everywhere).
  Status set_normalization(const Observation& mean, const Observation& variance, double count);
  Observation normalize(const Observation& o) const {
    return ((o - mean_).array() * inv_std_.array()).matrix();
  }

 private:
  explicit GatePolicy(const MlpShape& shape) : actor_(shape) {}
  Mlp actor_;
  Observation mean_ = Observation::Zero();
  Observation variance_ = Observation::Ones();
  Observation inv_std_ = Observation::Ones();
  double count_ = 0.0;
  // Inference runs in single precision on a copy of the weights (Eigen vectorises float tanh);
  // training uses the double-precision actor.
  void refresh_fast() const;
  mutable bool fast_valid_ = false;
  mutable std::vector<Eigen::MatrixXf> fast_w_;
  mutable std::vector<Eigen::VectorXf> fast_b_;
  mutable std::vector<Eigen::VectorXf> fast_a_;
};

// FNV-1a 64 of bytes, as 16 hex digits.
std::string fnv1a_hex(const std::string& bytes);
// FNV-1a 64 (hex) of a Policy with its checksum field cleared.
std::string policy_checksum(const idl::Policy& p);

}  // namespace tacc::agent
