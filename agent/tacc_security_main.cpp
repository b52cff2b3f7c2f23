// tacc_security: makes a run's DDS Security directory (agent/dds/security.hpp): a CA of the
// run's own, a certificate and key for the channel and every node, the governance document and
// every identity's permissions (derived from the DDS contract's topic table), signed by the CA,
// whose key is then deleted. tacc_launch --security on and tacc_trainer --security on run it for
// themselves; for a multi-host run, run it once and give each host its identity's files.
// Exit codes: 0 made, 2 bad flags, 1 the directory could not be made.
#include <sys/stat.h>

#include <filesystem>
#include <iostream>

#include "agent/common/cli_flags.hpp"
#include "agent/common/version.hpp"
#include "agent/dds/security.hpp"
#include "agent/scenario/scenario.hpp"

namespace {

const tacc::ToolFlags& tool_flags() {
  static const tacc::ToolFlags tool{
      "tacc_security",
      "Makes a run's DDS Security directory: the run's CA, a certificate and key for the "
      "channel and\nfor every node, the signed governance and permissions documents.",
      {tacc::flag_required("out", "DIR", "the directory to make (created, owner-only)"),
       tacc::flag_required("agents", "N", "the run's number of nodes (node_0 .. node_N-1)"),
       tacc::flag_value("domain", "D",
                        "the run's DDS domain, 0 to 232 (default $TACC_DDS_DOMAIN, else 0)", "0")},
      "Exit codes: 0 made, 2 bad flags, 1 the directory could not be made."};
  return tool;
}

int fail(const tacc::Error& e) {
  std::cerr << "tacc_security: " << e.message << "\n";
  return tacc::exit_code(e);
}

}  // namespace

static int tool_main(int argc, char** argv) {
  const tacc::ToolFlags& tool = tool_flags();
  auto flags = tacc::Flags::parse(argc, argv, tool);
  if (!flags) return fail(tacc::usage_error(tool, flags.error().message));
  if (flags->version_requested()) {
    std::cout << tacc::version_line("tacc_security");
    return 0;
  }
  if (flags->help_requested()) {
    std::cout << tool.help();
    return 0;
  }
  if (!flags->has("out") || !flags->has("agents"))
    return fail(tacc::usage_error(tool, "--out and --agents are required"));
  auto agents = flags->get_int("agents", 0, 1, tacc::agent::kMaxAgents);
  auto domain = flags->get_int("domain", 0, 0, 232);
  if (auto e = tacc::first_error(agents, domain)) return fail(tacc::Error::invalid_argument(*e));
  int d = static_cast<int>(*domain);
  uint64_t unused = 0;
  if (auto st = tacc::agent::run_from_environment(flags->has("domain"), &d, true, &unused); !st)
    return fail(st.error());
  const std::filesystem::path out = *flags->get("out");
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec || chmod(out.c_str(), 0700) != 0)
    return fail(tacc::Error::io_error("--out: cannot create " + out.string()));
  if (auto st = tacc::agent::make_security_directory(out, d, static_cast<int>(*agents)); !st)
    return fail(st.error());
  return 0;
}

int main(int argc, char** argv) {
  return tacc::guarded_main("tacc_security", argc, argv, tool_main);
}
