// What a policy gate does with the trainer's weights topic: it is offered every PolicyWeights
// sample it receives and keeps the newest valid one. A sample that does not parse, fails the
// policy checks (gate_policy.hpp) or is not newer than what it has is refused with the reason,
// and the policy it had stays. The agent swaps to current() only between episodes.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "agent/common/status.hpp"
#include "agent/gate/gate_policy.hpp"

namespace tacc::agent {

class PolicyFollower {
 public:
  // `initial` (may be null): the policy of --gate policy:FILE, version 0.
  explicit PolicyFollower(std::shared_ptr<const GatePolicy> initial = nullptr)
      : current_(std::move(initial)) {}

  // `serialized`: a tacc.idl.Policy. `version` must be above the current one.
  Status offer(const std::string& serialized, uint64_t version);

  std::shared_ptr<const GatePolicy> current() const { return current_; }
  uint64_t version() const { return version_; }

 private:
  std::shared_ptr<const GatePolicy> current_;
  uint64_t version_ = 0;
};

}  // namespace tacc::agent
