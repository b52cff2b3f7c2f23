#include "agent/dds/contract.hpp"

namespace tacc::agent {

std::string downlink_topic(int node) { return "tacc_downlink_" + std::to_string(node); }

}  // namespace tacc::agent
