// The observation o_{j,t} of one gate decision (paper section III-A): kObservationSize features,
// each in [0, 1], in the order of `Feature`. Their definitions, and how ObservationTracker
// computes them, are in agent/gate/observation.hpp. The same order is the network's input order
// and the Policy file's observation_spec (GatePolicy refuses a file that lists other names).
//
// Three feature sets exist, of the same size (so the network, the experience and the wire format
// keep one shape): FeatureSet::kV1, the first releases' (every policy file written before the
// set was recorded, e.g. launch/policies/swarm_30uav.pb); FeatureSet::kV2, which replaces three
// features whose meaning changed with the swarm's size or the episode's length by ones that tell a
// gate a repair is due; and FeatureSet::kV3, kV2 with staleness (which repeats refresh_progress in
// frames) replaced by reception_share, which tells a channel that loses messages from one that is
// busy (observation.hpp says which and why). A policy file records its set (idl/policy.proto
// feature_set; absent: kV1) and is observed with it.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string_view>

namespace tacc::agent {

enum class Feature : int {
  // Neighbourhood and message value.
  kBkCliqueShare = 0,
  kDisagreeShare = 1,
  kVomChangeShare = 2,
  // Time and channel access.
  kStaleness = 3,
  kTime = 4,
  kQueueFill = 5,
  kSlotOccupancy = 6,
  kLastDelivered = 7,
  // The event gate's signals.
  kChangedSinceSend = 8,
  kRefreshProgress = 9,
  kChangedEntriesShare = 10,
  kOutgoingShare = 11,
  // Feature set kV2's replacements (the same positions as the kV1 features they replace).
  kCliqueHeardShare = 0,  // replaces kBkCliqueShare
  kFloorProgress = 4,     // replaces kTime
  kSilence = 10,          // replaces kChangedEntriesShare
  // Feature set kV3's replacement (kV2's features otherwise).
  kReceptionShare = 3,  // replaces kStaleness
};

// Which definitions the observation's positions carry. The numbers are those recorded in policy
// files (idl/policy.proto feature_set; 0 there means kV1).
enum class FeatureSet : int { kV1 = 1, kV2 = 2, kV3 = 3 };
inline constexpr FeatureSet kLatestFeatureSet = FeatureSet::kV3;

inline constexpr int kObservationSize = 12;
using Observation = Eigen::Matrix<double, kObservationSize, 1>;

// Feature names, indexed by Feature: the Policy file's observation_spec must equal this list.
inline constexpr std::array<std::string_view, kObservationSize> kFeatureNames = {
    "bk_clique_share",
    "disagree_share",
    "vom_change_share",
    "staleness",
    "time",
    "queue_fill",
    "slot_occupancy",
    "last_delivered",
    "changed_since_send",
    "refresh_progress",
    "changed_entries_share",
    "outgoing_share"};

// Feature set kV2's names: kV1's with positions 0, 4 and 10 replaced.
inline constexpr std::array<std::string_view, kObservationSize> kFeatureNamesV2 = {
    "clique_heard_share",
    "disagree_share",
    "vom_change_share",
    "staleness",
    "floor_progress",
    "queue_fill",
    "slot_occupancy",
    "last_delivered",
    "changed_since_send",
    "refresh_progress",
    "silence",
    "outgoing_share"};

// Feature set kV3's names: kV2's with position 3 replaced.
inline constexpr std::array<std::string_view, kObservationSize> kFeatureNamesV3 = [] {
  auto names = kFeatureNamesV2;
  names[3] = "reception_share";
  return names;
}();

// The names of a feature set, in input order; its size is kObservationSize for every set.
constexpr const std::array<std::string_view, kObservationSize>& feature_names(FeatureSet s) {
  switch (s) {
    case FeatureSet::kV1: return kFeatureNames;
    case FeatureSet::kV2: return kFeatureNamesV2;
    case FeatureSet::kV3: break;
  }
  return kFeatureNamesV3;
}
// The set a number names (1 to kLatestFeatureSet), or nullopt.
constexpr std::optional<FeatureSet> feature_set_of(int number) {
  if (number < static_cast<int>(FeatureSet::kV1) || number > static_cast<int>(kLatestFeatureSet))
    return std::nullopt;
  return static_cast<FeatureSet>(number);
}
constexpr int feature_count(FeatureSet s) { return static_cast<int>(feature_names(s).size()); }
static_assert(feature_count(FeatureSet::kV1) == kObservationSize);
static_assert(feature_count(FeatureSet::kV2) == kObservationSize);
static_assert(feature_count(FeatureSet::kV3) == kObservationSize);

constexpr int feature_index(Feature f) { return static_cast<int>(f); }
// The name of f in feature set s (set 1 when not given: the enum's first names).
constexpr std::string_view feature_name(Feature f, FeatureSet s = FeatureSet::kV1) {
  return feature_names(s)[feature_index(f)];
}
static_assert(feature_index(Feature::kOutgoingShare) + 1 == kObservationSize);
static_assert(feature_name(Feature::kBkCliqueShare) == "bk_clique_share");
static_assert(feature_name(Feature::kOutgoingShare) == "outgoing_share");
static_assert(feature_name(Feature::kReceptionShare, FeatureSet::kV3) == "reception_share");
static_assert(feature_name(Feature::kSilence, FeatureSet::kV3) == "silence");

// Feature f of an observation.
inline double& feature(Observation& o, Feature f) { return o(feature_index(f)); }
inline double feature(const Observation& o, Feature f) { return o(feature_index(f)); }

}  // namespace tacc::agent
