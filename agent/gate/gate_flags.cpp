#include "agent/gate/gate_flags.hpp"

#include "agent/common/log.hpp"

namespace tacc::agent {

namespace {

constexpr const char* kAlwaysTransmit = "acbba";
constexpr const char* kDeprecatedAlwaysTransmit = "full";

}  // namespace

FlagSpec gate_flag(const std::string& default_spec) {
  return flag_value("gate", kGateValue,
                    "when a node transmits: always (ACBBA's own traffic), acbba (always-transmit "
                    "ACBBA, every round everything it knows; 'full' is its deprecated alias), "
                    "event (when its beliefs changed, or a refresh is due), news (when its beliefs "
                    "changed), random:P, policy:FILE (a learned gate)",
                    default_spec);
}

std::string canonical_gate_spec(const std::string& given, std::string* warning) {
  if (given != kDeprecatedAlwaysTransmit) return given;
  if (warning)
    *warning = std::string("--gate ") + kDeprecatedAlwaysTransmit + " is deprecated: it is " +
               kAlwaysTransmit +
               " (always-transmit ACBBA), as the outputs name it; spell it --gate " +
               kAlwaysTransmit;
  return kAlwaysTransmit;
}

Result<GateFlag> parse_gate_flag(const std::string& given) {
  std::string warning;
  GateFlag g;
  g.spec = canonical_gate_spec(given, &warning);
  auto options = parse_gate(g.spec == kAlwaysTransmit ? kDeprecatedAlwaysTransmit : g.spec);
  if (!options) {
    // parse_gate names the spellings it knows; the command line's are these.
    if (options.error().code == Code::kInvalidArgument && given.rfind("random:", 0) != 0 &&
        given.rfind("policy:", 0) != 0)
      return Error::invalid_argument(
          "--gate: must be always, acbba, event, news, random:P or "
          "policy:FILE, got '" +
          given + "'");
    return options.error();
  }
  if (!warning.empty()) log::warning("flags", "%s", warning.c_str());
  g.options = std::move(*options);
  return g;
}

}  // namespace tacc::agent
