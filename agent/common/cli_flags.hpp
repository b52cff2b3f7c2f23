// The command line of every tacc_* executable, parsed by one library (CLI11): "--name value" or
// "--name=value". A tool declares its flags once, as a table of FlagSpec (name, what it takes,
// what it does, its default); the parser, the usage line and --help are all made from that table.
// Unknown flags, stray arguments, missing values, a flag given twice and a switch given a value are
// errors that name the flag. Every tool also answers -h/--help (help()) and --version
// (version_line(), agent/common/version.hpp); both are switches of every tool, listed or not, and a
// tool that finds one set prints and exits 0 before it checks anything else. Numbers and
// required flags are checked by the tool (get_int() and friends), with messages naming the flag.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "agent/common/status.hpp"

namespace tacc {

// One flag of a tool, declared once.
struct FlagSpec {
  std::string name;          // without dashes: "frames"
  std::string value;         // what it takes, as the usage line shows it ("N", "virtual|realtime");
                             // empty: a switch, which takes no value
  std::string help;          // what it does, one or two sentences (--help)
  std::string default_text;  // its default as --help shows it; empty: none shown
  bool required = false;     // shown without brackets in the usage line (the tool checks it)
};

// The three kinds of flags, for the tables.
inline FlagSpec flag_required(std::string name, std::string value, std::string help) {
  return {std::move(name), std::move(value), std::move(help), "", true};
}
inline FlagSpec flag_value(std::string name, std::string value, std::string help,
                           std::string default_text = "") {
  return {std::move(name), std::move(value), std::move(help), std::move(default_text), false};
}
inline FlagSpec flag_switch(std::string name, std::string help) {
  return {std::move(name), "", std::move(help), "", false};
}

// A tool's command line: its name, what it does, its flags in the order the usage line shows them.
struct ToolFlags {
  std::string program;          // "tacc_launch"
  std::string about;            // what the tool does (--help), a few lines
  std::vector<FlagSpec> flags;  // without -h/--help and --version, which every tool has
  std::string footer;           // printed after the flags by --help (exit codes, examples)

  // "usage: <program> --required V [--optional V] ... [-h] [--version]", wrapped at 100 columns
  // with continuation lines indented, ending with a newline.
  std::string usage() const;
  // What -h/--help prints: the usage, `about`, every flag with its value, help and default
  // (CLI11's formatter), then `footer`.
  std::string help() const;
  // Every flag the tool accepts, without dashes: the table's, then "help" and "version".
  std::vector<std::string> names() const;
  // The spec of `name`; nullptr if the tool has no such flag.
  const FlagSpec* find(const std::string& name) const;
};

class Flags {
 public:
  static constexpr const char* kVersionFlag = "version";
  static constexpr const char* kHelpFlag = "help";

  // Parses argv (argv[0] is the program) against the tool's table. Errors are kInvalidArgument,
  // the message naming the flag ("unknown flag --x", "--out needs a value", "--out given twice",
  // "--quiet takes no value", "unexpected argument 'x'"), without the usage (the tool adds it).
  static Result<Flags> parse(int argc, char** argv, const ToolFlags& tool);
  // The same for a tool without a table (benchmarks): `known` the flags that take a value,
  // `switches` those that do not. -h/--help prints the flags to stdout and exits 0 (the tool has
  // nothing else to show), rather than running the tool with its defaults.
  static Result<Flags> parse(int argc, char** argv, const std::set<std::string>& known,
                             const std::set<std::string>& switches = {});

  bool has(const std::string& name) const { return values_.count(name) > 0; }
  // --version was given.
  bool version_requested() const { return has(kVersionFlag); }
  // -h or --help was given.
  bool help_requested() const { return has(kHelpFlag); }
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

// `what` followed by the tool's usage (without its last newline): the error of a malformed
// command line.
Error usage_error(const ToolFlags& tool, const std::string& what);

// The items of a comma-separated flag value, every one kept: "a,,b" and "a," give an empty item
// (which the flag's own check then names), "" gives none.
std::vector<std::string> split_list(const std::string& text, char separator = ',');

}  // namespace tacc
