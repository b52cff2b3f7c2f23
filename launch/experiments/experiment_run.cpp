#include "launch/experiments/experiment_run.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <map>
#include <sstream>

#include "agent/common/json_output.hpp"
#include "agent/common/log.hpp"
#include "agent/common/paths.hpp"
#include "agent/scenario/scenario.hpp"
#include "launch/experiments/comparison_writer.hpp"
#include "launch/process/processes.hpp"
#include "trainer/training/training_flags.hpp"

namespace tacc::launch {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::string quoted(const fs::path& p) {
  std::ostringstream s;
  s << p;
  return s.str();
}

}  // namespace

Result<ExperimentOptions> experiment_options(const Flags& flags) {
  if (!flags.has("scenario") || !flags.has("out"))
    return Error::invalid_argument("--scenario and --out are required");
  const bool smoke = flags.has("smoke");
  auto iterations = flags.get_int("iterations", smoke ? 3 : 70, 1, 1'000'000);
  auto episodes = flags.get_int("episodes-per-iteration", smoke ? 2 : 4, 1, 64);
  auto seed = flags.get_uint64("seed", 1);
  auto limit = flags.get_double("cost-limit-bytes", 150, 0, 1e9);
  auto threads = flags.get_int("threads", 2, 1, 256);
  if (auto e = first_error(iterations, episodes, seed, limit, threads))
    return Error::invalid_argument(*e);
  ExperimentOptions o;
  // Checked as tacc_trainer checks them, before any training starts.
  trainer::MocpoOptions learner;
  if (auto st = trainer::parse_learning_flags(flags, learner); !st) return st.error();
  for (const char* name : trainer::kLearningFlags)
    if (flags.has(name)) o.learning_args.insert(o.learning_args.end(),
                                                {std::string("--") + name, *flags.get(name)});
  o.eval_seeds = flags.get_or("eval-seeds", smoke ? "1-3" : "1-20");
  // Checked here, not after the training.
  if (auto r = flags.get_seed_range("eval-seeds", o.eval_seeds); !r) return r.error();
  o.reward = flags.get_or("reward", "conflicts");
  if (o.reward != "eq3" && o.reward != "conflicts")
    return Error::invalid_argument("--reward: must be eq3 or conflicts, got '" + o.reward + "'");
  auto methods = parse_methods(flags.get_or("methods", ""));
  if (!methods) return methods.error();
  o.methods = *methods;
  o.scenario = *flags.get("scenario");
  o.out = *flags.get("out");
  o.iterations = *iterations;
  o.episodes_per_iteration = *episodes;
  o.seed = *seed;
  o.cost_limit_bytes = *limit;
  o.threads = *threads;
  return o;
}

Result<std::unique_ptr<ExperimentRun>> ExperimentRun::create(const ExperimentOptions& options) {
  std::unique_ptr<ExperimentRun> run(new ExperimentRun());
  run->options_ = options;
  std::error_code ec;
  run->scenario_path_ = fs::absolute(options.scenario, ec);
  auto file = agent::load_scenario_file(run->scenario_path_.string());
  if (!file) return file.error();
  if (auto st = agent::validate_scenario(*file); !st)
    return Error{st.error().code, "invalid scenario:\n" + st.message()};
  run->scenario_name_ = file->name();
  run->out_ = fs::absolute(options.out, ec);
  for (const char* sub : {"train", "eval"}) {
    fs::create_directories(run->out_ / sub, ec);
    if (ec) return Error::io_error("cannot create " + quoted(run->out_) + ": " + ec.message());
  }
  return run;
}

void ExperimentRun::report(const std::string& line) const {
  if (options_.report)
    options_.report(line);
  else
    log::info("experiment", "%s", line.c_str());
}

double ExperimentRun::elapsed_s() const {
  return std::chrono::duration<double>(Clock::now() - t0_).count();
}

