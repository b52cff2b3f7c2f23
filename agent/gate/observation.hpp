// The observation o_{j,t} of one gate decision (paper section III-A; the vector and the names of
// its features are in agent/gate/features.hpp). The paper takes its features from its reference
// [23], which is not public; these are our definitions, each in [0, 1]:
//
//  0 bk_clique_share        size of the largest maximal clique containing the agent, over n, in
//                           the neighbour graph as the agent knows it (below), found with
//                           Bron-Kerbosch with pivoting;
//  1 disagree_share         of the recently heard neighbours, the share whose last-known claims
//                           disagree with the agent's beliefs (another winner for some task);
//                           0 when it heard nobody;
//  2 vom_change_share       value of message: of the (neighbour, entry) pairs formed by the
//                           entries the agent would send now and its neighbours' last-known
//                           entries for the same tasks, the share that the ACBBA rules would
//                           change (any action but leave);
//  3 staleness              frames since the agent last sent, over 50, capped at 1;
//  4 time                   the normalised time step t / T;
//  5 queue_fill             its TDMA queue length over the queue capacity;
//  6 slot_occupancy         the share of the last frame's slots that were used;
//  7 last_delivered         1 if its last message reached at least one receiver;
//  8 changed_since_send     1 if the agent's beliefs or bundle changed since its last send (the
//                           event-triggered gate's trigger);
//  9 refresh_progress       computation rounds since its last send over the refresh period in
//                           rounds, capped at 1 (1: the event gate's staleness refresh is due);
//                           0 when the scenario has no refresh;
// 10 changed_entries_share  tasks whose winner or bid differs from what the agent believed at
//                           its last send (before any send: from no winner), over m;
// 11 outgoing_share         the entries it would send now, over m (the message's size).
//
// Feature set kV2 (features.hpp; what policies trained since issue 12 use) keeps 1-3, 5-9 and 11
// and replaces three features whose meaning depended on the swarm's size or the episode's length,
// and which did not tell a gate that a repair is due:
//
//  0 clique_heard_share     the same largest clique, over 1 + the recently heard neighbours
//                           instead of over n: how connected the neighbourhood the agent hears
//                           is, whatever the swarm's size (over n, 5 neighbours in a clique read
//                           0.2 at n = 30 and 0.1 at n = 60);
//  4 floor_progress         rounds in a row the gate has held back what the protocol had to send,
//                           over the safety floor's K (nodes.floor_rounds), capped at 1 (1: the
//                           floor sends at this decision whatever the gate says); 0 when the floor
//                           is off. Replaces time t / T, which depends on the episode length the
//                           policy was trained with and has no meaning in an open-ended mission;
//                           the floor's progress is what says "a repair is due";
// 10 silence                frames since the agent last heard any neighbour (from the start when
//                           it never did), over 50, capped at 1: an isolated agent's messages are
//                           lost or unanswered, so it should repeat rather than wait for news.
//                           Replaces changed_entries_share, a count over m that shrinks with the
//                           number of tasks (3 changed tasks read 0.15 at m = 20 and 0.017 at
//                           m = 180) and repeats changed_since_send's information.
//
// Feature set kV3 (the latest; tacc_general4.pb is of it, tacc_general3.pb and tacc_general2.pb
// of kV2, the first gates of kV1) is kV2 with one feature replaced:
//
//  3 reception_share        of the messages the agent's recent neighbours (the agents it heard in
//                           the last 20 frames) were granted slots for, the share it received,
//                           exponentially averaged over frames (weight 0.9 per frame; the
//                           channel's ChannelFeedback::reception_share, below). A TDMA receiver
//                           knows whose slots were scheduled and which it decoded. Low when links
//                           to the agents it hears lose messages, whatever the load (a node that
//                           hears nobody reads 1: silence covers it; a neighbour lost altogether
//                           counts for the window only); slot_occupancy alone cannot tell a
//                           busy channel (hold back) from a lossy one (repeat), and a gate trained
//                           on both read the repairs of a lossy channel as congestion. Replaces
//                           staleness, which repeated refresh_progress in frames instead of rounds.
//
// (Feature 1 used to be "of the disagreeing neighbours, the share in a maximal clique with the
// agent"; since the agent has an edge to every neighbour it knows, every maximal clique contains
// it and that share was always 1 or 0.)
//
// The neighbour graph as the agent knows it: the vertices are the agent and every agent it heard
// from in the last `window` frames; there is an edge agent-k for each of those k, and k-j when k's
// recent message carried a claim of j's that j also sent itself recently (k evidently hears j).
// Channel-access features 5-7 come from the channel's feedback in the Downlink.
//
// Cost: for swarms of at most 64 agents observe() keeps per-neighbour bitsets and counts up to
// date as messages arrive and beliefs change, so a decision costs O(n + m + changes since the
// last decision) word operations plus a maximum-clique search when the neighbour graph changed;
// larger swarms use observe_reference(), which computes every definition from scratch. The
// last-known entries are stored task-major ([task * n + k]: a belief change of the agent walks
// one contiguous row). A message shared by many receivers (one broadcast, one WireMessage) can
// carry a MessageDigest: the first receiver that knows the sender's previous message notes which
// entries the new one carries unchanged from it, and every receiver whose last message from that
// sender was that same previous one then compares only the other entries.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "agent/allocation/allocation_agent.hpp"
#include "agent/allocation/bid_message.hpp"
#include "agent/gate/features.hpp"

