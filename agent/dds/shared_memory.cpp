#include "agent/dds/shared_memory.hpp"

#include <algorithm>
#include <cstdlib>
#include <fastdds/rtps/transport/TransportInterface.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <memory>

namespace tacc::agent {

namespace {

using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
using eprosima::fastdds::rtps::TransportDescriptorInterface;

bool is_shared_memory(const std::shared_ptr<TransportDescriptorInterface>& t) {
  return std::dynamic_pointer_cast<SharedMemTransportDescriptor>(t) != nullptr;
}

}  // namespace

Result<bool> shared_memory_wanted() {
  std::string transport = "shm";
  if (const char* env = std::getenv("TACC_DDS_TRANSPORT"); env && *env) transport = env;
  if (transport != "shm" && transport != "udp")
    return Error::invalid_argument("TACC_DDS_TRANSPORT: must be shm or udp, got '" + transport +
                                   "'");
  return transport == "shm";
}

bool has_shared_memory(const eprosima::fastdds::dds::DomainParticipantQos& qos) {
  const auto& ts = qos.transport().user_transports;
  return std::any_of(ts.begin(), ts.end(), is_shared_memory);
}

void drop_shared_memory(eprosima::fastdds::dds::DomainParticipantQos& qos) {
  auto& ts = qos.transport().user_transports;
  ts.erase(std::remove_if(ts.begin(), ts.end(), is_shared_memory), ts.end());
}

void add_shared_memory_locators(uint32_t port, eprosima::fastdds::dds::DomainParticipantQos& qos) {
  for (const auto& t : qos.transport().user_transports) {
    if (!is_shared_memory(t)) continue;
    // The transport object only makes the locator here (its segment is made by init(), which
    // is never called on it).
    std::unique_ptr<eprosima::fastdds::rtps::TransportInterface> transport(t->create_transport());
    if (!transport) continue;
    eprosima::fastrtps::rtps::LocatorList_t locators;
    if (!transport->getDefaultUnicastLocators(locators, port)) continue;
    for (const auto& l : locators) qos.wire_protocol().default_unicast_locator_list.push_back(l);
  }
}

}  // namespace tacc::agent
