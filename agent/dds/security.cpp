#include "agent/dds/security.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <vector>

#include "agent/common/paths.hpp"
#include "agent/dds/contract.hpp"

extern char** environ;

namespace tacc::agent {

namespace fs = std::filesystem;

std::string channel_identity() { return "channel"; }
std::string node_identity(int node) { return "node_" + std::to_string(node); }
std::string identity_subject(const std::string& identity) { return "CN=tacc_" + identity; }

namespace {

std::string utc(std::chrono::system_clock::time_point t) {
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

constexpr const char* kHeader =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\">\n";

// One allow rule: publish or subscribe `topics` in `partitions` (none: the default partition).
// One rule per group, so that a topic's partitions are exactly the group's (Fast DDS takes the
// first rule naming a topic and checks the partitions of all that rule's criteria).
void allow_rule(std::ostringstream& out, int domain, const char* what,
                const std::vector<std::string>& topics,
                const std::vector<std::string>& partitions) {
  if (topics.empty()) return;
  out << "      <allow_rule>\n        <domains><id>" << domain << "</id></domains>\n        <"
      << what << ">\n          <topics>";
  for (const auto& t : topics) out << "<topic>" << t << "</topic>";
  out << "</topics>\n";
  if (!partitions.empty()) {
    out << "          <partitions>";
    for (const auto& p : partitions) out << "<partition>" << p << "</partition>";
    out << "</partitions>\n";
  }
  out << "        </" << what << ">\n      </allow_rule>\n";
}

Status write_file(const fs::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
  f.close();
  if (!f) return Error::unavailable("cannot write " + path.string());
  return {};
}

}  // namespace

std::string governance_xml(int domain) {
  std::ostringstream out;
  out << kHeader << "  <domain_access_rules>\n    <domain_rule>\n"
      << "      <domains><id>" << domain << "</id></domains>\n"
      << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
      << "      <enable_join_access_control>true</enable_join_access_control>\n"
      << "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
      << "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
      << "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
      << "      <topic_access_rules>\n        <topic_rule>\n"
      << "          <topic_expression>*</topic_expression>\n"
      << "          <enable_discovery_protection>true</enable_discovery_protection>\n"
      << "          <enable_liveliness_protection>false</enable_liveliness_protection>\n"
      << "          <enable_read_access_control>true</enable_read_access_control>\n"
      << "          <enable_write_access_control>true</enable_write_access_control>\n"
      << "          <metadata_protection_kind>SIGN</metadata_protection_kind>\n"
      << "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
      << "        </topic_rule>\n      </topic_access_rules>\n"
      << "    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
  return out.str();
}

std::string permissions_xml(const std::string& identity, int domain, int nodes,
                            std::chrono::system_clock::time_point not_before,
                            std::chrono::system_clock::time_point not_after) {
  const bool channel = identity == channel_identity();
  int self = -1;
  for (int j = 0; j < nodes && !channel; ++j)
    if (identity == node_identity(j)) self = j;
  std::ostringstream out;
  out << kHeader << "  <permissions>\n    <grant name=\"" << identity << "\">\n"
      << "      <subject_name>" << identity_subject(identity) << "</subject_name>\n"
      << "      <validity><not_before>" << utc(not_before) << "</not_before><not_after>"
      << utc(not_after) << "</not_after></validity>\n";
  if (channel || self >= 0) {
    const TopicSide side = channel ? TopicSide::kChannel : TopicSide::kNode;
    for (const bool publish : {true, false}) {
      std::vector<std::string> topics;
      for (const TopicRoute& r : topic_routes()) {
        if ((r.writer == side) != publish) continue;
        if (!r.per_node)
          topics.push_back(r.name(0));
        else if (channel)
          for (int j = 0; j < nodes; ++j) topics.push_back(r.name(j));
        else
          topics.push_back(r.name(self));
      }
      // What a node writes is in its own partition, and the channel reads every node's; what the
      // channel writes is in the default partition.
      std::vector<std::string> partitions;
      if (publish != channel) partitions = {channel ? node_partitions() : node_partition(self)};
      allow_rule(out, domain, publish ? "publish" : "subscribe", topics, partitions);
    }
  }
  out << "      <default>DENY</default>\n    </grant>\n  </permissions>\n</dds>\n";
  return out.str();
}

Status write_security_documents(const fs::path& dir, int domain, int nodes, int valid_days) {
  const auto now = std::chrono::system_clock::now();
  const auto from = now - std::chrono::hours(1);
  const auto to = now + std::chrono::hours(24) * valid_days;
  if (auto st = write_file(dir / "governance.xml", governance_xml(domain)); !st) return st;
  std::vector<std::string> ids{channel_identity()};
  for (int j = 0; j < nodes; ++j) ids.push_back(node_identity(j));
  for (const auto& id : ids)
    if (auto st = write_file(dir / ("permissions_" + id + ".xml"),
                             permissions_xml(id, domain, nodes, from, to));
        !st)
      return st;
  return {};
}

Status make_security_directory(const fs::path& dir, int domain, int nodes) {
  if (auto st = write_security_documents(dir, domain, nodes); !st) return st;
  const std::string script = (data_dir() / "dds" / "make_run_security.sh").string();
  const std::string log = (dir / "make_run_security.log").string();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<std::string> args{"/bin/sh", script, dir.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, "/bin/sh", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return Error::unavailable("cannot run " + script);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::ifstream f(log);
    std::stringstream text;
    text << f.rdbuf();
    return Error::unavailable(script + " failed for " + dir.string() + ":\n" + text.str());
  }
  return {};
}

std::string security_dir_from(const std::string& flag) {
  if (!flag.empty()) return flag;
  const char* env = std::getenv("TACC_DDS_SECURITY");
  return env ? env : "";
}

Status run_from_environment(bool domain_given, int* domain, bool run_id_given, uint64_t* run_id) {
  auto number = [](const char* name, uint64_t max, uint64_t* out) -> Status {
    const char* env = std::getenv(name);
    if (!env || !*env) return {};
    char* end = nullptr;
    errno = 0;
    const unsigned long long v = std::strtoull(env, &end, 10);
    if (errno != 0 || *end != '\0' || *env == '-' || v > max)
      return Error::invalid_argument(std::string("$") + name + ": must be a number from 0 to " +
                                     std::to_string(max) + ", got '" + env + "'");
    *out = v;
    return {};
  };
  if (!domain_given) {
    uint64_t d = static_cast<uint64_t>(*domain);
    if (auto st = number("TACC_DDS_DOMAIN", 232, &d); !st) return st;
    *domain = static_cast<int>(d);
  }
  if (!run_id_given)
    if (auto st = number("TACC_RUN_ID", UINT64_MAX, run_id); !st) return st;
  return {};
}

Status apply_security(const std::string& dir, const std::string& identity,
                      eprosima::fastdds::dds::DomainParticipantQos& qos) {
  const fs::path d = fs::absolute(dir);
  const fs::path ca = d / "ca.cert.pem";
  const fs::path cert = d / (identity + ".cert.pem");
  const fs::path key = d / (identity + ".key.pem");
  const fs::path governance = d / "governance.p7s";
  const fs::path permissions = d / ("permissions_" + identity + ".p7s");
  for (const fs::path& f : {ca, cert, key, governance, permissions}) {
    std::error_code ec;
    if (!fs::is_regular_file(f, ec))
      return Error::not_found("DDS security: " + f.string() + " not found (identity " + identity +
                              ")");
  }
  auto& props = qos.properties().properties();
  auto set = [&](const std::string& name, const std::string& value) {
    props.emplace_back(name, value);
  };
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  set("dds.sec.auth.plugin", "builtin.PKI-DH");
  set(auth + "identity_ca", "file://" + ca.string());
  set(auth + "identity_certificate", "file://" + cert.string());
  set(auth + "private_key", "file://" + key.string());
  set("dds.sec.access.plugin", "builtin.Access-Permissions");
  set(access + "permissions_ca", "file://" + ca.string());
  set(access + "governance", "file://" + governance.string());
  set(access + "permissions", "file://" + permissions.string());
  set("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  return {};
}

}  // namespace tacc::agent
