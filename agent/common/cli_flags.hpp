// Strict command-line flags for every tacc_* executable: "--name value" or "--name=value".
// Unknown flags, missing values and unparsable numbers are errors that name the flag. Every tool
// also accepts the switch --version (kVersionFlag; its own flags need not list it): a tool that
// finds it set prints version_line() (agent/common/version.hpp) and exits 0 before it checks
// anything else.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "agent/common/status.hpp"

namespace tacc {

class Flags {
 public:
  static constexpr const char* kVersionFlag = "version";

  // `known` lists the accepted flag names without dashes; `switches` those that take no value.
  // kVersionFlag is a switch of every tool, listed or not.
  static Result<Flags> parse(int argc, char** argv, const std::set<std::string>& known,
                             const std::set<std::string>& switches = {});

  bool has(const std::string& name) const { return values_.count(name) > 0; }
  // --version was given.
  bool version_requested() const { return has(kVersionFlag); }
  std::optional<std::string> get(const std::string& name) const;
  std::string get_or(const std::string& name, const std::string& fallback) const;
  Result<int64_t> get_int(const std::string& name, int64_t fallback, int64_t min,
                          int64_t max) const;
  Result<uint64_t> get_uint64(const std::string& name, uint64_t fallback) const;
  Result<double> get_double(const std::string& name, double fallback, double min, double max) const;
  // "A-B" with A <= B and at most `max_count` seeds (the flag's value, or `fallback`).
  Result<std::pair<uint64_t, uint64_t>> get_seed_range(const std::string& name,
                                                       const std::string& fallback,
                                                       uint64_t max_count = 100001) const;

 private:
  std::map<std::string, std::string> values_;
};

// The first error among parsed flag values, if any (checked in argument order).
template <typename... R>
std::optional<std::string> first_error(const R&... results) {
  std::optional<std::string> out;
  ((out || results.ok() ? void() : void(out = results.error().message)), ...);
  return out;
}

}  // namespace tacc
