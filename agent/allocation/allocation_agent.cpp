#include "agent/allocation/allocation_agent.hpp"

#include <algorithm>
#include <cstring>

namespace tacc::agent {

AllocationAgent::AllocationAgent(const Scenario& scenario, int id, const AllocationOptions& options)
    : id_(id),
      options_(options),
      scorer_(scenario, id),
      num_agents_(scenario.num_agents()),
      beliefs_(scenario.num_tasks()),
      s_(scenario.num_agents(), 0.0),
      pending_(scenario.num_tasks(), false) {}

Tick AllocationAgent::stamp(int step) { return static_cast<Tick>(step); }

Status AllocationAgent::receive(const BidMessage& m, int step) {
  if (m.protocol != options_.protocol) return Error::corruption("message of the other protocol");
  if (m.sender < 0 || m.sender >= num_agents_) return Error::corruption("sender out of range");
  if (m.protocol == Protocol::kCbba && static_cast<int>(m.timestamps.size()) != num_agents_)
    return Error::corruption("timestamp vector does not match the swarm size");
  const int num_tasks = static_cast<int>(beliefs_.size());
  for (const BidEntry& e : m.entries)
    if (e.task < 0 || e.task >= num_tasks || e.winner < kNoAgent || e.winner >= num_agents_)
      return Error::corruption("entry ids out of range");
  merge(m, step);
  return {};
}

Status AllocationAgent::receive_decoded(const BidMessage& m, int step) {
  if (m.protocol != options_.protocol) return Error::corruption("message of the other protocol");
  merge(m, step);
  return {};
}

Status AllocationAgent::receive_encoded(const BidMessage& m, std::span<const uint8_t> bytes,
                                        int step) {
  if (m.protocol == Protocol::kAcbba && options_.protocol == Protocol::kAcbba && m.sender != id_) {
    if (known_version_ != beliefs_version_) {
      // Rebuilding the resend costs about one merge: first a look at a few of the message's
      // entries, and a message that already differs there is merged without it.
      const size_t n = m.entries.size();
      for (size_t i : {size_t{0}, size_t{1}, n / 2, n - 2, n - 1}) {
        if (i >= n) continue;
        const BidEntry& e = m.entries[i];
        const TaskBelief& mine = beliefs_[e.task];
        if (!same_belief(mine, e)) return receive_decoded(m, step);
      }
      known_message_.protocol = Protocol::kAcbba;
      known_message_.sender = id_;
      select_entries(true, &known_message_.entries);
      encode(known_message_, &known_bytes_);
      known_version_ = beliefs_version_;
    }
    // Past the magic, kind and sender: the entry count and every entry, in task order. Equal
    // bytes are equal (task, winner, bid, time) for every entry: each one is the identical
    // information receive_acbba leaves alone.
    constexpr size_t kFrom = 4;
    if (bytes.size() == known_bytes_.size() && bytes.size() > kFrom &&
        std::memcmp(bytes.data() + kFrom, known_bytes_.data() + kFrom, bytes.size() - kFrom) == 0)
      return {};
  }
  return receive_decoded(m, step);
}

void AllocationAgent::merge(const BidMessage& m, int step) {
  if (m.sender == id_) return;
  if (m.protocol == Protocol::kAcbba)
    receive_acbba(m, step);
  else
    receive_cbba(m, step);
}

void AllocationAgent::receive_acbba(const BidMessage& m, int step) {
  for (const BidEntry& e : m.entries) {
    TaskBelief& mine = beliefs_[e.task];
    // Identical information: rows 5, 13, 22 or 32 (decide_acbba), leave and nothing to
    // rebroadcast, so nothing changes. Most of a staleness refresh.
    if (same_belief(mine, e)) continue;
    const TaskBelief theirs{e.winner, e.bid, e.time};
    const AcbbaDecision d = decide_acbba({m.sender, id_, theirs, mine}, options_.acbba_rules);
    switch (d.action) {
      case Action::kUpdate:
        mine = theirs;
        ++revision_;
        ++beliefs_version_;
        break;
      case Action::kReset:
        mine = {kNoAgent, 0.0f, stamp(step)};
        ++revision_;
        ++beliefs_version_;
        break;
      case Action::kUpdateTime:
        mine.time = stamp(step);
        ++beliefs_version_;
        break;
      case Action::kLeave:
        // "rebroadcast*" of an empty entry: the empty bid goes out stamped now.
        if (d.rebroadcast == Rebroadcast::kEmptyNow && mine.winner == kNoAgent) {
          mine.time = stamp(step);
          ++beliefs_version_;
        }
        break;
    }
    if (d.rebroadcast != Rebroadcast::kNone && !pending_[e.task]) {
      pending_[e.task] = true;
      ++num_pending_;
    }
  }
}

void AllocationAgent::receive_cbba(const BidMessage& m, int step) {
  ++beliefs_version_;
  for (const BidEntry& e : m.entries) {
    TaskBelief& mine = beliefs_[e.task];
    const CbbaDecision d =
        decide_cbba({m.sender, id_, e.winner, e.bid, mine.winner, mine.bid, m.timestamps, s_});
    if (d.action == Action::kUpdate) {
      if (mine.winner != e.winner || mine.bid != e.bid) ++revision_;
      mine.winner = e.winner;
      mine.bid = e.bid;
    } else if (d.action == Action::kReset) {
      if (mine.winner != kNoAgent) ++revision_;
      mine = {};
    }
  }
  for (int a = 0; a < num_agents_; ++a) s_[a] = std::max<double>(s_[a], m.timestamps[a]);
  s_[m.sender] = step;
}

void AllocationAgent::compute(int step) {
  // Release and growth depend only on the winners and bids believed and on the bundle: if none
  // changed since the last computation, it would change nothing.
  if (computed_ && revision_ == computed_revision_) return;
  auto mark = [&](int task) {
    ++revision_;
    ++beliefs_version_;
    if (options_.protocol == Protocol::kAcbba) {
      beliefs_[task].time = stamp(step);
      if (!pending_[task]) {
        pending_[task] = true;
        ++num_pending_;
      }
    }
  };
  release_outbid(id_, bundle_, beliefs_, mark);
  build_bundle(scorer_, bundle_, beliefs_, mark);
  computed_ = true;
  computed_revision_ = revision_;
}

bool AllocationAgent::wants_to_send(int step) const {
  if (options_.protocol == Protocol::kCbba) return true;
  if (num_pending_ > 0) return true;
  return options_.refresh_period_steps > 0 &&
         step - last_send_step_ >= options_.refresh_period_steps;
}

void AllocationAgent::select_entries(bool everything, std::vector<BidEntry>* out) const {
  // CBBA: the full state. ACBBA: the pending entries, or everything known for a refresh.
  const bool cbba = options_.protocol == Protocol::kCbba;
  const bool all = cbba || everything || num_pending_ == 0;
  out->clear();
  for (int t = 0; t < static_cast<int>(beliefs_.size()); ++t) {
    const bool send = all ? (cbba || beliefs_[t].time > 0) : static_cast<bool>(pending_[t]);
    if (send) out->push_back({t, beliefs_[t].winner, beliefs_[t].bid, beliefs_[t].time});
  }
}

std::vector<BidEntry> AllocationAgent::pending_entries(int step) const {
  std::vector<BidEntry> out;
  pending_entries(step, &out);
  return out;
}

void AllocationAgent::pending_entries(int step, std::vector<BidEntry>* out) const {
  if (!wants_to_send(step)) {
    out->clear();
    return;
  }
  select_entries(false, out);
}

std::optional<BidMessage> AllocationAgent::outgoing(int step, bool everything) {
  BidMessage m;
  if (!outgoing(step, everything, &m)) return std::nullopt;
  return m;
}

bool AllocationAgent::outgoing(int step, bool everything, BidMessage* out) {
  if (!everything && !wants_to_send(step)) return false;
  BidMessage& m = *out;
  m.protocol = options_.protocol;
  m.sender = id_;
  select_entries(everything, &m.entries);
  if (options_.protocol == Protocol::kCbba) {
    s_[id_] = step;
    m.timestamps.assign(s_.begin(), s_.end());
  } else {
    m.timestamps.clear();
    std::fill(pending_.begin(), pending_.end(), false);
    num_pending_ = 0;
    if (m.entries.empty()) return false;
  }
  last_send_step_ = step;
  return true;
}

}  // namespace tacc::agent
