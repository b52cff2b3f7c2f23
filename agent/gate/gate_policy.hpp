// The learned communication gate: observation -> normalisation -> MLP -> P(transmit), a
// Bernoulli decision (sampled in training, sampled or greedy in evaluation). Loaded from a
// Protobuf Policy file whose size, format, architecture, observation spec, shapes, value ranges,
// normalisation and checksum are all checked; a bad file is refused with the reason and the caller keeps the
// policy it had. Const methods are thread-safe: one const GatePolicy may serve any number of
// threads, each passing its own Workspace (or using the calling thread's, see below).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

#include "agent/common/random.hpp"
#include "agent/common/status.hpp"
#include "agent/gate/features.hpp"
#include "agent/gate/mlp.hpp"
#include "idl/policy.pb.h"

namespace tacc::agent {

inline constexpr uint32_t kPolicyFormatVersion = 1;
// The format of an ensemble or of a policy with the news-fits rule (idl/policy.proto members,
// news_fits): builds that read only version 1 refuse such a file rather than run another gate.
inline constexpr uint32_t kPolicyEnsembleFormatVersion = 2;
// Most members an ensemble may have.
inline constexpr int kMaxEnsembleMembers = 64;
inline constexpr const char* kPolicyArchitecture = "mlp-tanh-bernoulli";
// Largest policy file, bytes (the shipped ones are 13 kB): room for about 2 million parameters,
// e.g. 1024 hidden units x 2 layers. /dev/zero or a stray file is refused after reading 16 MiB.
inline constexpr size_t kMaxPolicyFileBytes = 16u << 20;
// Largest actor shape a policy may declare.
inline constexpr uint32_t kMaxPolicyHidden = 1024;
inline constexpr uint32_t kMaxPolicyLayers = 8;
// Value bounds that keep single-precision inference finite (no overflow to inf, so no NaN):
// weights within +-1e6, normalisation means within +-1e12, variances in [1e-12, 1e12].
inline constexpr double kMaxPolicyWeight = 1e6;
inline constexpr double kMaxPolicyMean = 1e12;
inline constexpr double kMinPolicyVariance = 1e-12;
inline constexpr double kMaxPolicyVariance = 1e12;

class GatePolicy {
 public:
  // Scratch of inference, owned by the caller: the single-precision copy of the weights of the
  // policy state it last served, and the activations. Reused across calls and policies: it refills
  // its copy when handed a policy state other than the one it holds. Not shareable between
  // threads; one per thread or per agent node.
  class Workspace {
   private:
    friend class GatePolicy;
    uint64_t revision_ = 0;  // the policy state the copy is of (0: none)
    std::vector<Eigen::MatrixXf> w_;
    std::vector<Eigen::VectorXf> b_;
    std::vector<Eigen::VectorXf> a_;  // [0] = normalised input, [l] = tanh output of layer l
    std::vector<Workspace> members_;  // an ensemble's other members'
  };

  // A fresh policy with seeded weights (P(transmit) close to 0.5 everywhere) and identity
  // normalisation.
  // `set`: the observation's feature set the policy reads (features.hpp).
  static GatePolicy initial(const MlpShape& shape, uint64_t seed,
                            FeatureSet set = FeatureSet::kV1);
  static Result<GatePolicy> from_proto(const idl::Policy& p);
  // The ensemble of single policy files' messages (2 to kMaxEnsembleMembers, format_version 1,
  // one feature set): its P(transmit) is the mean of theirs, each kept verbatim as a member (the
  // provenance of each training stays with it). The ensemble's own provenance starts empty.
  // Errors: invalid_argument (too few or too many, an ensemble among them, feature sets that
  // differ), and each member's from_proto error, naming the member ("member 2: ...").
  static Result<GatePolicy> ensemble(const std::vector<idl::Policy>& members);
  // A policy file's bytes (at most kMaxPolicyFileBytes): parsed, then from_proto's checks.
  static Result<GatePolicy> parse(const std::string& bytes);
  // Reads `path` (refused beyond kMaxPolicyFileBytes) and parses it; errors name the file.
  static Result<GatePolicy> load(const std::string& path);

  idl::Policy to_proto(uint64_t version = 0, const std::string& trained_by = "") const;
  Status save(const std::string& path, uint64_t version = 0,
              const std::string& trained_by = "") const;

