#include "launch/experiments/experiment_flags.hpp"

#include "launch/experiments/experiment_methods.hpp"
#include "trainer/training/training_flags.hpp"

namespace tacc::launch {

const ToolFlags& experiment_tool_flags() {
  static const ToolFlags tool = [] {
    std::string methods;
    for (const Method& m : all_methods()) methods += (methods.empty() ? "" : ",") + m.name;
    ToolFlags t;
    t.program = "tacc_experiment";
    t.about =
        "The paper's comparison (Fig. 4) from our own runs: every method trained with the same "
        "budget and\nseed (tacc_trainer), every policy and the references evaluated on held-out "
        "seeds (tacc_eval),\nthe comparison and the training curves written.";
    t.flags = {
        flag_required("scenario", "FILE", "the scenario file (JSON)"),
        flag_required("out", "DIR", "the experiment directory"),
        flag_value("iterations", "N", "training iterations per method, 1 to 1000000",
                   "70; 3 with --smoke"),
        flag_value("episodes-per-iteration", "E", "episodes per training iteration, 1 to 64",
                   "4; 2 with --smoke"),
        flag_value("seed", "S", "the training seed of every method", "1"),
        flag_value("eval-seeds", "A-B", "the evaluation seeds", "1-20; 1-3 with --smoke"),
        flag_value("methods", "a,b,...", "the methods to train, in this order, among " + methods,
                   "all"),
        flag_value("reward", "eq3|conflicts", "the training reward", "conflicts"),
        flag_value("cost-limit-bytes", "B", "the cost limit c_sup in bytes per decision", "150"),
        flag_value("threads", "T",
                   "episode threads of each tacc_trainer and tacc_eval run, 1 to 256", "2"),
        flag_switch("smoke",
                    "a check of the pipeline in minutes: 3 iterations x 2 episodes, "
                    "evaluation on seeds 1-3")};
    // The learning flags (network sizes, learning rates, clip, ...), passed on to every trainer.
    for (FlagSpec& f : trainer::learning_flags()) t.flags.push_back(std::move(f));
    t.footer =
        "The learning flags (--actor-hidden to --episode-weights) are passed on to every tacc_trainer "
        "run, which\nrecords them in its checkpoint and policy; not given: the trainer's "
        "defaults.\n"
        "Exit codes: 0 done, 2 bad input, 1 a step failed (named), 130 interrupted.";
    return t;
  }();
  return tool;
}

const ToolFlags& sar_tool_flags() {
  static const ToolFlags tool{
      "tacc_sar",
      "The paper's search-and-rescue study (section V, Fig. 5): per budget, always-transmit ACBBA "
      "and\nTACC as agent processes on the realtime clock (tacc_launch), the allocation at the "
      "cut flown,\nthe table and the pictures.",
      {flag_required("scenario", "FILE", "the scenario file (JSON)"),
       flag_required("policy", "FILE", "TACC's gate policy"),
       flag_required("out", "DIR", "the study directory"),
       flag_value("budgets", "0.5,1", "the time budgets in seconds, each in (0, 3600]", "0.5,1"),
       flag_value("seed", "S", "the runs' seed (default: the scenario file's)"),
       flag_switch("quiet", "no progress lines")},
      "Exit codes: 0 done, 2 bad input, 1 a run failed (also a run that could not do its job; "
      "the\ntables are written and say so), 130 interrupted."};
  return tool;
}

}  // namespace tacc::launch
