#include "channel_emulator/dds/channel_dds.hpp"

#include <cstdio>
#include <optional>
#include <set>
#include <thread>

#include "agent/common/log.hpp"
#include "agent/dds/contract.hpp"
#include "agent/dds/dds_participant.hpp"
#include "agent/dds/dds_wire.hpp"
#include "agent/dds/security.hpp"
#include "idl/dds/tacc_ddsPubSubTypes.h"

namespace tacc::channel {

namespace {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

}  // namespace

class DdsHost::Impl {
 public:
  Impl(const agent::Scenario& s, std::vector<int> nodes, const DdsHostOptions& o,
       const std::atomic<bool>* stop)
      : scenario_(&s),
        ids_(std::move(nodes)),
        options_(o),
        stop_(stop),
        n_(s.num_agents()),
        live_(s.num_agents(), false) {}

  ~Impl() {
    if (!control_) return;
    tacc::dds::EpisodeControl ctl = start_;
    ctl.command(agent::kCommandShutdown);
    control_->write(&ctl);
    control_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
  }

  Status connect() {
    agent::DdsConfig config;
    config.domain = options_.domain;
    config.profile_file = options_.profile;
    config.addresses.interface = options_.interface_address;
    config.discovery = agent::DiscoveryRole::kServer;  // every agent of the run is its client
    config.security_dir = options_.security_dir;
    config.identity = agent::channel_identity();
    auto p = agent::DdsParticipant::create(config, "tacc_channel");
    if (!p) return p.error();
    participant_ = std::move(*p);
    auto up_t =
        participant_->topic(agent::kUplinkTopic, TypeSupport(new tacc::dds::UplinkPubSubType()));
    auto ctl_t = participant_->topic(agent::kControlTopic,
                                     TypeSupport(new tacc::dds::EpisodeControlPubSubType()));
    auto hb_t = participant_->topic(agent::kHeartbeatTopic,
                                    TypeSupport(new tacc::dds::HeartbeatPubSubType()));
    if (!up_t || !ctl_t || !hb_t)
      return (!up_t ? up_t.error() : !ctl_t ? ctl_t.error() : hb_t.error());
    // Every node's partition; a node's samples are taken only from a writer in its own.
    auto up_r = participant_->reader(*up_t, agent::kFrameReaderProfile, agent::node_partitions());
    auto hb_r = participant_->reader(*hb_t, agent::kStateReaderProfile, agent::node_partitions());
    auto ctl_w = participant_->writer(*ctl_t, agent::kStateWriterProfile);
    if (!up_r || !hb_r || !ctl_w)
      return (!up_r ? up_r.error() : !hb_r ? hb_r.error() : ctl_w.error());
    uplinks_ = *up_r;
    heartbeats_ = *hb_r;
    control_ = *ctl_w;
    downlinks_.assign(n_, nullptr);
    for (int id : ids_) {
      auto t = participant_->topic(agent::downlink_topic(id),
                                   TypeSupport(new tacc::dds::DownlinkPubSubType()));
      if (!t) return t.error();
      auto w = participant_->writer(*t, agent::kFrameWriterProfile);
      if (!w) return w.error();
      downlinks_[id] = *w;
    }

    // Wait for every node's hello and for its downlink to be matched.
    std::set<int> hello;
    // The timeout counts from the last node that connected: a swarm that keeps connecting (a
    // loaded machine starting hundreds of agents) is waited for, a silent one is not.
    const auto timeout = std::chrono::duration_cast<Clock::duration>(options_.discovery_timeout);
    auto end = Clock::now() + timeout;
    int connected = 0;
    auto ready = [&](int id) {
      PublicationMatchedStatus pm;
      downlinks_[id]->get_publication_matched_status(pm);
      return hello.count(id) && pm.current_count > 0;
    };
    while (Clock::now() < end && !(stop_ && stop_->load())) {
      tacc::dds::Heartbeat hb;
      SampleInfo info;
      while (heartbeats_->take_next_sample(&hb, &info) == ReturnCode_t::RETCODE_OK)
        if (info.valid_data && (options_.run_id == 0 || hb.run_id() == options_.run_id) &&
            participant_->from_node(info.publication_handle, hb.node()))
          hello.insert(hb.node());
      SubscriptionMatchedStatus sm;
      uplinks_->get_subscription_matched_status(sm);
      int ok = 0;
      for (int id : ids_) ok += ready(id);
      if (ok == static_cast<int>(ids_.size()) && sm.current_count >= static_cast<int>(ids_.size()))
        break;
      if (ok > connected) {
        connected = ok;
        end = Clock::now() + timeout;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::string absent;
    for (int id : ids_) {
      live_[id] = ready(id);
      if (!live_[id]) absent += " " + std::to_string(id);
    }
    if (!absent.empty())
      log::warning("channel_dds",
                   "nodes not connected %.1f s after the last one that did:%s (they will be "
                   "marked down)",
                   options_.discovery_timeout.count(), absent.c_str());

    start_.run_id(options_.run_id);  // a shutdown before the first episode must reach the agents
    return {};
  }

  Status begin_episode(const agent::Scenario& s, uint32_t episode, uint64_t seed,
                       uint64_t policy_version) {
    if (s.num_agents() != n_)
      return Error::invalid_argument("the episode's scenario has another number of agents");
    scenario_ = &s;
    episode_ = episode;
    frames_ = options_.frames > 0 ? options_.frames : s.episode_frames;
    const std::string digest = agent::scenario_digest(agent::to_proto(s).SerializeAsString());
    start_.run_id(options_.run_id);
    start_.episode(episode);
    start_.command(agent::kCommandStart);
    start_.seed(seed);
    start_.scenario_digest(digest);
    start_.frames(static_cast<uint32_t>(frames_));
    start_.policy_version(policy_version);
    start_.lookahead(options_.lookahead);
    for (NodeClaim& c : claims_) c = NodeClaim();
    if (!control_->write(&start_)) return Error::unavailable("cannot publish the episode start");
    // Every live node says when it is set up for this episode (scenario resolved, policy
    // weights in hand).
    std::vector<bool> ready(n_, false);
    // As in connect(): the timeout counts from the last node that said it is ready.
    const auto timeout = std::chrono::duration_cast<Clock::duration>(options_.discovery_timeout);
    auto end = Clock::now() + timeout;
    auto all_ready = [&] {
      for (int id : ids_)
        if (live_[id] && !ready[id]) return false;
      return true;
    };
    while (!all_ready() && Clock::now() < end && !(stop_ && stop_->load())) {
      tacc::dds::Heartbeat hb;
      SampleInfo info;
      while (heartbeats_->take_next_sample(&hb, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data || (options_.run_id != 0 && hb.run_id() != options_.run_id) ||
            hb.node() >= n_ || hb.state() != agent::kHeartbeatReady || hb.episode() != episode ||
            hb.scenario_digest().to_string() != digest ||
            !participant_->from_node(info.publication_handle, hb.node()))
          continue;
        // A node set up with other weights than the episode needs (weights from another writer)
        // is not ready: its experience would be off-policy.
        if (policy_version != 0 && hb.policy_version() != policy_version) {
          log::warning("channel_dds",
                       "episode %u: node %d holds policy weights version %llu, the "
                       "episode needs %llu",
                       episode, hb.node(), static_cast<unsigned long long>(hb.policy_version()),
                       static_cast<unsigned long long>(policy_version));
          continue;
        }
        if (!ready[hb.node()]) end = Clock::now() + timeout;
        ready[hb.node()] = true;
      }
      if (!all_ready())
        heartbeats_->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 20'000'000));
    }
    std::string absent;
    for (int id : ids_)
      if (live_[id] && !ready[id]) {
        live_[id] = false;
        absent += " " + std::to_string(id);
      }
    if (!absent.empty())
      log::warning("channel_dds",
                   "episode %u: nodes not ready %.1f s after the last one that was:%s (they "
                   "will be marked down)",
                   episode, options_.discovery_timeout.count(), absent.c_str());
    return {};
  }

