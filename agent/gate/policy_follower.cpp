#include "agent/gate/policy_follower.hpp"

namespace tacc::agent {

Status PolicyFollower::offer(const std::string& serialized, uint64_t version) {
  const std::string name = "policy weights version " + std::to_string(version);
  if (version <= version_)
    return Error::invalid_argument(name + " refused: not newer than version " +
                                   std::to_string(version_));
  idl::Policy p;
  if (!p.ParseFromString(serialized))
    return Error::corruption(name + " refused: not a Policy message");
  if (p.version() != version)
    return Error::corruption(name + " refused: the policy inside says version " +
                             std::to_string(p.version()));
  auto g = GatePolicy::from_proto(p);
  if (!g) return g.error().with_context(name);
  current_ = std::make_shared<const GatePolicy>(std::move(*g));
  version_ = version;
  return {};
}

}  // namespace tacc::agent
