// The observation o_{j,t} of one gate decision (paper section III-A): kObservationSize features,
// each in [0, 1], in the order of `Feature`. Their definitions, and how ObservationTracker
// computes them, are in agent/gate/observation.hpp. The same order is the network's input order
// and the Policy file's observation_spec (GatePolicy refuses a file that lists other names).
#pragma once

#include <Eigen/Core>
#include <array>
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
};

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

constexpr int feature_index(Feature f) { return static_cast<int>(f); }
constexpr std::string_view feature_name(Feature f) { return kFeatureNames[feature_index(f)]; }
static_assert(feature_index(Feature::kOutgoingShare) + 1 == kObservationSize);
static_assert(feature_name(Feature::kBkCliqueShare) == "bk_clique_share");
static_assert(feature_name(Feature::kOutgoingShare) == "outgoing_share");

// Feature f of an observation.
inline double& feature(Observation& o, Feature f) { return o(feature_index(f)); }
inline double feature(const Observation& o, Feature f) { return o(feature_index(f)); }

}  // namespace tacc::agent
