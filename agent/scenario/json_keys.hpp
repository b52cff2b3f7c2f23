// Duplicate keys in a JSON object: Protobuf's JSON parser takes the last of two equal keys (and
// treats "side_m" and "sideM" as the same field), so a scenario could say two things and mean one.
// The scenario reader refuses them, naming the key and the object it is in.
#pragma once

#include <string_view>

#include "agent/common/status.hpp"

namespace google::protobuf {
class Message;
}

namespace tacc::agent {

// Checks `json` (already accepted by the JSON parser: the scan is not a validator, it only has to
// stay in bounds on any input) for an object that names a key twice, keys compared as the
// Protobuf field they set (lowerCamelCase and snake_case alike). kInvalidArgument
// "duplicate key 'speed_mps' in agents[2] (also given as 'speedMps')" on the first one found.
Status check_duplicate_keys(std::string_view json);

// Parses `json` into `message` strictly: an unknown field or a key given twice is refused.
// Errors: kInvalidArgument "invalid WHAT JSON: ..." (what: "scenario", "family").
Status parse_json_strictly(const std::string& json, google::protobuf::Message* message,
                           std::string_view what);

}  // namespace tacc::agent
