#include "agent/common/version.hpp"

#include <cstdlib>
#include <sstream>

#include "tacc_build_version.hpp"  // generated: TACC_BUILD_VERSION

namespace tacc {

const std::string& tool_version() {
  static const std::string v = TACC_BUILD_VERSION;
  return v;
}

std::string version_line(std::string_view program) {
  return std::string(program) + " " + tool_version() + "\n";
}

namespace {

std::string quoted(const std::string& arg) {
  bool plain = !arg.empty();
  for (char c : arg) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    std::string_view("@%+=:,./-_").find(c) != std::string_view::npos;
    plain = plain && ok;
  }
  if (plain) return arg;
  std::string out = "'";
  for (char c : arg) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

std::string command_line(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& a : argv) out += (out.empty() ? "" : " ") + quoted(a);
  return out;
}

std::string command_line(int argc, const char* const* argv) {
  return command_line(std::vector<std::string>(argv, argv + argc));
}

std::vector<std::string> launched_by() {
  std::vector<std::string> out;
  const char* v = std::getenv(kLaunchedByVariable);
  if (!v) return out;
  std::stringstream in(v);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}

void announce_launcher(const std::string& line) {
  std::string chain;
  for (const auto& l : launched_by()) chain += l + "\n";
  chain += line;
  setenv(kLaunchedByVariable, chain.c_str(), 1);
}

idl::Provenance tool_provenance(std::string_view program, const std::string& line) {
  idl::Provenance p;
  p.set_tool(std::string(program));
  p.set_tool_version(tool_version());
  p.set_command_line(line);
  for (const auto& l : launched_by()) p.add_launched_by(l);
  return p;
}

}  // namespace tacc
