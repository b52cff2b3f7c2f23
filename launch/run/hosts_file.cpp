#include "launch/run/hosts_file.hpp"

#include <arpa/inet.h>
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "launch/process/process_runner.hpp"

namespace tacc::launch {

namespace {

using google::protobuf::Struct;
using google::protobuf::Value;

// The errors of one file: "--hosts: PATH: <where>: <what>".
struct Errors {
  std::string path;
  Error at(const std::string& where, const std::string& what) const {
    return Error::invalid_argument("--hosts: " + path + ": " + where + ": " + what);
  }
};

// "" if `address` is an IPv4 address another host can reach, else why not.
std::string address_problem(const std::string& address) {
  in_addr a{};
  if (inet_pton(AF_INET, address.c_str(), &a) != 1)
    return "'" + address + "' is not an IPv4 address (four numbers, 10.77.0.2)";
  const uint32_t h = ntohl(a.s_addr);
  if (h == 0 || h == 0xffffffffu || (h >> 28) == 0xe)
    return address + " is not a host's unicast address (0.0.0.0, broadcast or multicast)";
  if ((h >> 24) == 127)
    return address +
           " is loopback, which no other host reaches (for one machine leave --hosts out)";
  return "";
}

Result<std::vector<std::string>> strings(const Errors& e, const std::string& where,
                                         const Value& v) {
  if (v.kind_case() != Value::kListValue) return e.at(where, "must be a list of strings");
  std::vector<std::string> out;
  for (const Value& s : v.list_value().values()) {
    if (s.kind_case() != Value::kStringValue || s.string_value().empty())
      return e.at(where, "must be a list of non-empty strings");
    out.push_back(s.string_value());
  }
  return out;
}

Result<Host> parse_host(const Errors& e, const std::string& where, const Value& v, int agents) {
  if (v.kind_case() != Value::kStructValue)
    return e.at(where, "must be an object with name, address, prefix, agents");
  Host h;
  const auto& fields = v.struct_value().fields();
  for (const auto& [key, _] : fields)
    if (key != "name" && key != "address" && key != "prefix" && key != "agents" &&
        key != "bin_dir" && key != "channel" && key != "swarms")
      return e.at(where, "unknown key '" + key +
                             "' (name, address, prefix, agents, bin_dir, channel, swarms)");
  auto text = [&](const char* key, std::string* out) -> Status {
    auto it = fields.find(key);
    if (it == fields.end()) return {};
    if (it->second.kind_case() != Value::kStringValue || it->second.string_value().empty())
      return e.at(where + "." + key, "must be a non-empty string");
    *out = it->second.string_value();
    return {};
  };
  if (auto st = text("name", &h.name); !st) return st.error();
  if (h.name.empty()) return e.at(where, "has no name");
  const std::string at = where + " (" + h.name + ")";
  if (auto st = text("address", &h.address); !st) return st.error();
  if (h.address.empty()) return e.at(at, "has no address (its IPv4 address on the swarm network)");
  if (auto why = address_problem(h.address); !why.empty()) return e.at(at + ".address", why);
  if (auto st = text("bin_dir", &h.bin_dir); !st) return st.error();
  if (auto it = fields.find("prefix"); it != fields.end()) {
    auto prefix = strings(e, at + ".prefix", it->second);
    if (!prefix) return prefix.error();
    h.prefix = std::move(*prefix);
  }
  if (auto it = fields.find("channel"); it != fields.end()) {
    if (it->second.kind_case() != Value::kBoolValue)
      return e.at(at + ".channel", "must be true or false");
    h.channel = it->second.bool_value();
  }
  if (auto it = fields.find("agents"); it != fields.end()) {
    if (it->second.kind_case() != Value::kListValue)
      return e.at(at + ".agents", "must be a list of agent indices");
    for (const Value& a : it->second.list_value().values()) {
      const double x = a.kind_case() == Value::kNumberValue ? a.number_value() : -1.0;
      if (x != std::floor(x) || x < 0 || x >= agents) {
        std::ostringstream s;
        s << "must list agent indices 0 to " << agents - 1 << " (the scenario has " << agents
          << " agents)";
        return e.at(at + ".agents", s.str());
      }
      h.agents.push_back(static_cast<int>(x));
    }
    std::sort(h.agents.begin(), h.agents.end());
    if (auto twice = std::adjacent_find(h.agents.begin(), h.agents.end()); twice != h.agents.end())
      return e.at(at + ".agents", "lists agent " + std::to_string(*twice) + " twice");
  }
  if (auto it = fields.find("swarms"); it != fields.end()) {
    const auto* list =
        it->second.kind_case() == Value::kListValue ? &it->second.list_value() : nullptr;
    for (int i = 0; list && i < list->values_size(); ++i) {
      const Value& item = list->values(i);
      const double x = item.kind_case() == Value::kNumberValue ? item.number_value() : -1.0;
      if (x != std::floor(x) || x < 0 || x > 1e6) {
        list = nullptr;
        break;
      }
      h.swarms.push_back(static_cast<int>(x));
    }
    if (!list || h.swarms.empty())
      return e.at(at + ".swarms", "must be a non-empty list of swarm indices (0, 1, ...)");
    std::sort(h.swarms.begin(), h.swarms.end());
    h.swarms.erase(std::unique(h.swarms.begin(), h.swarms.end()), h.swarms.end());
  }
  return h;
}

}  // namespace

Result<HostsFile> parse_hosts_file(const std::string& path, const std::string& text,
                                   const std::vector<agent::NodeKind>& kinds,
                                   const std::vector<std::string>& scenario_hosts) {
  const Errors e{path};
  Struct root;
  if (auto st = google::protobuf::util::JsonStringToMessage(text, &root); !st.ok())
    return Error::invalid_argument("--hosts: " + path + ": not a JSON object: " +
                                   std::string(st.message()));
  for (const auto& [key, _] : root.fields())
    if (key != "hosts") return e.at("top level", "unknown key '" + key + "' (only \"hosts\")");
  auto it = root.fields().find("hosts");
  if (it == root.fields().end() || it->second.kind_case() != Value::kListValue ||
      it->second.list_value().values().empty())
    return e.at("top level", "needs \"hosts\": a non-empty list of hosts");
  HostsFile out;
  const int agents = static_cast<int>(kinds.size());
  std::map<std::string, std::string> names, addresses;  // -> where
  int channels = 0;
  const auto& list = it->second.list_value().values();
  for (int i = 0; i < list.size(); ++i) {
    const std::string where = "hosts[" + std::to_string(i) + "]";
    auto h = parse_host(e, where, list[i], agents);
    if (!h) return h.error();
    if (!names.emplace(h->name, where).second)
      return e.at(where, "name '" + h->name + "' is also " + names[h->name] + "'s");
    if (!addresses.emplace(h->address, h->name).second)
      return e.at(where + " (" + h->name + ")",
                  "address " + h->address + " is also host " + addresses[h->address] + "'s");
    for (int a : h->agents) {
      // Two hosts may list one agent only for swarms apart.
      for (const Host& other : out.hosts) {
        if (!std::binary_search(other.agents.begin(), other.agents.end(), a)) continue;
        bool apart = !h->swarms.empty() && !other.swarms.empty();
        for (int s : h->swarms)
          apart = apart && !std::binary_search(other.swarms.begin(), other.swarms.end(), s);
        if (!apart)
          return e.at(where + " (" + h->name + ").agents",
                      "agent " + std::to_string(a) + " is also on host " + other.name +
                          (h->swarms.empty() && other.swarms.empty() ? "" : " for a swarm of both"));
      }
      if (kinds[a] != agent::NodeKind::kProcess)
        return e.at(where + " (" + h->name + ").agents",
                    "agent " + std::to_string(a) + " is a " + agent::to_string(kinds[a]) +
                        " node, not a process node (see --nodes)");
    }
    if (h->channel) {
      ++channels;
      out.channel_host = i;
    }
    out.hosts.push_back(std::move(*h));
  }
  if (channels != 1)
    return e.at("hosts", channels == 0 ? "no host has \"channel\": true (the channel's host)"
                                       : "more than one host has \"channel\": true");
  out.host_of.assign(kinds.size(), out.channel_host);
  for (int h = 0; h < static_cast<int>(out.hosts.size()); ++h)
    if (out.hosts[h].swarms.empty())
      for (int a : out.hosts[h].agents) out.host_of[a] = h;
  for (int a = 0; a < std::min(agents, static_cast<int>(scenario_hosts.size())); ++a) {
    const std::string& name = scenario_hosts[a];
    if (name.empty()) continue;
    const std::string what = "the scenario's agents[" + std::to_string(a) + "].host '" + name + "'";
    auto h = std::find_if(out.hosts.begin(), out.hosts.end(),
                          [&](const Host& x) { return x.name == name; });
    if (h == out.hosts.end()) return e.at("hosts", what + " is not a host of this file");
    for (const Host& o : out.hosts)
      if (o.name != name && std::binary_search(o.agents.begin(), o.agents.end(), a))
        return e.at("hosts", what + ", but the file puts agent " + std::to_string(a) +
                                 " on host " + o.name);
    if (kinds[a] != agent::NodeKind::kProcess)
      return e.at("hosts", what + ": agent " + std::to_string(a) + " is a " +
                               agent::to_string(kinds[a]) + " node, not a process node (see --nodes)");
    out.host_of[a] = static_cast<int>(h - out.hosts.begin());
  }
  return out;
}

Result<HostsFile> load_hosts_file(const std::string& path,
                                  const std::vector<agent::NodeKind>& kinds,
                                  const std::vector<std::string>& scenario_hosts) {
  std::ifstream in(path);
  if (!in) return Error::not_found("--hosts: " + path + ": cannot be read");
  std::stringstream s;
  s << in.rdbuf();
  return parse_hosts_file(path, s.str(), kinds, scenario_hosts);
}

HostsFile for_swarm(const HostsFile& hosts, int swarm) {
  HostsFile out = hosts;
  for (int h = 0; h < static_cast<int>(hosts.hosts.size()); ++h) {
    const auto& s = hosts.hosts[h].swarms;
    if (std::binary_search(s.begin(), s.end(), swarm))
      for (int a : hosts.hosts[h].agents) out.host_of[a] = h;
  }
  return out;
}

std::pair<int, std::string> first_swarms_key(const HostsFile& hosts) {
  for (int h = 0; h < static_cast<int>(hosts.hosts.size()); ++h)
    if (!hosts.hosts[h].swarms.empty())
      return {h, "hosts[" + std::to_string(h) + "] (" + hosts.hosts[h].name + ").swarms"};
  return {-1, ""};
}

Status resolve_prefixes(const std::string& path, HostsFile& hosts) {
  for (Host& h : hosts.hosts) {
    if (h.prefix.empty()) continue;
    auto exe = find_program(h.prefix[0]);
    if (!exe)
      return Error::invalid_argument("--hosts: " + path + ": host " + h.name +
                                     "'s prefix: " + exe.error().message);
    h.prefix[0] = exe->string();
  }
  return {};
}

std::vector<std::string> env_after_prefix(int domain, uint64_t run_id,
                                          const std::string& security_dir) {
  std::vector<std::string> env{"env", "TACC_DDS_DOMAIN=" + std::to_string(domain),
                               "TACC_RUN_ID=" + std::to_string(run_id)};
  if (!security_dir.empty()) env.push_back("TACC_DDS_SECURITY=" + security_dir);
  return env;
}

std::filesystem::path host_bin_dir(const Host& host, const std::filesystem::path& local_bin) {
  return host.bin_dir.empty() ? local_bin : std::filesystem::path(host.bin_dir);
}

std::vector<std::string> remote_agent_command(const HostsFile& hosts, int node,
                                              const std::vector<std::string>& env,
                                              const std::filesystem::path& local_bin,
                                              const std::vector<std::string>& args) {
  const Host& host = hosts.hosts[hosts.host_of[node]];
  std::vector<std::string> out = host.prefix;
  if (!host.prefix.empty()) out.insert(out.end(), env.begin(), env.end());
  out.insert(out.end(),
             {(host_bin_dir(host, local_bin) / "tacc_agent").string(), "--node", std::to_string(node)});
  out.insert(out.end(), args.begin(), args.end());
  out.insert(out.end(), {"--interface", host.address, "--server",
                         hosts.hosts[hosts.channel_host].address});
  return out;
}

Status write_placement(const std::filesystem::path& file, const HostsFile& hosts,
                       const std::vector<agent::NodeKind>& kinds) {
  std::ofstream where(file);
  const auto line = [&](const std::string& name, int h) {
    where << name << " " << hosts.hosts[h].name << " " << hosts.hosts[h].address << "\n";
  };
  line("channel", hosts.channel_host);
  for (int a = 0; a < static_cast<int>(kinds.size()); ++a)
    if (kinds[a] == agent::NodeKind::kProcess) line("agent " + std::to_string(a), hosts.host_of[a]);
  if (!where) return Error::io_error(file.string() + ": cannot write");
  return {};
}

}  // namespace tacc::launch
