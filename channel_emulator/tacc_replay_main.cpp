// tacc_replay: re-reads a run's record.pb and recomputes frames.csv and summary.json from it
// alone. Exit codes: 0 done, 2 bad flags or an unreadable record, 1 I/O failure.
#include <cstdio>
#include <iostream>

#include "agent/common/cli_flags.hpp"
#include "channel_emulator/record/run_output.hpp"

int main(int argc, char** argv) {
  using namespace tacc;
  auto flags = Flags::parse(argc, argv, {"record", "out"});
  if (!flags || !flags->has("record") || !flags->has("out")) {
    std::cerr << "tacc_replay: "
              << (flags ? "--record and --out are required" : flags.error().message)
              << "\nusage: tacc_replay --record DIR/record.pb --out OUT_DIR\n";
    return 2;
  }
  auto s = channel::replay_record(*flags->get("record"), *flags->get("out"));
  if (!s) {
    std::cerr << "tacc_replay: " << s.error().message << "\n";
    return 2;
  }
  std::printf("replayed %d frames: converged=%s t*=%d conflicts=%.3f -> %s/summary.json\n",
              s->steps_run(), s->converged() ? "yes" : "no", s->convergence_step(),
              s->metrics().conflict_ratio(), flags->get("out")->c_str());
  return 0;
}
