#include "channel_emulator/engine/node_host.hpp"

#include <algorithm>
#include <optional>

namespace tacc::channel {

namespace {

// Whether a bundle of a few tasks is valid (distinct ids in [0, m), the path the same set) by
// pairwise comparisons, without sorting copies; false also when it is too long to check so (the
// sorting check then decides, and gives the reason).
bool valid_small_bundle(const std::vector<int>& bundle, const std::vector<int>& path, int m) {
  constexpr size_t kSmall = 16;
  const size_t k = bundle.size();
  if (k > kSmall || path.size() != k) return false;
  for (size_t i = 0; i < k; ++i) {
    if (bundle[i] < 0 || bundle[i] >= m) return false;
    bool in_bundle = false;
    for (size_t j = 0; j < k; ++j) {
      if (j < i && (bundle[j] == bundle[i] || path[j] == path[i])) return false;  // duplicates
      in_bundle = in_bundle || bundle[j] == path[i];
    }
    if (!in_bundle) return false;
  }
  // k distinct path tasks, each one of the k distinct bundle tasks: the same set.
  return true;
}

}  // namespace

Status validate_uplink(const agent::Scenario& scenario, int node, int frame,
                       const agent::NodeFrameOutput& u, const agent::WireMessage* wire) {
  const int m = scenario.num_tasks();
  if (u.node != node || u.frame != frame) return Error::corruption("wrong node or frame");
  if (static_cast<int>(u.bundle.size()) > scenario.agents[node].capacity)
    return Error::corruption("bundle larger than capacity");
  if (!valid_small_bundle(u.bundle, u.path, m)) {
    thread_local std::vector<int> b, p;  // kept from one uplink to the next for their memory
    b.assign(u.bundle.begin(), u.bundle.end());
    p.assign(u.path.begin(), u.path.end());
    std::sort(b.begin(), b.end());
    std::sort(p.begin(), p.end());
    if (b != p) return Error::corruption("path is not a permutation of the bundle");
    if (std::adjacent_find(b.begin(), b.end()) != b.end())
      return Error::corruption("duplicate task");
    if (!b.empty() && (b.front() < 0 || b.back() >= m))
      return Error::corruption("task id out of range");
  }
  if (u.transmit) {
    if (u.message.empty()) return Error::corruption("transmit without a message");
    const agent::DecodeLimits limits{scenario.num_agents(), m};
    std::optional<Result<agent::BidMessage>> own;
    if (!wire) own = agent::decode(u.message, limits);
    const Result<agent::BidMessage>& msg = wire ? wire->decoded(limits) : *own;
    if (!msg) return msg.error();
    if (msg->sender != node) return Error::corruption("message names another sender");
  }
  return {};
}

VirtualHost::VirtualHost(const agent::Scenario& s, const std::vector<int>& nodes,
                         uint64_t episode_seed, const agent::GateOptions& gate)
    : ids_(nodes), external_(gate.kind == agent::GateKind::kExternal), actions_(nodes.size(), 0) {
  agent::AgentNodeOptions o;
  o.allocation = agent::allocation_options_for(s);
  o.gate = gate;
  nodes_.reserve(nodes.size());
  for (int id : nodes) nodes_.emplace_back(s, id, episode_seed, o);
}

void VirtualHost::send(int frame, const std::vector<Downlink>& downlinks) {
  taking_ = nullptr;  // a frame abandoned after send_taking() must not leave it set
  start(frame, downlinks);
}

void VirtualHost::send_taking(int frame, std::vector<Downlink>& downlinks) {
  taking_ = &downlinks;
  start(frame, downlinks);
}

void VirtualHost::start(int frame, const std::vector<Downlink>& downlinks) {
  pending_.clear();
  for (int id : ids_) pending_.push_back(&downlinks[id]);
  if (!external_) return;
  deciding_.clear();
  for (size_t i = 0; i < nodes_.size(); ++i) {
    actions_[i] = 0;
    const bool decides =
        taking_ ? nodes_[i].begin_frame_taking(frame, (*taking_)[ids_[i]].deliveries,
                                                pending_[i]->feedback)
                : nodes_[i].begin_frame(frame, pending_[i]->deliveries, pending_[i]->feedback);
    if (decides) deciding_.push_back(static_cast<int>(i));
  }
}

void VirtualHost::collect(int frame, CollectResult& result) {
  for (size_t i = 0; i < nodes_.size(); ++i) {
    const int id = ids_[i];
    auto& slot = result.uplinks[id];
    if (id < static_cast<int>(result.spare.size()))
      slot.emplace(std::move(result.spare[id]));
    else
      slot.emplace();
    if (external_)
      nodes_[i].finish_frame(actions_[i] != 0, &*slot);
    else if (taking_)
      nodes_[i].step_taking(frame, (*taking_)[id].deliveries, pending_[i]->feedback, &*slot);
    else
      nodes_[i].step(frame, pending_[i]->deliveries, pending_[i]->feedback, &*slot);
  }
  taking_ = nullptr;
}

}  // namespace tacc::channel
