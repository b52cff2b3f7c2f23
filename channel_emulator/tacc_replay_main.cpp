// tacc_replay: re-reads a run's record.pb and recomputes frames.csv and summary.json from it
// alone. Exit codes: 0 done, 2 bad flags or a record that cannot be opened or is corrupt, 1 the
// output cannot be written.
#include <cstdio>
#include <iostream>

#include "channel_emulator/record/replay_flags.hpp"
#include "channel_emulator/record/run_output.hpp"

namespace {

int fail(const tacc::Error& e) {
  std::cerr << "tacc_replay: " << e.message << "\n";
  return tacc::exit_code(e);
}

}  // namespace

int main(int argc, char** argv) {
  auto options = tacc::channel::parse_replay_flags(argc, argv);
  if (!options) return fail(options.error());
  auto s = tacc::channel::replay_record(options->record, options->out);
  if (!s) return fail(s.error());
  std::printf("replayed %d frames: converged=%s t*=%d conflicts=%.3f -> %s/summary.json\n",
              s->steps_run(), s->converged() ? "yes" : "no", s->convergence_step(),
              s->metrics().conflict_ratio(), options->out.c_str());
  return 0;
}
