// The --gate flag, the same in every tool that takes it (tacc_agent, tacc_channel, tacc_launch,
// tacc_eval): its spellings, its help text and one name for always-transmit ACBBA.
//  always       ACBBA's own traffic: transmit whenever the protocol has something to say (default);
//  acbba        always-transmit ACBBA, the paper's baseline: every round, everything the agent
//               knows (GateKind::kFull). The name tacc_eval, tacc_experiment and tacc_sar give it
//               in their outputs (summary.json's acbba_mean and change_vs_acbba_pct, the tables'
//               rows); `full` is its deprecated alias (accepted with a warning);
//  event, news, random:P, policy:FILE, policy:topic: as parse_gate() (agent/gate/gate.hpp) reads them.
#pragma once

#include <string>

#include "agent/common/cli_flags.hpp"
#include "agent/common/status.hpp"
#include "agent/gate/gate.hpp"

namespace tacc::agent {

// The spellings as the usage line shows them.
inline constexpr const char* kGateValue = "always|acbba|event|news|random:P|policy:FILE";

// The --gate entry of a tool's table; `default_spec` shown as its default.
FlagSpec gate_flag(const std::string& default_spec);

// A --gate value with its deprecated spelling replaced ("full" -> "acbba"); `warning` is set to
// the message for the user when it was (else left alone). Other values are returned unchanged.
std::string canonical_gate_spec(const std::string& given, std::string* warning);

struct GateFlag {
  std::string spec;     // canonical (canonical_gate_spec), as tools record and pass it on
  GateOptions options;  // parse_gate() of it
};

// canonical_gate_spec() then parse_gate() (errors as parse_gate's: "--gate: ..."). The
// deprecation warning, if any, is logged (log::warning, component "flags").
Result<GateFlag> parse_gate_flag(const std::string& given);

}  // namespace tacc::agent