namespace tacc::agent {

// What the channel tells a node about its medium access after a frame (the Downlink's feedback).
// The shares are rounded to float, as the Downlink carries them, so that every node kind sees the
// same values.
// The window of "recently heard" (frames): the neighbour graph of the observation and the
// reception share's neighbours (channel::FrameEngine) both use it.
inline constexpr int kObservationWindowFrames = 20;

struct ChannelFeedback {
  int queue_length = 0;
  int queue_capacity = 4;
  double slot_occupancy = 0.0;
  bool last_delivered = false;
  // Of the messages granted to the agents this node heard in the last kObservationWindowFrames
  // frames, the share it received, exponentially averaged (channel::FrameEngine computes it; 1
  // before any). Only partial loss lowers it: a node that never heard anyone reads 1 (silence
  // says so), and a neighbour lost altogether leaves the count after the window.
  double reception_share = 1.0;
};

// What the agent node knows about its own sending (features 8 and 9).
struct SendState {
  bool changed = false;       // beliefs or bundle changed since the last send
  int rounds_since_send = 0;  // computation rounds since the last send
  int refresh_rounds = 0;     // the staleness refresh period in rounds (0: none)
  int held_rounds = 0;        // rounds in a row the gate held back (the safety floor's count)
  int floor_rounds = 0;       // the safety floor's K (0: off)
};

// What trackers note about one broadcast, shared by all its receivers' trackers (the frame
// engine's receivers share one WireMessage, agent/node/agent_node.hpp; one thread). Filled by
// the trackers; start it empty. A message's entries never change once it is sent.
struct MessageDigest {
  uint64_t id = 0;       // 0: no tracker has seen the message yet
  int num_agents = 0;    // the swarm the digest was made for (n, m of the trackers)
  int num_tasks = 0;
  bool usable = false;   // every task in range, none twice: the digest may be used
  uint64_t relayed = 0;  // bits j: entries name winner j, not the sender (fast path, n <= 64)
  std::vector<uint64_t> tasks;  // bitset of the tasks the message carries
  // Relative to an earlier message of the sender (`against`, 0: slot unused): the indices of
  // the entries that do not carry the same (winner, bid, time) for a task `against` also
  // carried. Two slots: the receivers that missed the sender's previous message mostly share
  // the one before.
  struct Relative {
    uint64_t against = 0;
    std::vector<uint32_t> changed;
  };
  std::array<Relative, 2> relative;
};

// Whether the ACBBA rules (total order, epsilon 0) would change the receiver's entry: the same
// as decide_acbba({sender, receiver, sent, held}, AcbbaRules::kTotalOrder).action != kLeave,
// read from a table of the rules' verdicts per relation, bid order and time order.
bool acbba_would_change(int sender, int receiver, const TaskBelief& sent, const TaskBelief& held);

class ObservationTracker {
 public:
  ObservationTracker(int num_agents, int num_tasks, int self, int episode_frames,
                     int window_frames = 20, FeatureSet set = FeatureSet::kV1);

  FeatureSet feature_set() const { return set_; }

  // A message from m.sender received at `frame` (frames never decrease between calls). `digest`:
  // the message's shared digest (null: none); the result is the same with or without it.
  void on_message(const BidMessage& m, int frame, MessageDigest* digest = nullptr);
  // The agent sent at `frame`, with the beliefs it has now.
  void on_sent(const AllocationAgent& agent, int frame);

