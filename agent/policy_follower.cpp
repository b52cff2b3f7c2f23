#include "agent/policy_follower.hpp"

namespace tacc::agent {

Status PolicyFollower::offer(const std::string& serialized, uint64_t version) {
  const std::string name = "policy weights version " + std::to_string(version);
  if (version <= version_)
    return Error{name + " refused: not newer than version " + std::to_string(version_)};
  idl::Policy p;
  if (!p.ParseFromString(serialized)) return Error{name + " refused: not a Policy message"};
  if (p.version() != version)
    return Error{name + " refused: the policy inside says version " + std::to_string(p.version())};
  auto g = GatePolicy::from_proto(p);
  if (!g) return Error{name + ": " + g.error().message};
  current_ = std::make_shared<const GatePolicy>(std::move(*g));
  version_ = version;
  return {};
}

}  // namespace tacc::agent
