// One UAV's allocation brain: its beliefs about every task, its bundle and path, and the CBBA or
// ACBBA protocol that merges what it hears. No I/O and no clock of its own: the caller (the
// in-process runner, a virtual node, or the DDS-bound tacc_agent) passes the step number.
//
// Per step the caller does, in this order: receive() each delivered message, compute(), then
// outgoing(). Thread-compatible.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "agent/allocation/bid_message.hpp"
#include "agent/allocation/bundle.hpp"
#include "agent/allocation/scoring.hpp"
#include "agent/scenario/scenario.hpp"

namespace tacc::agent {

struct AllocationOptions {
  Protocol protocol = Protocol::kAcbba;
  AcbbaRules acbba_rules = AcbbaRules::kTotalOrder;
  // ACBBA: after this many steps without sending, resend every entry the agent knows (a
  // staleness refresh that repairs losses nothing else would repair). 0 = never.
  int refresh_period_steps = 0;
};

class AllocationAgent {
 public:
  AllocationAgent(const Scenario& scenario, int id, const AllocationOptions& options);

  int id() const { return id_; }
  Protocol protocol() const { return options_.protocol; }
  // Merges one message (the consensus rules, entry by entry). Messages from itself are ignored.
  // A message of the other protocol, or one whose ids do not fit this swarm, is refused whole
  // (nothing of it is applied) with the reason.
  Status receive(const BidMessage& message, int step);
  // receive() of a message that decode() accepted with this swarm's DecodeLimits
  // (agent/allocation/bid_message.hpp): decode() has checked its ids (sender, tasks, winners,
  // CBBA's timestamp count), so only the protocol is checked again.
  Status receive_decoded(const BidMessage& message, int step);
  // receive_decoded() of a message whose encoding is `bytes` (what decode() accepted). An ACBBA
  // message that carries exactly what this agent knows (the entries of a full resend of its own
  // state, byte for byte) changes nothing, so it is recognised by one comparison of its bytes and
  // skipped; any other is merged entry by entry. The same result as receive_decoded().
  Status receive_encoded(const BidMessage& message, std::span<const uint8_t> bytes, int step);
  // Releases outbid tasks and grows the bundle to capacity.
  void compute(int step);
  // What the agent would transmit now: CBBA always sends its full state; ACBBA sends the entries
  // its rules marked for rebroadcast and its own new bids and releases, or nothing. Marks the
  // pending entries as sent.
  // With `everything`, the message carries every entry the agent knows (whatever is pending).
  std::optional<BidMessage> outgoing(int step, bool everything = false);
  // The same into *out (its storage reused): whether there is a message.
  bool outgoing(int step, bool everything, BidMessage* out);
  // ACBBA: whether outgoing() would send something at `step`.
  bool wants_to_send(int step) const;
  // The entries outgoing() would send at `step`, without marking anything sent.
  std::vector<BidEntry> pending_entries(int step) const;
  // The same into *out (cleared first), reusing its storage.
  void pending_entries(int step, std::vector<BidEntry>* out) const;

  const Bundle& bundle() const { return bundle_; }
  const std::vector<TaskBelief>& beliefs() const { return beliefs_; }
  // Number of belief or bundle changes so far (a cheap "did anything change" probe).
  uint64_t revision() const { return revision_; }

 private:
  // An ACBBA timestamp: the step number. Claims made in the same step are concurrent and compare
  // as "same time" (the paper's |t_kj - t_ij| < epsilon); an agent sends at most one version of
  // an entry per step, so equal stamps from one agent always carry the same information.
  Tick stamp(int step);
  // What a message would carry, into *out (cleared first).
  void select_entries(bool everything, std::vector<BidEntry>* out) const;
  void merge(const BidMessage& m, int step);  // the checks done
  void receive_acbba(const BidMessage& m, int step);
  void receive_cbba(const BidMessage& m, int step);

  int id_;
  AllocationOptions options_;
  Scorer scorer_;
  int num_agents_;
  std::vector<TaskBelief> beliefs_;
  Bundle bundle_;
  std::vector<double> s_;      // CBBA: time of latest information from each agent (steps)
  std::vector<bool> pending_;  // ACBBA: entries to send
  int num_pending_ = 0;
  int last_send_step_ = 0;
  uint64_t revision_ = 0;
  // Counts every write to beliefs_ (revision_ does not count timestamp-only ones); known_bytes_
  // is the encoding of a full resend of beliefs_ at known_version_ (receive_encoded's test).
  uint64_t beliefs_version_ = 0;
  uint64_t known_version_ = ~uint64_t{0};
  std::vector<uint8_t> known_bytes_;
  BidMessage known_message_;  // scratch for known_bytes_
  uint64_t computed_revision_ = 0;
  bool computed_ = false;
};

}  // namespace tacc::agent
