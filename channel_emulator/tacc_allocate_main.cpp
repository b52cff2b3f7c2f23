// tacc_allocate: n allocation agents in one process over an ideal or lossy medium, or the
// central SGA reference. Writes DIR/scenario.json (resolved) and DIR/summary.json.
// Exit codes: 0 done, 2 bad flags or scenario, 1 anything else (I/O).
#include <cstdio>
#include <iostream>

#include "agent/common/version.hpp"
#include "channel_emulator/engine/allocate_flags.hpp"
#include "channel_emulator/engine/allocation_run.hpp"

namespace {

int fail(const tacc::Error& e) {
  std::cerr << "tacc_allocate: " << e.message << "\n";
  return tacc::exit_code(e);
}

}  // namespace

static int tool_main(int argc, char** argv) {
  auto options = tacc::channel::parse_allocate_flags(argc, argv);
  if (!options) return fail(options.error());
  if (options->version) {
    std::cout << tacc::version_line("tacc_allocate");
    return 0;
  }
  if (options->help) {
    std::cout << tacc::channel::allocate_tool_flags().help();
    return 0;
  }
  auto s = tacc::channel::AllocationRun(*options).run();
  if (!s) return fail(s.error());
  const auto& m = s->metrics();
  std::printf(
      "%-6s %s: converged=%s t*=%d steps=%d conflicts=%.3f reward=%.4f overhead=%.1f B/step "
      "unassigned=%d late=%d -> %s\n",
      s->algorithm().c_str(), s->medium().c_str(), s->converged() ? "yes" : "no",
      s->convergence_step(), s->steps_run(), m.conflict_ratio(), m.total_reward(),
      m.overhead_bytes_per_step(), m.unassigned_tasks(), m.late_tasks(),
      (options->out / "summary.json").c_str());
  return 0;
}

int main(int argc, char** argv) { return tacc::guarded_main("tacc_allocate", argc, argv, tool_main); }