  void end_episode() {
    tacc::dds::EpisodeControl ctl = start_;
    ctl.command(agent::kCommandStop);
    control_->write(&ctl);
  }

  bool live(int node) const { return node >= 0 && node < n_ && live_[node]; }
  std::vector<int> absent() const {
    std::vector<int> out;
    for (int id : ids_)
      if (!live_[id]) out.push_back(id);
    return out;
  }
  agent::DdsParticipant& participant() { return *participant_; }

  const std::vector<int>& nodes() const { return ids_; }

  void send(int frame, const std::vector<Downlink>& downlinks) {
    bool traffic = false;
    for (int id : ids_) {
      NodeClaim& c = claims_[id];
      c.reply = false;
      c.implied.reset();
      if (!live_[id]) continue;
      const bool deliveries = !downlinks[id].deliveries.empty();
      // Lookahead: a round trip where the claim ends (or there is none), or where a round end
      // it calls idle gets something to merge; the uplink it implies elsewhere.
      bool idle_round_end = false;
      while (c.next_round_end < c.idle_round_ends.size() &&
             c.idle_round_ends[c.next_round_end] < frame)
        ++c.next_round_end;
      if (c.next_round_end < c.idle_round_ends.size())
        idle_round_end = c.idle_round_ends[c.next_round_end] == frame;
      const bool round_trip =
          !options_.lookahead || frame >= c.next_act_frame || (idle_round_end && deliveries);
      if (!round_trip) {
        c.last.frame = frame;
        c.last.status = idle_round_end ? agent::NodeStatus::kDecided : agent::NodeStatus::kBusy;
        c.implied = c.last;
        if (!deliveries) continue;
        // Busy, with something to merge at the end of its round: that round end acts.
        c.next_act_frame = c.next_round_end < c.idle_round_ends.size()
                               ? c.idle_round_ends[c.next_round_end]
                               : c.next_act_frame;
        c.idle_round_ends.clear();
        c.next_round_end = 0;
      }
      if (auto st = agent::to_wire(downlinks[id].deliveries, downlinks[id].feedback, id, frame,
                                   options_.run_id, episode_, &down_);
          !st) {
        log::warning("channel_dds", "frame %d: downlink of node %d: %s", frame, id,
                     st.message().c_str());
        continue;
      }
      down_.reply(round_trip);
      c.reply = round_trip;
      traffic = true;
      ++(round_trip ? figures_.round_trips : figures_.oneway_downlinks);
      if (!downlinks_[id]->write(&down_))
        log::warning("channel_dds", "frame %d: downlink write to node %d failed", frame, id);
    }
    ++figures_.frames;
    if (!traffic) ++figures_.silent_frames;
  }