  // The same policy with feature `index` cut off (its first-layer weights zeroed): it then acts
  // as if the feature always read its normalisation mean (an ablation; a new revision).
  GatePolicy without_feature(int index) const;
  // The same policy whose greedy rule transmits iff its P(transmit) > `threshold` (in (0, 1)):
  // the output bias moved by log((1 - threshold) / threshold). A sampled gate's probabilities
  // move with it. 0.5 returns the policy unchanged.
  GatePolicy with_greedy_threshold(double threshold) const;

  // P(transmit | observation): an ensemble's is the mean of its members'.
  double transmit_probability(const Observation& o, Workspace& ws) const;
  // The gate's action: a Bernoulli draw, or the more likely action when greedy.
  bool decide(const Observation& o, Rng& rng, bool greedy, Workspace& ws) const;
  // The same with the calling thread's own workspace (thread_local: no allocation after the
  // first call, and a refill whenever the thread alternates between policies).
  double transmit_probability(const Observation& o) const;
  bool decide(const Observation& o, Rng& rng, bool greedy) const;

  // An ensemble's first member is the policy's own network (actor(), the normalisation); the
  // others are members() (without_feature and with_greedy_threshold change every member alike).
  const Mlp& actor() const { return actor_; }
  bool is_ensemble() const { return !members_.empty(); }
  int ensemble_size() const { return 1 + static_cast<int>(members_.size()); }
  const std::vector<GatePolicy>& members() const { return members_; }
  // The news-fits rule (gate.hpp): news the last frame had room for goes out without asking
  // the network. A setting of the file, not learned; off in every file the trainer writes unless
  // asked (tacc_trainer --news-fits).
  bool news_fits() const { return news_fits_; }
  GatePolicy with_news_fits(bool on) const;
  // The feature set its observations must be computed with (the file's; kV1 for older files).
  FeatureSet feature_set() const { return feature_set_; }
  // Gives the policy a new revision, so that workspaces refill their single-precision copy of
  // the weights; call again after every change made through an earlier reference.
  Mlp& mutable_actor() {
    revision_ = next_revision();
    checksum_.clear();
    member_files_.clear();  // the members are written again from the networks
    return actor_;
  }
  // The checksum of the Policy message the policy was read from (from_proto, load); empty for a
  // policy made in memory or changed since (mutable_actor, set_normalization).
  const std::string& checksum() const { return checksum_; }
  // What made the policy: read from its file, written by to_proto and save (empty unless set).
  const idl::Provenance& provenance() const { return provenance_; }
  void set_provenance(const idl::Provenance& p) { provenance_ = p; }
  // The trainer's settings that made the policy (read and written like the provenance).
  const idl::LearningSettings& learning() const { return learning_; }
  void set_learning(const idl::LearningSettings& s) { learning_ = s; }
  const Observation& mean() const { return mean_; }
  const Observation& inv_std() const { return inv_std_; }
  // Sets the normalisation (variance > 0 everywhere).
  Status set_normalization(const Observation& mean, const Observation& variance, double count);
  Observation normalize(const Observation& o) const {
    return ((o - mean_).array() * inv_std_.array()).matrix();
  }

 private:
  explicit GatePolicy(const MlpShape& shape) : actor_(shape) {}
  // A process-unique id (from 1): each state of the weights gets its own, copies share it.
  static uint64_t next_revision();
  // Inference runs in single precision on a copy of the weights (Eigen vectorises float tanh);
  // training uses the double-precision actor.
  void fill(Workspace& ws) const;

  // The Policy message of this single network (format 1, no members), as to_proto writes it.
  idl::Policy single_proto(uint64_t version, const std::string& trained_by) const;

  Mlp actor_;
  FeatureSet feature_set_ = FeatureSet::kV1;
  std::vector<GatePolicy> members_;         // an ensemble's members after the first
  std::vector<idl::Policy> member_files_;   // every member's message as read (empty: write anew)
  bool news_fits_ = false;
  Observation mean_ = Observation::Zero();
  Observation variance_ = Observation::Ones();
  Observation inv_std_ = Observation::Ones();
  double count_ = 0.0;
  uint64_t revision_ = next_revision();
  std::string checksum_;
  idl::Provenance provenance_;
  idl::LearningSettings learning_;
};

// FNV-1a 64 of bytes, as 16 hex digits.
std::string fnv1a_hex(const std::string& bytes);
// FNV-1a 64 (hex) of a Policy with its checksum field cleared.
std::string policy_checksum(const idl::Policy& p);

}  // namespace tacc::agent
