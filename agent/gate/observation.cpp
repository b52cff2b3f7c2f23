#include "agent/gate/observation.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <climits>
#include <cstring>

#include "agent/gate/cliques.hpp"

namespace tacc::agent {

namespace {
constexpr uint64_t bit(int k) { return uint64_t{1} << k; }
void set_bit(uint64_t& mask, int k, bool on) { mask = on ? mask | bit(k) : mask & ~bit(k); }
bool same_claim(const TaskBelief& a, const TaskBelief& b) {
  return a.winner == b.winner && a.bid == b.bid;
}
// An entry from `sender` naming another agent of the swarm as winner: the sender relays that
// agent's claim.
bool relays(int winner, int sender, int n) { return winner >= 0 && winner < n && winner != sender; }
bool has_task(const uint64_t* bits, int task) { return bits[task >> 6] >> (task & 63) & 1; }
// claims_'s byte for a known entry: its winner when it counts for disagreement (time > 0), a
// winner no agent has when out of [-1, 63] (it differs from every belief, as the int would).
constexpr int8_t kNoClaim = -2, kForeignWinner = 64;
int8_t claim_code(int winner, Tick time) {
  if (time == 0) return kNoClaim;
  return winner >= kNoAgent && winner < 64 ? static_cast<int8_t>(winner) : kForeignWinner;
}

// The order classes of a pair of entries: the bid under the total order (0 the sender's beats
// the receiver's, 1 equal winner and bid, 2 lower) and the time (0 newer, 1 same, 2 older).
bool bid_class_holds(AcbbaBid c, int cls) {
  switch (c) {
    case AcbbaBid::kAny: return true;
    case AcbbaBid::kHigher: return cls == 0;
    case AcbbaBid::kEqual: return cls == 1;
    case AcbbaBid::kEqualSenderLowerId: return false;  // folded into kHigher (total order)
    case AcbbaBid::kLower: return cls == 2;
  }
  return false;
}
bool time_class_holds(AcbbaTime c, int cls) {
  switch (c) {
    case AcbbaTime::kAny: return true;
    case AcbbaTime::kNewer: return cls == 0;
    case AcbbaTime::kSame: return cls == 1;
    case AcbbaTime::kOlder: return cls == 2;
    case AcbbaTime::kNotOlder: return cls <= 1;
    case AcbbaTime::kNotNewer: return cls >= 1;
  }
  return false;
}
constexpr int kWhos = 5;  // Who's values
// [sender view * 5 + receiver view]: bit (bid class * 3 + time class) set when the first row of
// the table that matches (the decision) does anything but leave.
std::array<uint16_t, kWhos * kWhos> verdict_table() {
  std::array<uint16_t, kWhos * kWhos> t{};
  for (int rel = 0; rel < kWhos * kWhos; ++rel)
    for (int cls = 0; cls < 9; ++cls)
      for (const AcbbaRule& r : acbba_table()) {
        if (static_cast<int>(r.relation.sender_view) * kWhos +
                static_cast<int>(r.relation.receiver_view) !=
            rel)
          continue;
        if (!bid_class_holds(r.bid, cls / 3) || !time_class_holds(r.time, cls % 3)) continue;
        if (r.action != Action::kLeave) t[rel] |= static_cast<uint16_t>(1u << cls);
        break;
      }
  return t;
}
const std::array<uint16_t, kWhos * kWhos> kVerdicts = verdict_table();

std::atomic<uint64_t> next_digest_id{0};

// acbba_would_change, inlined where it runs per neighbour and task of a decision.
[[gnu::always_inline]] inline bool would_change(int sender, int receiver, const TaskBelief& sent,
                                               const TaskBelief& held) {
  const bool same_winner = sent.winner == held.winner;
  const bool equal_bid = same_winner && sent.bid == held.bid;
  if (equal_bid && sent.time == held.time) return false;  // identical: rows 5, 13, 22, 32
  // classify() and beats() written out here (this runs per neighbour and task of a decision);
  // the test WouldChangeIsTheAcbbaRulesVerdict holds them to decide_acbba.
  auto who = [&](int z) {
    return static_cast<int>(z == kNoAgent   ? Who::kNone
                            : z == sender   ? Who::kSender
                            : z == receiver ? Who::kReceiver
                                            : Who::kOther);
  };
  const int sent_view = who(sent.winner);
  int held_view = who(held.winner);
  if (sent_view == static_cast<int>(Who::kOther) && held_view == sent_view && !same_winner)
    held_view = static_cast<int>(Who::kFourth);
  const bool sent_beats = sent.bid != held.bid ? sent.bid > held.bid
                                               : sent.winner != kNoAgent &&
                                                     (held.winner == kNoAgent || sent.winner < held.winner);
  const int bid_cls = equal_bid ? 1 : sent_beats ? 0 : 2;
  const int time_cls = sent.time > held.time ? 0 : sent.time == held.time ? 1 : 2;
  return kVerdicts[sent_view * kWhos + held_view] >> (bid_cls * 3 + time_cls) & 1;
}

}  // namespace

bool acbba_would_change(int sender, int receiver, const TaskBelief& sent,
                        const TaskBelief& held) {
  return would_change(sender, receiver, sent, held);
}

ObservationTracker::ObservationTracker(int num_agents, int num_tasks, int self, int episode_frames,
                                       int window, FeatureSet set)
    : n_(num_agents),
      m_(num_tasks),
      self_(self),
      episode_frames_(std::max(1, episode_frames)),
      window_(window),
      set_(set),
      fast_(num_agents <= 64),
      heard_at_(num_agents, 0),
      relayed_at_(static_cast<size_t>(num_agents) * num_agents, 0),
      known_(static_cast<size_t>(num_agents) * num_tasks),
      sent_(num_tasks) {
  if (!fast_) return;
  // Everything starts empty on both sides: no disagreement, and identical (empty) entries, which
  // the rules leave alone, so no change bit is set or stale.
  mine_.resize(num_tasks);
  relays_.assign(num_agents, 0);
  relayed_by_.assign(num_agents, 0);
  oldest_relay_.assign(num_agents, INT_MAX);
  disagreements_.assign(num_agents, 0);
  changes_.assign(num_tasks, 0);
  dirty_.assign(num_tasks, 0);
  adjacency_.assign(num_agents, 0);
  claims_.assign(static_cast<size_t>(num_tasks) * num_agents, kNoClaim);
  task_words_ = (num_tasks + 63) / 64;
  last_id_.assign(num_agents, 0);
  last_tasks_.assign(static_cast<size_t>(num_agents) * task_words_, 0);
}

void ObservationTracker::prepare_digest(const BidMessage& m, MessageDigest& d) const {
  d.id = next_digest_id.fetch_add(1, std::memory_order_relaxed) + 1;
  d.num_agents = n_;
  d.num_tasks = m_;
  d.usable = true;
  d.relayed = 0;
  d.tasks.assign(task_words_, 0);
  for (const BidEntry& e : m.entries) {
    if (e.task < 0 || e.task >= m_) {
      d.usable = false;
      continue;
    }
    uint64_t& word = d.tasks[e.task >> 6];
    if (word & bit(e.task & 63)) d.usable = false;  // a task twice: entry order would matter
    word |= bit(e.task & 63);
    if (relays(e.winner, m.sender, n_)) d.relayed |= bit(e.winner);
  }
}

[[gnu::always_inline]] inline void ObservationTracker::apply_entry(int k, const BidEntry& e) {
  TaskBelief& kn = known(k, e.task);
  // An entry k repeats leaves its disagreement count and the rules' verdict on it as they were
  // (both depend only on the agent's belief and k's entry): nothing to update.
  if (same_belief(kn, e)) return;
  const int mine = mine_[e.task].winner;
  const int delta = (e.time > 0 && e.winner != mine) - (kn.time > 0 && kn.winner != mine);
  if (delta != 0) {
    disagreements_[k] += delta;
    set_bit(disagreeing_, k, disagreements_[k] > 0);
  }
  dirty_[e.task] |= bit(k);
  kn = {e.winner, e.bid, e.time};
  claims_[static_cast<size_t>(e.task) * n_ + k] = claim_code(e.winner, e.time);
}

void ObservationTracker::on_message(const BidMessage& m, int frame, MessageDigest* digest) {
  if (m.sender < 0 || m.sender >= n_ || m.sender == self_) return;
  const int k = m.sender;
  heard_at_[k] = frame;
  last_heard_ = std::max(last_heard_, frame);
  if (!fast_) {
    for (const BidEntry& e : m.entries) {
      if (e.task < 0 || e.task >= m_) continue;
      known(k, e.task) = {e.winner, e.bid, e.time};
      if (relays(e.winner, k, n_)) relayed_at(k, e.winner) = frame;
    }
    return;
  }
  MessageDigest* d = digest;
  if (d && d->id == 0) prepare_digest(m, *d);
  if (d && !(d->usable && d->num_agents == n_ && d->num_tasks == m_)) d = nullptr;
  uint64_t* carried_before = &last_tasks_[static_cast<size_t>(k) * task_words_];
  uint64_t relayed = 0;  // the agents whose claims k carried
  const MessageDigest::Relative* use = nullptr;  // the slot relative to this agent's last
  MessageDigest::Relative* note = nullptr;       // a free slot to fill for the others
  if (d && last_id_[k] != 0) {
    for (MessageDigest::Relative& r : d->relative) {
      if (r.against == last_id_[k]) {
        use = &r;
        break;
      }
      if (r.against == 0 && !note) note = &r;
    }
  }
  if (use) {
    // The last message this agent took from k is the one the slot compares with: every entry
    // not listed repeats what that message said, which is what the agent knows of k.
    for (const uint32_t i : use->changed) apply_entry(k, m.entries[i]);
    relayed = d->relayed;
  } else {
    // Note for the other receivers which entries repeat the last message taken from k (known
    // equals that message's entries for the tasks it carried).
    if (note) note->changed.clear();
    for (size_t i = 0; i < m.entries.size(); ++i) {
      const BidEntry& e = m.entries[i];
      if (e.task < 0 || e.task >= m_) continue;
      if (relays(e.winner, k, n_)) relayed |= bit(e.winner);
      const bool same = same_belief(known(k, e.task), e);
      if (note && !(same && has_task(carried_before, e.task)))
        note->changed.push_back(static_cast<uint32_t>(i));
      if (!same) apply_entry(k, e);
    }
    if (note) note->against = last_id_[k];
  }
  last_id_[k] = d ? d->id : 0;
  if (d) std::copy(d->tasks.begin(), d->tasks.end(), carried_before);
  if (relayed == 0) return;
  for (uint64_t v = relayed; v; v &= v - 1) {
    const int j = std::countr_zero(v);
    relayed_at(k, j) = frame;
    relayed_by_[j] |= bit(k);
  }
  // Every relay of the row renewed now: the bound is exact again (expire_relays need not run).
  oldest_relay_[k] = (relays_[k] & ~relayed) == 0 ? frame : std::min(oldest_relay_[k], frame);
  relays_[k] |= relayed;
}

void ObservationTracker::on_sent(const AllocationAgent& agent, int frame) {
  last_sent_ = frame;
  if (fast_) sync_beliefs(agent);
  sent_ = agent.beliefs();
  changed_since_sent_ = 0;
}

void ObservationTracker::sync_beliefs(const AllocationAgent& agent) {
  const std::vector<TaskBelief>& now = agent.beliefs();
  // Most decisions follow rounds that changed nothing: one block compare first (no padding, so
  // equal bytes are equal beliefs; unequal bytes, e.g. -0 and +0, just take the loop).
  static_assert(sizeof(TaskBelief) == sizeof(int) + sizeof(Bid) + sizeof(Tick));
  if (std::memcmp(mine_.data(), now.data(), sizeof(TaskBelief) * m_) == 0) return;
  for (int t = 0; t < m_; ++t) {
    TaskBelief& was = mine_[t];
    const TaskBelief& is = now[t];
    if (same_claim(was, is) && was.time == is.time) continue;
    if (was.winner != is.winner) {
      // Only a neighbour that names the old winner (+1) or the new one (-1) changes its count
      // (kNoClaim is neither); claims_ holds the neighbours' winners for t side by side, one
      // byte each, compared without branches.
      const int8_t* claim = &claims_[static_cast<size_t>(t) * n_];
      uint64_t named_was = 0, named_is = 0;
      for (int k = 0; k < n_; ++k) {
        named_was |= static_cast<uint64_t>(claim[k] == was.winner) << k;
        named_is |= static_cast<uint64_t>(claim[k] == is.winner) << k;
      }
      for (uint64_t v = named_was; v; v &= v - 1) {
        const int k = std::countr_zero(v);
        disagreeing_ |= bit(k);
        ++disagreements_[k];
      }
      for (uint64_t v = named_is; v; v &= v - 1) {
        const int k = std::countr_zero(v);
        set_bit(disagreeing_, k, --disagreements_[k] > 0);
      }
    }
    changed_since_sent_ += !same_claim(is, sent_[t]) - !same_claim(was, sent_[t]);
    dirty_[t] = ~uint64_t{0};
    was = is;
  }
}

void ObservationTracker::expire_relays(int k, int frame) {
  int oldest = INT_MAX;
  for (uint64_t row = relays_[k]; row; row &= row - 1) {
    const int j = std::countr_zero(row);
    const int at = relayed_at(k, j);
    if (recent(at, frame)) {
      oldest = std::min(oldest, at);
    } else {
      relays_[k] &= ~bit(j);
      relayed_by_[j] &= ~bit(k);
    }
  }
  oldest_relay_[k] = oldest;
}

double ObservationTracker::clique_share(int clique, int num_heard) const {
  return static_cast<double>(clique) / (set_ == FeatureSet::kV1 ? n_ : 1 + num_heard);
}

void ObservationTracker::fill_local(Observation& o, size_t outgoing, int frame,
                                    const ChannelFeedback& fb, const SendState& send) const {
  if (set_ == FeatureSet::kV3)
    feature(o, Feature::kReceptionShare) = std::clamp(fb.reception_share, 0.0, 1.0);
  else
    feature(o, Feature::kStaleness) = std::min(1.0, (frame - last_sent_) / 50.0);
  if (set_ == FeatureSet::kV1) {
    feature(o, Feature::kTime) = std::min(1.0, static_cast<double>(frame) / episode_frames_);
  } else {
    feature(o, Feature::kFloorProgress) =
        send.floor_rounds > 0
            ? std::min(1.0, static_cast<double>(send.held_rounds) / send.floor_rounds)
            : 0.0;
    feature(o, Feature::kSilence) = std::min(1.0, (frame - last_heard_) / 50.0);
  }
  feature(o, Feature::kQueueFill) =
      fb.queue_capacity > 0
          ? std::min(1.0, static_cast<double>(fb.queue_length) / fb.queue_capacity)
          : 0.0;
  feature(o, Feature::kSlotOccupancy) = std::clamp(fb.slot_occupancy, 0.0, 1.0);
  feature(o, Feature::kLastDelivered) = fb.last_delivered ? 1.0 : 0.0;
  feature(o, Feature::kChangedSinceSend) = send.changed ? 1.0 : 0.0;
  feature(o, Feature::kRefreshProgress) =
      send.refresh_rounds > 0
          ? std::min(1.0, static_cast<double>(send.rounds_since_send) / send.refresh_rounds)
          : 0.0;
  feature(o, Feature::kOutgoingShare) =
      m_ > 0 ? std::min(1.0, static_cast<double>(outgoing) / m_) : 0.0;
}

Observation ObservationTracker::observe(const AllocationAgent& agent,
                                        std::span<const BidEntry> outgoing, int frame,
                                        const ChannelFeedback& fb, const SendState& send) {
  if (!fast_) return observe_reference(agent, outgoing, frame, fb, send);
  sync_beliefs(agent);
  Observation o = Observation::Zero();
  uint64_t heard = 0;
  for (int k = 0; k < n_; ++k)
    if (k != self_ && recent(heard_at_[k], frame)) heard |= bit(k);
  const int num_heard = std::popcount(heard);

  // The agent is adjacent to every vertex, so its largest clique is itself plus a maximum
  // clique of the heard neighbours; searched again only when their graph changed.
  bool same_graph = heard == graph_vertices_ && graph_clique_ >= 0;
  for (uint64_t v = heard; v; v &= v - 1) {
    // oldest_relay_ bounds the relay frames of a row from below: while it is recent, all are.
    const int k = std::countr_zero(v);
    if (oldest_relay_[k] != INT_MAX && frame - oldest_relay_[k] > window_) expire_relays(k, frame);
  }
  for (uint64_t v = heard; v; v &= v - 1) {
    const int k = std::countr_zero(v);
    const uint64_t adj = (relays_[k] | relayed_by_[k]) & heard;
    if (adj != adjacency_[k]) {
      adjacency_[k] = adj;
      same_graph = false;
    }
  }
  if (!same_graph) {
    graph_clique_ = max_clique_size(adjacency_.data(), heard);
    graph_vertices_ = heard;
  }
  feature(o, Feature::kBkCliqueShare) = clique_share(1 + graph_clique_, num_heard);
  feature(o, Feature::kDisagreeShare) =
      num_heard > 0 ? static_cast<double>(std::popcount(disagreeing_ & heard)) / num_heard : 0.0;

  int pairs = 0, changes = 0;
  for (const BidEntry& e : outgoing) {
    const int t = e.task;
    const uint64_t stale = dirty_[t] & heard;
    const TaskBelief* row = &known(0, t);
    for (uint64_t v = stale; v; v &= v - 1) {
      const int k = std::countr_zero(v);
      set_bit(changes_[t], k, would_change(self_, k, mine_[t], row[k]));
    }
    dirty_[t] &= ~stale;
    changes += std::popcount(changes_[t] & heard);
    pairs += num_heard;
  }
  feature(o, Feature::kVomChangeShare) = pairs > 0 ? static_cast<double>(changes) / pairs : 0.0;
  if (set_ == FeatureSet::kV1)
    feature(o, Feature::kChangedEntriesShare) =
        m_ > 0 ? static_cast<double>(changed_since_sent_) / m_ : 0.0;
  fill_local(o, outgoing.size(), frame, fb, send);
  return o;
}

Observation ObservationTracker::observe_reference(const AllocationAgent& agent,
                                                  std::span<const BidEntry> outgoing, int frame,
                                                  const ChannelFeedback& fb,
                                                  const SendState& send) const {
  Observation o = Observation::Zero();
  // Vertices: self (index 0) and the recently heard neighbours.
  std::vector<int> ids{self_};
  for (int k = 0; k < n_; ++k)
    if (k != self_ && recent(heard_at_[k], frame)) ids.push_back(k);
  const int v = static_cast<int>(ids.size());
  Graph g(v);
  for (int a = 1; a < v; ++a) {
    g.add_edge(0, a);
    for (int b = 1; b < v; ++b)
      if (a != b && recent(relayed_at(ids[a], ids[b]), frame)) g.add_edge(a, b);
  }
  int largest = 1;
  for_each_maximal_clique(g, [&](const std::vector<int>& c) {
    if (!c.empty() && c.front() == 0) largest = std::max(largest, static_cast<int>(c.size()));
  });
  feature(o, Feature::kBkCliqueShare) = clique_share(largest, v - 1);

  const auto& mine = agent.beliefs();
  int disagree = 0;
  for (int a = 1; a < v; ++a) {
    bool differs = false;
    for (int t = 0; t < m_ && !differs; ++t) {
      const TaskBelief& theirs = known(ids[a], t);
      differs = theirs.time > 0 && theirs.winner != mine[t].winner;
    }
    disagree += differs;
  }
  feature(o, Feature::kDisagreeShare) = v > 1 ? static_cast<double>(disagree) / (v - 1) : 0.0;

  int pairs = 0, changes = 0;
  for (const BidEntry& e : outgoing) {
    for (int a = 1; a < v; ++a) {
      const AcbbaDecision d =
          decide_acbba({self_, ids[a], {e.winner, e.bid, e.time}, known(ids[a], e.task)},
                       AcbbaRules::kTotalOrder);
      ++pairs;
      changes += d.action != Action::kLeave;
    }
  }
  feature(o, Feature::kVomChangeShare) = pairs > 0 ? static_cast<double>(changes) / pairs : 0.0;
  int changed = 0;
  for (int t = 0; t < m_; ++t) changed += !same_claim(mine[t], sent_[t]);
  if (set_ == FeatureSet::kV1)
    feature(o, Feature::kChangedEntriesShare) = m_ > 0 ? static_cast<double>(changed) / m_ : 0.0;
  fill_local(o, outgoing.size(), frame, fb, send);
  return o;
}

}  // namespace tacc::agent