  void collect(int frame, CollectResult& result) {
    const auto deadline = options_.realtime ? deadline_ : Clock::now() + options_.barrier_timeout;
    int waiting = 0;
    for (int id : ids_) {
      if (!live_[id] || result.uplinks[id]) continue;
      if (claims_[id].implied)
        result.uplinks[id] = std::move(claims_[id].implied);
      else
        waiting += claims_[id].reply;
    }
    // Taken also when no uplink is awaited: a hostile writer's samples do not pile up.
    while (true) {
      SampleInfo info;
      while (uplinks_->take_next_sample(&up_, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        const int id = up_.node();
        const bool mine = id < n_ && downlinks_[id] != nullptr;
        if ((options_.run_id != 0 && up_.run_id() != options_.run_id) ||
            up_.episode() != episode_ || !mine) {
          ++result.invalid;  // another run, another episode, or a node this host does not serve
          continue;
        }
        if (!live_[id]) continue;  // already given up on
        // A node is pinned to the DDS writer of its first accepted uplink: a sample from any
        // other writer is dropped whatever frame it names.
        if (writer_of_[id] != InstanceHandle_t() && writer_of_[id] != info.publication_handle) {
          log::warning("channel_dds",
                       "frame %d: dropped uplink claiming node %d: sent by another "
                       "DDS writer",
                       frame, id);
          ++result.invalid;
          continue;
        }
        // Until then, only a writer in the node's partition may speak for it (with DDS Security
        // only the node's identity may publish there).
        if (writer_of_[id] == InstanceHandle_t() &&
            !participant_->from_node(info.publication_handle, id)) {
          log::warning("channel_dds",
                       "frame %d: dropped uplink claiming node %d: its writer is not in the "
                       "node's partition",
                       frame, id);
          ++result.invalid;  // the genuine uplink is still awaited
          continue;
        }
        const int f = static_cast<int>(up_.frame());
        if (f < frame) {
          result.late.push_back(id);
          continue;
        }
        if (f > frame || result.uplinks[id] || !claims_[id].reply) {
          ++result.invalid;  // answers a frame not sent yet, answers twice, or unasked
          continue;
        }
        agent::NodeFrameOutput u = agent::from_wire(up_);
        auto claim = agent::claim_from_wire(up_, frames_);
        Status st = validate_uplink(*scenario_, id, frame, u);
        if (st && !claim) st = claim.error();
        if (!st) {
          // Dropped, and the genuine uplink of that node is still awaited.
          log::warning("channel_dds", "frame %d: dropped uplink claiming node %d: %s", frame, id,
                       st.message().c_str());
          ++result.invalid;
          result.rejected.emplace_back(id, st.message());
          continue;
        }
        if (writer_of_[id] == InstanceHandle_t()) writer_of_[id] = info.publication_handle;
        NodeClaim& c = claims_[id];
        c.next_act_frame = claim->next_act_frame;
        c.idle_round_ends = std::move(claim->idle_round_ends);
        c.next_round_end = 0;
        c.last = u;
        c.last.transmit = false;
        c.last.message.clear();
        c.last.rejected_messages = 0;
        result.uplinks[id] = std::move(u);
        --waiting;
      }
      if (waiting <= 0 || (stop_ && stop_->load())) break;
      const auto now = Clock::now();
      if (now >= deadline) break;
      const auto left =
          std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now).count();
      uplinks_->wait_for_unread_message(eprosima::fastrtps::Duration_t(
          static_cast<int32_t>(left / 1'000'000'000), static_cast<uint32_t>(left % 1'000'000'000)));
    }
    // A node asked and not answered (realtime: late; it is counted missing) is asked again.
    for (int id : ids_)
      if (claims_[id].reply && !result.uplinks[id]) claims_[id].next_act_frame = frame + 1;
  }

