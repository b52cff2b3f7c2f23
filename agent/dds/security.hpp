// DDS Security for a run: without it, anyone on a run's domain who knows its run id can stop the
// swarm, forge a node's deliveries or weights, or speak first for a node. With it (Fast DDS's
// builtin plugins: PKI-DH authentication, Access-Permissions, AES-GCM-GMAC), every participant
// of the run holds a certificate of the run's own CA, and signed permissions derived from the
// topic table of agent/dds/contract.hpp: only the channel (tacc_channel, or tacc_trainer's
// learner, which hosts it) writes the downlinks, the episode control and the policy weights; node
// j writes its uplinks, heartbeats and experience only in its own partition (node_partition(j)),
// which nobody else may publish in, and reads only its own downlink; every payload is encrypted,
// every submessage signed. A participant without a certificate of the run's CA is not matched at
// all.
//
// A run's security directory (launch/dds/make_run_security.sh makes the CA, the certificates and
// the signatures; write_security_documents() writes what it signs):
//   ca.cert.pem                          the run's CA (identity and permissions CA); its key is
//                                        deleted once everything is signed
//   governance.xml, governance.p7s       the domain's rules (every topic protected), signed
//   permissions_<identity>.xml / .p7s    what an identity may publish and subscribe, signed
//   <identity>.cert.pem, <identity>.key.pem
#pragma once

#include <chrono>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <filesystem>
#include <string>

#include "agent/common/status.hpp"

namespace tacc::agent {

// The identities of a run: the channel and one per node.
std::string channel_identity();       // "channel"
std::string node_identity(int node);  // "node_<node>"
// The subject of an identity's certificate, as the permissions name it (RFC 2253).
std::string identity_subject(const std::string& identity);  // "CN=tacc_<identity>"

// The governance document of `domain`: unauthenticated participants refused, discovery and
// liveliness encrypted, every topic with read and write access control, payloads encrypted and
// submessages signed.
std::string governance_xml(int domain);
// What `identity` may do on `domain` in a run of `nodes` nodes (topic_routes() of
// agent/dds/contract.hpp), valid from `not_before` to `not_after`; everything else denied.
std::string permissions_xml(const std::string& identity, int domain, int nodes,
                            std::chrono::system_clock::time_point not_before,
                            std::chrono::system_clock::time_point not_after);

// Writes governance.xml and permissions_<identity>.xml for the channel and every node into
// `dir` (which must exist), valid from an hour ago for `valid_days`. kUnavailable if a file cannot
// be written.
Status write_security_documents(const std::filesystem::path& dir, int domain, int nodes,
                                int valid_days = 7);

// Makes `dir` a run's security directory: the documents above, then the script
// (dds/make_run_security.sh in data_dir()) for the CA, the certificates and the signatures.
// kUnavailable with the script's output if it fails.
Status make_security_directory(const std::filesystem::path& dir, int domain, int nodes);

// The run's security directory given to a tool: its --security flag, else $TACC_DDS_SECURITY
// (how tacc_launch passes it on), else empty (no security).
std::string security_dir_from(const std::string& flag);

// A run's domain and id are not put on the command lines of the processes tacc_launch and
// tacc_trainer start (any local user reads those with ps): they are passed in the environment,
// $TACC_DDS_DOMAIN and $TACC_RUN_ID, which only the processes' owner (and root) can read in
// /proc/PID/environ. For a tool whose --domain (--run-id) was not given: the variable's value, if
// set. kInvalidArgument naming the variable for a value that is not a number in range.
Status run_from_environment(bool domain_given, int* domain, bool run_id_given, uint64_t* run_id);

// Turns on the three builtin plugins in `qos` for `identity` with the files of `dir`. kNotFound
// naming the first file that is missing.
Status apply_security(const std::string& dir, const std::string& identity,
                      eprosima::fastdds::dds::DomainParticipantQos& qos);

}  // namespace tacc::agent
