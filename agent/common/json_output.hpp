// Protobuf messages as JSON files people and scripts read: proto field names, every field
// printed, and 64-bit integers as JSON numbers (the proto3 JSON mapping quotes them as strings,
// which breaks scripts doing arithmetic on "total_bytes").
#pragma once

#include <google/protobuf/message.h>

#include <string>

namespace tacc {

std::string to_json_file_text(const google::protobuf::Message& message);

// Reads a JSON file written by one of our tools into `message` (unknown fields ignored, so newer
// files still read). False if the file is missing or does not parse.
bool read_json_file(const std::string& path, google::protobuf::Message* message);

}  // namespace tacc