  const FrameProtocolCounts& figures() const { return figures_; }

  void mark_down(int node) {
    if (node < n_) live_[node] = false;
  }
  void set_deadline(Clock::time_point deadline) { deadline_ = deadline; }

 private:
  const agent::Scenario* scenario_;
  std::vector<int> ids_;
  DdsHostOptions options_;
  const std::atomic<bool>* stop_;
  int n_;
  int frames_ = 0;
  uint32_t episode_ = 0;
  std::vector<bool> live_;
  std::unique_ptr<agent::DdsParticipant> participant_;
  DataReader* uplinks_ = nullptr;
  DataReader* heartbeats_ = nullptr;
  DataWriter* control_ = nullptr;
  std::vector<DataWriter*> downlinks_;
  std::vector<InstanceHandle_t> writer_of_ = std::vector<InstanceHandle_t>(n_);
  // What the channel knows of each node's next uplinks (the lookahead claim of its last one).
  struct NodeClaim {
    int next_act_frame = 1;                         // the next round trip
    std::vector<int> idle_round_ends;               // inside (last answered frame, next_act_frame)
    size_t next_round_end = 0;                      // the first of them not yet passed
    agent::NodeFrameOutput last;                    // its last uplink, as a busy frame repeats it
    bool reply = false;                             // this frame's downlink asks for an answer
    std::optional<agent::NodeFrameOutput> implied;  // this frame's uplink, from the claim
  };
  std::vector<NodeClaim> claims_ = std::vector<NodeClaim>(n_);
  FrameProtocolCounts figures_;
  tacc::dds::EpisodeControl start_;
  tacc::dds::Downlink down_;
  tacc::dds::Uplink up_;
  Clock::time_point deadline_{};
};

DdsHost::DdsHost(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DdsHost::~DdsHost() = default;

Result<std::unique_ptr<DdsHost>> DdsHost::connect(const agent::Scenario& s,
                                                  const std::vector<int>& nodes,
                                                  const DdsHostOptions& o,
                                                  const std::atomic<bool>* stop) {
  if (static_cast<int64_t>(s.channel.slots_per_frame) * s.channel.mtu_bits >
      8 * static_cast<int64_t>(agent::kMaxWireMessageBytes))
    return Error::invalid_argument("a frame of this scenario carries more than " +
                                   std::to_string(agent::kMaxWireMessageBytes) +
                                   " bytes, more than the DDS wire types hold");
  // Every grant takes a slot: at most one delivery per slot and frame.
  if (static_cast<size_t>(s.channel.slots_per_frame) > agent::kMaxDeliveriesPerFrame)
    return Error::invalid_argument("a frame of this scenario has more than " +
                                   std::to_string(agent::kMaxDeliveriesPerFrame) +
                                   " slots, more deliveries than the DDS Downlink holds");
  auto impl = std::make_unique<Impl>(s, nodes, o, stop);
  if (auto st = impl->connect(); !st) return st.error();
  return std::unique_ptr<DdsHost>(new DdsHost(std::move(impl)));
}

Status DdsHost::begin_episode(const agent::Scenario& s, uint32_t episode, uint64_t seed,
                              uint64_t policy_version) {
  return impl_->begin_episode(s, episode, seed, policy_version);
}
void DdsHost::end_episode() { impl_->end_episode(); }
bool DdsHost::live(int node) const { return impl_->live(node); }
agent::DdsParticipant& DdsHost::participant() { return impl_->participant(); }
const std::vector<int>& DdsHost::nodes() const { return impl_->nodes(); }
void DdsHost::send(int frame, const std::vector<Downlink>& d) { impl_->send(frame, d); }
void DdsHost::collect(int frame, CollectResult& r) { impl_->collect(frame, r); }
void DdsHost::mark_down(int node) { impl_->mark_down(node); }
void DdsHost::set_deadline(Clock::time_point t) { impl_->set_deadline(t); }
std::vector<int> DdsHost::absent() const { return impl_->absent(); }
FrameProtocolCounts DdsHost::frame_protocol() const { return impl_->figures(); }

}  // namespace tacc::channel
