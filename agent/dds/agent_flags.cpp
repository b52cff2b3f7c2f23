#include "agent/dds/agent_flags.hpp"

#include "agent/common/cli_flags.hpp"
#include "agent/scenario/scenario.hpp"

namespace tacc::agent {

const char* const kAgentUsage =
    "usage: tacc_agent --node N --scenario FILE [--domain D] [--profile XML] [--run-id R]\n"
    "         [--timeout-s S] [--gate always|full|event|random:P|policy:FILE|policy:topic]\n"
    "         [--episodes N] [--experience] [--greedy] [--quiet]\n";

namespace {

Error usage_error(const std::string& what) {
  return Error::invalid_argument(what + "\n" + kAgentUsage);
}

}  // namespace

Result<AgentClientOptions> parse_agent_flags(int argc, char** argv) {
  auto flags = Flags::parse(
      argc, argv,
      {"node", "scenario", "domain", "profile", "run-id", "timeout-s", "gate", "episodes"},
      {"quiet", "help", "experience", "greedy"});
  if (!flags) return usage_error(flags.error().message);
  AgentClientOptions o;
  if (flags->has("help") || flags->version_requested()) {
    o.help = flags->has("help");
    o.version = flags->version_requested();
    return o;
  }
  if (!flags->has("node") || !flags->has("scenario"))
    return usage_error("--node and --scenario are required");
  auto node = flags->get_int("node", 0, 0, kMaxAgents - 1);
  auto domain = flags->get_int("domain", 0, 0, 232);
  auto run_id = flags->get_uint64("run-id", 0);
  auto timeout = flags->get_double("timeout-s", o.timeout_s, 0.1, 86400.0);
  auto episodes = flags->get_int("episodes", o.episodes, 0, 100'000'000);
  if (auto e = first_error(node, domain, run_id, timeout, episodes))
    return Error::invalid_argument(*e);
  auto gate = parse_gate(flags->get_or("gate", "always"));
  if (!gate) return gate.error();
  o.node = static_cast<int>(*node);
  o.scenario_path = *flags->get("scenario");
  o.domain = static_cast<int>(*domain);
  o.profile = flags->get_or("profile", "");
  o.run_id = *run_id;
  o.timeout_s = *timeout;
  o.gate = std::move(*gate);
  o.episodes = static_cast<int>(*episodes);
  o.experience = flags->has("experience");
  o.greedy = flags->has("greedy");
  o.quiet = flags->has("quiet");
  if (auto st = validate(o); !st) return st.error();
  return o;
}

}  // namespace tacc::agent