  // The observation for a decision at `frame`. `outgoing` is what the agent would send now: its
  // current beliefs for some tasks (as AllocationAgent::pending_entries gives them). Updates the
  // tracker's caches; the result equals observe_reference() on the same state.
  Observation observe(const AllocationAgent& agent, std::span<const BidEntry> outgoing, int frame,
                      const ChannelFeedback& feedback, const SendState& send);
  // The same features computed directly from the definitions (allocates, scans all n x m
  // last-known entries): the oracle of the tests and the path for more than 64 agents.
  Observation observe_reference(const AllocationAgent& agent, std::span<const BidEntry> outgoing,
                                int frame, const ChannelFeedback& feedback,
                                const SendState& send) const;

 private:
  bool recent(int heard, int frame) const { return heard > 0 && frame - heard <= window_; }
  TaskBelief& known(int k, int task) { return known_[static_cast<size_t>(task) * n_ + k]; }
  const TaskBelief& known(int k, int task) const {
    return known_[static_cast<size_t>(task) * n_ + k];
  }
  // One entry of k's message on the fast path: k's known entry, the disagreement count, the
  // verdict's dirty bit.
  void apply_entry(int k, const BidEntry& e);
  // Fills the parts of a digest that depend only on the message (first sight).
  void prepare_digest(const BidMessage& m, MessageDigest& d) const;
  int& relayed_at(int k, int j) { return relayed_at_[static_cast<size_t>(k) * n_ + j]; }
  int relayed_at(int k, int j) const { return relayed_at_[static_cast<size_t>(k) * n_ + j]; }
  // Features 3-9 and 11, which need no neighbour state.
  void fill_local(Observation& o, size_t outgoing, int frame, const ChannelFeedback& fb,
                  const SendState& send) const;
  // Brings the cached copy of the agent's beliefs, and everything derived from it, up to date.
  void sync_beliefs(const AllocationAgent& agent);
  // Drops the relay edges of row k that are no longer recent; refreshes oldest_relay_[k].
  void expire_relays(int k, int frame);

  // The share the largest clique (agent included) makes of n (kV1) or of the heard (kV2).
  double clique_share(int clique, int num_heard) const;

  int n_, m_, self_, episode_frames_, window_;
  FeatureSet set_;
  bool fast_;  // n <= 64: bitset state below is maintained
  int last_sent_ = 0;
  int last_heard_ = 0;             // last frame a message came from any neighbour (0: never)
  std::vector<int> heard_at_;      // last frame a message came from each agent
  std::vector<int> relayed_at_;    // [k * n + j]: last frame k carried a claim of j's
  std::vector<TaskBelief> known_;  // [task * n + k]: what k last said about task
  std::vector<TaskBelief> sent_;   // the agent's beliefs at its last send

  // Fast-path state (n <= 64); bit k of a mask is agent k.
  std::vector<TaskBelief> mine_;      // the agent's beliefs when last synced
  std::vector<uint64_t> relays_;      // [k]: bits j with relayed_at(k, j) set and not expired
  std::vector<uint64_t> relayed_by_;  // [j]: bits k with relayed_at(k, j) set and not expired
  std::vector<int> oldest_relay_;     // [k]: a lower bound of relayed_at(k, j) over relays_[k]
  std::vector<int8_t> claims_;        // [task * n + k]: known(k, task)'s winner (claim_code)
  std::vector<int> disagreements_;    // [k]: tasks on which k's last-known winner differs
  uint64_t disagreeing_ = 0;          // bits k with disagreements_[k] > 0
  std::vector<uint64_t> changes_;     // [task]: bits k whose known entry the rules would change
  std::vector<uint64_t> dirty_;       // [task]: bits k whose changes_ bit is out of date
  int changed_since_sent_ = 0;        // tasks whose winner or bid differs from sent_
  std::vector<uint64_t> adjacency_;   // [k]: the last neighbour graph searched
  std::vector<uint64_t> last_id_;     // [k]: digest id of the last message from k (0: none)
  std::vector<uint64_t> last_tasks_;  // [k * words + w]: the tasks that message carried
  int task_words_ = 0;                // 64-bit words of a task bitset
  uint64_t graph_vertices_ = 0;
  int graph_clique_ = -1;  // its maximum clique (-1: none searched yet)
};

}  // namespace tacc::agent
