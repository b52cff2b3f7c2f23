// Fast DDS's shared-memory transport for the processes of one machine (TACC_DDS_TRANSPORT=shm, the
// default). The shipped participant profile (launch/dds/tacc_profiles.xml) lists it next to UDPv4
// on 127.0.0.1: discovery goes over UDP loopback (the run's star, agent/dds/discovery.hpp) and the
// samples of the topics through shared memory, between the processes of this machine. With
// TACC_DDS_TRANSPORT=udp, and always for multi-host runs (the star on the swarm network's
// addresses), it is dropped and everything goes over UDP loopback. Measured on this 2-core
// machine (README, What was measured): 1.05-1.16x the frames/s of UDP at 30 processes when it was
// quiet, no difference under load; with Fast DDS's own port settings 200 agent processes lost
// nodes in 4 of 14 launches under load (0 of 7 over UDP), with the profile's 0 of 7. With DDS Security it stays: the plugins
// encrypt the RTPS payloads whatever the transport (measured: a run's id, in every uplink,
// appeared 23 times in copies of the /dev/shm segments of an unsecured 10-agent run, 0 times in a
// secured one; the secured integration tests pass with it). Files it keeps in /dev/shm:
// launch/process/dds_shm.hpp.
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <string>

#include "agent/common/status.hpp"

namespace tacc::agent {

// $TACC_DDS_TRANSPORT: "shm" (the default: shared memory where the profile lists it) or "udp"
// (shared memory dropped). kInvalidArgument otherwise.
Result<bool> shared_memory_wanted();

// Whether `qos` lists a shared-memory transport.
bool has_shared_memory(const eprosima::fastdds::dds::DomainParticipantQos& qos);

// Removes every shared-memory transport from `qos` (its UDP ones stay).
void drop_shared_memory(eprosima::fastdds::dds::DomainParticipantQos& qos);

// Adds to `qos`'s default unicast locators (the user data's listening locators) a
// shared-memory one at `port` for each shared-memory transport `qos` lists, as Fast DDS makes
// them (with this host's id). With explicit locators Fast DDS adds no default one of its own;
// `port` is the participant's kernel-picked UDP data port, so no two live participants of this
// machine ask for the same shared-memory port (Fast DDS's own numbering would probe from
// 7411 + 250 * domain upwards in every process, as for UDP).
void add_shared_memory_locators(uint32_t port, eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace tacc::agent
