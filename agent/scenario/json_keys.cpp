#include "agent/scenario/json_keys.hpp"

#include <google/protobuf/util/json_util.h>

#include <cctype>
#include <map>
#include <string>
#include <vector>

namespace tacc::agent {

namespace {

// The Protobuf field a key sets: "sideM" and "side_m" are both "side_m".
std::string field_of(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (std::isupper(static_cast<unsigned char>(c))) {
      out += '_';
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else {
      out += c;
    }
  }
  return out;
}

struct Level {
  bool object = false;
  std::string path;                         // "agents[2]", "" for the root
  std::map<std::string, std::string> keys;  // field -> the key as written
  int index = 0;                            // arrays: the element being read
  std::string pending_key;                  // objects: the key whose value is being read
  bool expect_key = true;                   // objects: a string now is a key
};

std::string child_path(const Level& l) {
  if (l.object) return l.path.empty() ? l.pending_key : l.path + "." + l.pending_key;
  return l.path + "[" + std::to_string(l.index) + "]";
}

}  // namespace

Status check_duplicate_keys(std::string_view json) {
  std::vector<Level> stack;
  size_t i = 0;
  const size_t n = json.size();
  while (i < n) {
    const char c = json[i];
    if (c == '{' || c == '[') {
      Level l;
      l.object = c == '{';
      l.path = stack.empty() ? "" : child_path(stack.back());
      stack.push_back(std::move(l));
      ++i;
    } else if (c == '}' || c == ']') {
      if (stack.empty()) return {};
      stack.pop_back();
      ++i;
    } else if (c == ',') {
      if (!stack.empty()) {
        if (stack.back().object)
          stack.back().expect_key = true;
        else
          ++stack.back().index;
      }
      ++i;
    } else if (c == '"') {
      std::string text;
      ++i;
      while (i < n && json[i] != '"') {
        if (json[i] == '\\' && i + 1 < n) {
          text += json[i];
          ++i;
        }
        text += json[i];
        ++i;
      }
      ++i;  // the closing quote (or past the end)
      if (!stack.empty() && stack.back().object && stack.back().expect_key) {
        Level& l = stack.back();
        l.expect_key = false;
        l.pending_key = text;
        const std::string field = field_of(text);
        auto [it, fresh] = l.keys.emplace(field, text);
        if (!fresh) {
          const std::string where = l.path.empty() ? "the top level" : l.path;
          std::string msg = "duplicate key '" + text + "' in " + where;
          if (it->second != text) msg += " (also given as '" + it->second + "')";
          return Error::invalid_argument(msg);
        }
      }
    } else {
      ++i;
    }
  }
  return {};
}

Status parse_json_strictly(const std::string& json, google::protobuf::Message* message,
                           std::string_view what) {
  const std::string prefix = "invalid " + std::string(what) + " JSON: ";
  google::protobuf::util::JsonParseOptions opts;
  opts.ignore_unknown_fields = false;
  if (auto st = google::protobuf::util::JsonStringToMessage(json, message, opts); !st.ok())
    return Error::invalid_argument(prefix + std::string(st.message()));
  if (auto dup = check_duplicate_keys(json); !dup)
    return Error::invalid_argument(prefix + dup.error().message);
  return {};
}

}  // namespace tacc::agent