int ExperimentRun::run_step(const std::vector<std::string>& args, const fs::path& log) const {
  if (interrupted_ && interrupted_->load()) return -1;
  const int status = run_to_completion(args, log, interrupted_);
  return status >= 0 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

Status ExperimentRun::run(const std::atomic<int>* interrupted) {
  interrupted_ = interrupted;
  auto signalled = [&] { return interrupted && interrupted->load() != 0; };
  const std::vector<Method>& methods = options_.methods;
  const fs::path bin = options_.bin_dir.empty() ? tacc::self_dir() : options_.bin_dir;
  t0_ = Clock::now();
  std::map<std::string, double> train_seconds;
  char line[512];

  // Training, one method after another (each trainer uses both cores).
  for (size_t k = 0; k < methods.size() && !signalled(); ++k) {
    const Method& m = methods[k];
    const fs::path dir = out_ / "train" / m.name;
    std::error_code ec;
    fs::create_directories(dir, ec);
    std::vector<std::string> args{(bin / "tacc_trainer").string(),
                                  "--scenario",
                                  scenario_path_.string(),
                                  "--out",
                                  dir.string(),
                                  "--iterations",
                                  std::to_string(options_.iterations),
                                  "--episodes-per-iteration",
                                  std::to_string(options_.episodes_per_iteration),
                                  "--seed",
                                  std::to_string(options_.seed),
                                  "--reward",
                                  options_.reward,
                                  "--cost-limit-bytes",
                                  format_fixed(options_.cost_limit_bytes, 3),
                                  "--threads",
                                  std::to_string(options_.threads),
                                  "--force",  // each method is trained anew in its folder
                                  "--quiet"};
    args.insert(args.end(), options_.learning_args.begin(), options_.learning_args.end());
    args.insert(args.end(), m.trainer_flags.begin(), m.trainer_flags.end());
    double per = 0;
    for (const auto& [name, s] : train_seconds) per += s / train_seconds.size();
    std::snprintf(
        line, sizeof line, "[%zu/%zu] training %s (%lld x %lld episodes)%s", k + 1, methods.size(),
        m.name.c_str(), static_cast<long long>(options_.iterations),
        static_cast<long long>(options_.episodes_per_iteration),
        train_seconds.empty()
            ? ""
            : ("; about " + format_fixed(per * (methods.size() - k), 0) + " s of training left")
                  .c_str());
    report(line);
    const auto s0 = Clock::now();
    const int code = run_step(args, dir / "trainer.log");
    train_seconds[m.name] = std::chrono::duration<double>(Clock::now() - s0).count();
    if (signalled()) break;
    if (code != 0) {
      const std::string what = "training " + m.name + " failed (exit " + std::to_string(code) +
                               "); see " + quoted(dir / "trainer.log");
      report(what);
      return Error::unavailable(what);
    }
  }
  if (signalled()) return Error::interrupted("interrupted");

  // Evaluation on the held-out seeds. Learned gates twice: greedy (the more likely action, as
  // deployed) and sampled (as trained).
  struct EvalRun {
    std::string name, gate, method;
    bool greedy = false;
  };
  std::vector<EvalRun> gates{{"acbba", "acbba", "", false}, {"event", "event", "", false}};
  for (const Method& m : methods) {
    const std::string policy = "policy:" + (out_ / "train" / m.name / "policy.pb").string();
    gates.push_back({m.name, policy, m.name, true});
    gates.push_back({m.name + "-sampled", policy, m.name, false});
  }
  std::vector<ComparisonRow> rows;
  for (size_t k = 0; k < gates.size() && !signalled(); ++k) {
    const std::string& name = gates[k].name;
    const fs::path dir = out_ / "eval" / name;
    std::snprintf(line, sizeof line, "[%zu/%zu] evaluating %s on seeds %s (%.0f s so far)", k + 1,
                  gates.size(), name.c_str(), options_.eval_seeds.c_str(), elapsed_s());
    report(line);
    std::vector<std::string> eval_args{(bin / "tacc_eval").string(),
                                       "--scenario",
                                       scenario_path_.string(),
                                       "--gate",
                                       gates[k].gate,
                                       "--seeds",
                                       options_.eval_seeds,
                                       "--out",
                                       dir.string(),
                                       "--threads",
                                       std::to_string(options_.threads)};
    if (gates[k].greedy) eval_args.push_back("--greedy");
    const fs::path log = out_ / "eval" / (name + ".log");
    const int code = run_step(eval_args, log);
    if (signalled()) break;
    if (code != 0) {
      const std::string what =
          "evaluating " + name + " failed (exit " + std::to_string(code) + "); see " + quoted(log);
      report(what);
      return Error::unavailable(what);
    }
    ComparisonRow r;
    r.name = name;
    if (!read_json_file((dir / "summary.json").string(), &r.eval)) {
      const std::string what = quoted(dir / "summary.json") + " unreadable";
      report(what);
      return Error::unavailable(what);
    }
    if (train_seconds.count(gates[k].method)) r.train_s = train_seconds[gates[k].method];
    for (const Method& m : methods)
      if (m.name == gates[k].method) r.method = &m;
    rows.push_back(std::move(r));
  }
  if (signalled()) return Error::interrupted("interrupted");

  const ComparisonSetup setup{
      scenario_name_,      options_.iterations, options_.episodes_per_iteration, options_.seed,
      options_.eval_seeds, options_.reward,     options_.cost_limit_bytes};
  write_comparison(out_, setup, rows);
  write_curves_script(out_, setup, methods);
  // No shell: paths with spaces or quotes stay one argument.
  curves_ = run_step({"/usr/bin/gnuplot", (out_ / "curves.gp").string()}, out_ / "curves.log") == 0;
  return {};
}

}  // namespace tacc::launch
