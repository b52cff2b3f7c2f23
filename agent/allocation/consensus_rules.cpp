#include "agent/allocation/consensus_rules.hpp"

#include <array>

namespace tacc::agent {

bool beats(Bid bid_a, int agent_a, Bid bid_b, int agent_b) {
  if (bid_a != bid_b) return bid_a > bid_b;
  if (agent_a == kNoAgent) return false;
  if (agent_b == kNoAgent) return true;
  return agent_a < agent_b;
}

Relation classify(int z_kj, int z_ij, int sender, int receiver) {
  auto who = [&](int z) {
    if (z == kNoAgent) return Who::kNone;
    if (z == sender) return Who::kSender;
    if (z == receiver) return Who::kReceiver;
    return Who::kOther;
  };
  Relation r{who(z_kj), who(z_ij)};
  if (r.sender_view == Who::kOther && r.receiver_view == Who::kOther && z_kj != z_ij)
    r.receiver_view = Who::kFourth;
  return r;
}

std::string_view to_string(Action a) {
  switch (a) {
    case Action::kLeave: return "leave";
    case Action::kUpdate: return "update";
    case Action::kReset: return "reset";
    case Action::kUpdateTime: return "update-time";
  }
  return "?";
}

std::string_view to_string(Rebroadcast r) {
  switch (r) {
    case Rebroadcast::kNone: return "no-rebroadcast";
    case Rebroadcast::kOwn: return "rebroadcast-own";
    case Rebroadcast::kSender: return "rebroadcast-sender";
    case Rebroadcast::kEmptyNow: return "rebroadcast-empty-now";
  }
  return "?";
}

namespace {

constexpr Who K = Who::kSender, I = Who::kReceiver, M = Who::kOther, N = Who::kFourth,
              NONE = Who::kNone;

// ------------------------------------------------------------------------ CBBA Table 1 ---
constexpr auto kCbbaTable = [] {
  using B = CbbaBid;
  using T = CbbaTime;
  return std::array<CbbaRule, 21>{{
      {1, {K, I}, B::kSenderBeats, T::kAny, T::kAny, Action::kUpdate},
      {2, {K, K}, B::kAny, T::kAny, T::kAny, Action::kUpdate},
      {3, {K, M}, B::kAny, T::kSenderNewer, T::kAny, Action::kUpdate},  // s_km > s_im, or
      {3, {K, M}, B::kSenderBeats, T::kAny, T::kAny, Action::kUpdate},  // y_kj > y_ij
      {4, {K, NONE}, B::kAny, T::kAny, T::kAny, Action::kUpdate},
      {5, {I, I}, B::kAny, T::kAny, T::kAny, Action::kLeave},
      {6, {I, K}, B::kAny, T::kAny, T::kAny, Action::kReset},
      {7, {I, M}, B::kAny, T::kSenderNewer, T::kAny, Action::kReset},
      {8, {I, NONE}, B::kAny, T::kAny, T::kAny, Action::kLeave},
      {9, {M, I}, B::kSenderBeats, T::kSenderNewer, T::kAny, Action::kUpdate},
      {10, {M, K}, B::kAny, T::kSenderNewer, T::kAny, Action::kUpdate},  // s_km > s_im,
      {10, {M, K}, B::kAny, T::kAny, T::kAny, Action::kReset},           // otherwise reset
      {11, {M, M}, B::kAny, T::kSenderNewer, T::kAny, Action::kUpdate},
      {12, {M, N}, B::kAny, T::kSenderNewer, T::kSenderNewer, Action::kUpdate},
      {12, {M, N}, B::kSenderBeats, T::kSenderNewer, T::kAny, Action::kUpdate},
      {12, {M, N}, B::kAny, T::kReceiverNewer, T::kSenderNewer, Action::kReset},
      {13, {M, NONE}, B::kAny, T::kSenderNewer, T::kAny, Action::kUpdate},
      {14, {NONE, I}, B::kAny, T::kAny, T::kAny, Action::kLeave},
      {15, {NONE, K}, B::kAny, T::kAny, T::kAny, Action::kUpdate},
      {16, {NONE, M}, B::kAny, T::kSenderNewer, T::kAny, Action::kUpdate},
      {17, {NONE, NONE}, B::kAny, T::kAny, T::kAny, Action::kLeave},
  }};
}();

bool cbba_time(CbbaTime c, int agent, std::span<const double> s_k, std::span<const double> s_i) {
  switch (c) {
    case CbbaTime::kAny: return true;
    case CbbaTime::kSenderNewer: return s_k[agent] > s_i[agent];
    case CbbaTime::kReceiverNewer: return s_i[agent] > s_k[agent];
  }
  return false;
}

// ------------------------------------------------------------------------ ACBBA Table 1 ---
constexpr auto kAcbbaTable = [] {
  using B = AcbbaBid;
  using T = AcbbaTime;
  using A = Action;
  using R = Rebroadcast;
  return std::array<AcbbaRule, 32>{{
      {1, {K, I}, B::kHigher, T::kAny, A::kUpdate, R::kSender},
      {2, {K, I}, B::kEqualSenderLowerId, T::kAny, A::kUpdate, R::kSender},
      {3, {K, I}, B::kLower, T::kAny, A::kUpdateTime, R::kOwn},
      {4, {K, K}, B::kAny, T::kNewer, A::kUpdate, R::kSender},
      {5, {K, K}, B::kAny, T::kSame, A::kLeave, R::kNone},
      {6, {K, K}, B::kAny, T::kOlder, A::kLeave, R::kNone},
      {7, {K, M}, B::kHigher, T::kNotOlder, A::kUpdate, R::kSender},
      {8, {K, M}, B::kLower, T::kNotNewer, A::kLeave, R::kOwn},
      {9, {K, M}, B::kEqual, T::kAny, A::kLeave, R::kOwn},
      {10, {K, M}, B::kLower, T::kNewer, A::kUpdate, R::kSender},
      {11, {K, M}, B::kHigher, T::kOlder, A::kUpdate, R::kSender},
      {12, {K, NONE}, B::kAny, T::kAny, A::kUpdate, R::kSender},
      {13, {I, I}, B::kAny, T::kSame, A::kLeave, R::kNone},
      {14, {I, K}, B::kAny, T::kAny, A::kReset, R::kEmptyNow},
      {15, {I, M}, B::kAny, T::kAny, A::kLeave, R::kOwn},
      {16, {I, NONE}, B::kAny, T::kAny, A::kLeave, R::kEmptyNow},
      {17, {M, I}, B::kHigher, T::kAny, A::kUpdate, R::kSender},
      {18, {M, I}, B::kEqualSenderLowerId, T::kAny, A::kUpdate, R::kSender},
      {19, {M, I}, B::kLower, T::kAny, A::kUpdateTime, R::kOwn},
      {20, {M, K}, B::kAny, T::kAny, A::kUpdate, R::kSender},
      {21, {M, M}, B::kAny, T::kNewer, A::kUpdate, R::kSender},
      {22, {M, M}, B::kAny, T::kSame, A::kLeave, R::kNone},
      {23, {M, M}, B::kAny, T::kOlder, A::kLeave, R::kOwn},
      {24, {M, N}, B::kHigher, T::kNotOlder, A::kUpdate, R::kSender},
      {25, {M, N}, B::kLower, T::kNotNewer, A::kLeave, R::kOwn},
      {26, {M, N}, B::kLower, T::kNewer, A::kUpdate, R::kSender},
      {27, {M, N}, B::kHigher, T::kOlder, A::kLeave, R::kOwn},
      {28, {M, NONE}, B::kAny, T::kAny, A::kUpdate, R::kSender},
      {29, {NONE, I}, B::kAny, T::kAny, A::kLeave, R::kOwn},
      {30, {NONE, K}, B::kAny, T::kAny, A::kUpdate, R::kSender},
      {31, {NONE, M}, B::kAny, T::kNewer, A::kUpdate, R::kSender},
      {32, {NONE, NONE}, B::kAny, T::kAny, A::kLeave, R::kNone},
  }};
}();

bool acbba_bid(AcbbaBid c, const AcbbaView& v, AcbbaRules version) {
  const Bid yk = v.k.bid, yi = v.i.bid;
  if (version == AcbbaRules::kTotalOrder) {
    // Strict order; two different winners are never "equal".
    const bool higher = beats(yk, v.k.winner, yi, v.i.winner);
    const bool equal = yk == yi && v.k.winner == v.i.winner;
    switch (c) {
      case AcbbaBid::kAny: return true;
      case AcbbaBid::kHigher: return higher;
      case AcbbaBid::kEqual: return equal;
      case AcbbaBid::kEqualSenderLowerId: return false;  // folded into kHigher
      case AcbbaBid::kLower: return !higher && !equal;
    }
    return false;
  }
  switch (c) {
    case AcbbaBid::kAny: return true;
    case AcbbaBid::kHigher: return yk > yi;
    case AcbbaBid::kEqual: return yk == yi;
    case AcbbaBid::kEqualSenderLowerId: return yk == yi && v.k.winner < v.i.winner;
    case AcbbaBid::kLower: return yk < yi;
  }
  return false;
}

bool acbba_time(AcbbaTime c, Tick tk, Tick ti, Tick eps) {
  const int64_t d = static_cast<int64_t>(tk) - static_cast<int64_t>(ti);
  const bool same = (d < 0 ? -d : d) <= static_cast<int64_t>(eps);
  switch (c) {
    case AcbbaTime::kAny: return true;
    case AcbbaTime::kNewer: return !same && d > 0;
    case AcbbaTime::kSame: return same;
    case AcbbaTime::kOlder: return !same && d < 0;
    case AcbbaTime::kNotOlder: return same || d > 0;
    case AcbbaTime::kNotNewer: return same || d < 0;
  }
  return false;
}

bool same_relation(Relation a, Relation b) {
  return a.sender_view == b.sender_view && a.receiver_view == b.receiver_view;
}

}  // namespace

std::span<const CbbaRule> cbba_table() { return kCbbaTable; }

AcbbaDecision decide_acbba_by_scan(const AcbbaView& v, AcbbaRules version, Tick epsilon) {
  const Relation rel = classify(v.k.winner, v.i.winner, v.sender, v.receiver);
  for (const AcbbaRule& r : kAcbbaTable) {
    if (!same_relation(r.relation, rel)) continue;
    if (!acbba_bid(r.bid, v, version)) continue;
    if (!acbba_time(r.time, v.k.time, v.i.time, epsilon)) continue;
    return {r.action, r.rebroadcast, r.row};
  }
  return {Action::kLeave, Rebroadcast::kOwn, 0};
}
std::span<const AcbbaRule> acbba_table() { return kAcbbaTable; }

CbbaDecision decide_cbba(const CbbaView& v) {
  const Relation rel = classify(v.z_kj, v.z_ij, v.sender, v.receiver);
  // m: the third agent the row talks about; n: the receiver's different third agent (row 12).
  const int m = rel.sender_view == Who::kOther ? v.z_kj : v.z_ij;
  const int n = v.z_ij;
  for (const CbbaRule& r : kCbbaTable) {
    if (!same_relation(r.relation, rel)) continue;
    if (r.bid == CbbaBid::kSenderBeats && !beats(v.y_kj, v.z_kj, v.y_ij, v.z_ij)) continue;
    if (r.m_time != CbbaTime::kAny && !cbba_time(r.m_time, m, v.s_k, v.s_i)) continue;
    if (r.n_time != CbbaTime::kAny && !cbba_time(r.n_time, n, v.s_k, v.s_i)) continue;
    return {r.action, r.row};
  }
  return {Action::kLeave, 0};
}

// Rows of one relation are contiguous in the table: [first, last) per (sender view, receiver
// view), so a decision scans only its relation's rows.
struct RowRange {
  uint8_t first = 0, last = 0;
};
constexpr int kWho = 5;
constexpr auto kAcbbaIndex = [] {
  std::array<RowRange, kWho * kWho> idx{};
  for (size_t r = 0; r < kAcbbaTable.size(); ++r) {
    auto& e = idx[static_cast<int>(kAcbbaTable[r].relation.sender_view) * kWho +
                  static_cast<int>(kAcbbaTable[r].relation.receiver_view)];
    if (e.last == 0) e.first = static_cast<uint8_t>(r);
    e.last = static_cast<uint8_t>(r + 1);
  }
  return idx;
}();

AcbbaDecision decide_acbba(const AcbbaView& v, AcbbaRules version, Tick epsilon) {
  // Identical information (same winner, bid and time) is rows 5, 13, 22 or 32 whatever the
  // relation: leave, nothing to rebroadcast. The common case of refresh traffic.
  if (v.k.winner == v.i.winner && v.k.bid == v.i.bid && v.k.time == v.i.time) {
    const Relation rel = classify(v.k.winner, v.i.winner, v.sender, v.receiver);
    const int row = rel.sender_view == Who::kSender     ? 5
                    : rel.sender_view == Who::kReceiver ? 13
                    : rel.sender_view == Who::kOther    ? 22
                                                        : 32;
    return {Action::kLeave, Rebroadcast::kNone, row};
  }
  const Relation rel = classify(v.k.winner, v.i.winner, v.sender, v.receiver);
  const RowRange range =
      kAcbbaIndex[static_cast<int>(rel.sender_view) * kWho + static_cast<int>(rel.receiver_view)];
  for (int i = range.first; i < range.last; ++i) {
    const AcbbaRule& r = kAcbbaTable[i];
    if (!acbba_bid(r.bid, v, version)) continue;
    if (!acbba_time(r.time, v.k.time, v.i.time, epsilon)) continue;
    return {r.action, r.rebroadcast, r.row};
  }
  return {Action::kLeave, Rebroadcast::kOwn, 0};
}

}  // namespace tacc::agent
