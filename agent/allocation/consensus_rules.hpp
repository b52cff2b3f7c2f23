// Consensus (deconfliction) rules of CBBA and ACBBA as data tables.
//
// Sources:
//  - CBBA: H.-L. Choi, L. Brunet, J. P. How, "Consensus-Based Decentralized Auctions for Robust
//    Task Allocation", IEEE T-RO 25(4), 2009, Table 1 (17 rows; default action "leave").
//  - ACBBA: L. B. Johnson, S. S. Ponda, H.-L. Choi, J. P. How, "Improving the Efficiency of a
//    Decentralized Tasking Algorithm for UAV Teams with Asynchronous Communications", AIAA GNC
//    2010, and "Asynchronous Decentralized Task Allocation for Dynamic Environments", AIAA
//    Infotech@Aerospace 2011, Table 1 (32 rows; default "leave & rebroadcast").
// The paper PDFs' table pages were not available to us; the rows were rebuilt from the papers'
// action definitions and cross-checked row by row against several public implementations
// (MIT ACL's CBBA Matlab reference; flavioesposito/vinea, seakers/dmas, kasperg3/trajallocpy for
// ACBBA). Row numbers below are the papers' reading order.
//
// Notation: i = receiver, k = sender, j = the task, m and n = two other agents.
// Everything here is pure: no state, no I/O.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "agent/allocation/bid.hpp"

namespace tacc::agent {

inline constexpr int kNoAgent = -1;
using Tick = uint32_t;  // ACBBA timestamp, in steps (see allocation_agent.hpp); 0 = never

// What one agent believes about one task.
struct TaskBelief {
  int winner = kNoAgent;  // z
  Bid bid = 0.0f;         // y; 0 iff winner == kNoAgent
  Tick time = 0;          // t (ACBBA only): when the winning bid was made or last confirmed
};

// (bid, winner) pairs are ordered by bid, then by the lower agent id: the can-win test's order.
bool beats(Bid bid_a, int agent_a, Bid bid_b, int agent_b);

// Who an agent believes wins j, relative to the sender k and receiver i of a message.
enum class Who : uint8_t {
  kSender,    // k
  kReceiver,  // i
  kOther,     // m: neither i nor k (in the receiver's column: the same m the sender names,
              //    or any third agent when the sender names k, i or nobody)
  kFourth,    // n: receiver's column only, a third agent different from the sender's m
  kNone,      // nobody
};
struct Relation {
  Who sender_view;    // z_kj
  Who receiver_view;  // z_ij
};
Relation classify(int z_kj, int z_ij, int sender, int receiver);

enum class Action : uint8_t {
  kLeave,       // keep z_ij, y_ij (and t_ij)
  kUpdate,      // z_ij, y_ij (, t_ij) <- sender's
  kReset,       // z_ij <- none, y_ij <- 0 (ACBBA: t_ij <- now)
  kUpdateTime,  // ACBBA: i is the winner and defends its bid: t_ij <- now
};
std::string_view to_string(Action a);

// ---------------------------------------------------------------------------------- CBBA ---
// Comparisons of the per-agent timestamp vectors s: "m newer" is s_km > s_im, where m is the
// third agent named in the row (z_kj if the sender names a third agent, else z_ij).
enum class CbbaBid : uint8_t { kAny, kSenderBeats };
enum class CbbaTime : uint8_t { kAny, kSenderNewer, kReceiverNewer };

struct CbbaRule {
  int row;  // Table 1 row (1-17); rows with "or" or "otherwise" take two entries
  Relation relation;
  CbbaBid bid;
  CbbaTime m_time;
  CbbaTime n_time;  // only row 12
  Action action;
};

std::span<const CbbaRule> cbba_table();

struct CbbaDecision {
  Action action = Action::kLeave;
  int row = 0;  // 0: no row matched, the default (leave)
};

// The sender's and receiver's timestamp vectors are indexed by agent id.
struct CbbaView {
  int sender;
  int receiver;
  int z_kj;
  Bid y_kj;
  int z_ij;
  Bid y_ij;
  std::span<const double> s_k;
  std::span<const double> s_i;
};
CbbaDecision decide_cbba(const CbbaView& v);

// --------------------------------------------------------------------------------- ACBBA ---
enum class AcbbaBid : uint8_t {
  kAny,
  kHigher,              // y_kj > y_ij
  kEqual,               // y_kj == y_ij
  kEqualSenderLowerId,  // y_kj == y_ij and z_kj < z_ij
  kLower,               // y_kj < y_ij
};
enum class AcbbaTime : uint8_t {
  kAny,
  kNewer,     // t_kj > t_ij
  kSame,      // |t_kj - t_ij| <= epsilon
  kOlder,     // t_kj < t_ij
  kNotOlder,  // t_kj >= t_ij
  kNotNewer,  // t_kj <= t_ij
};
enum class Rebroadcast : uint8_t {
  kNone,
  kOwn,       // the receiver's own (z_ij, y_ij, t_ij)
  kSender,    // the sender's information (after an update it is also the receiver's)
  kEmptyNow,  // "rebroadcast*": an empty bid stamped with the current time
};
std::string_view to_string(Rebroadcast r);

struct AcbbaRule {
  int row;  // Table 1 row (1-32)
  Relation relation;
  AcbbaBid bid;
  AcbbaTime time;
  Action action;
  Rebroadcast rebroadcast;
};

std::span<const AcbbaRule> acbba_table();

// The ACBBA table version, a setting of every agent.
enum class AcbbaRules : uint8_t {
  // Bid comparisons use the total order of beats(): equal bids go to the lower agent id in every
  // row, as rows 2 and 18 of the paper already do, and as the can-win test does. Rows whose
  // condition is "bids equal" between two different winners (9, and ties in 24-27) then never
  // apply; in the paper's version such ties fall to row 9 or the default (leave & rebroadcast),
  // leaving two agents that disagree on equal bids to wait for other traffic to settle it.
  kTotalOrder,
  // The table exactly as published: numeric bid comparisons, ties broken only in rows 2 and 18.
  kPaper,
};

struct AcbbaDecision {
  Action action = Action::kLeave;
  Rebroadcast rebroadcast = Rebroadcast::kOwn;
  int row = 0;  // 0: no row matched, the default (leave & rebroadcast own)
};

struct AcbbaView {
  int sender;
  int receiver;
  TaskBelief k;  // sender's entry for j
  TaskBelief i;  // receiver's entry for j
};
AcbbaDecision decide_acbba(const AcbbaView& v, AcbbaRules version, Tick epsilon = 0);
// The same decision by a plain scan of the whole table (no index, no shortcut): the reference
// the fast path is tested against.
AcbbaDecision decide_acbba_by_scan(const AcbbaView& v, AcbbaRules version, Tick epsilon = 0);

}  // namespace tacc::agent
