// tacc_experiment: the paper's comparison (Fig. 4) from our own runs. Trains every method on the
// scenario with the same budget (iterations x episodes per iteration) and seed, evaluates each
// policy and the untrained references on held-out seeds, and writes
//   DIR/comparison.csv, DIR/comparison.json, DIR/comparison.md  (value +- 95% CI and % vs ACBBA)
//   DIR/curves.png (+ curves.gp, the gnuplot script)           training curves per method
//   DIR/train/<method>/  (tacc_trainer's run), DIR/eval/<method>/summary.json (tacc_eval's)
//   tacc_experiment --scenario FILE --out DIR [--iterations N] [--episodes-per-iteration E]
//                   [--seed S] [--eval-seeds A-B] [--methods a,b,...] [--reward eq3|conflicts]
//                   [--cost-limit-bytes B] [--smoke]
// --smoke: 3 iterations x 2 episodes, evaluation on seeds 1-3 (minutes, for a check of the
// pipeline). Methods: mocpo macpo hatrpo a2po mocpo-padding mocpo-discarding mocpo-unconstrained;
// the references acbba (always-transmit) and event are always evaluated. Each learned gate is
// evaluated greedily (row <method>: the more likely action, as deployed) and sampled (row
// <method>-sampled: as it was trained).
// Exit codes: 0 done, 2 bad input, 1 a step failed (named), 130 interrupted.
#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

#include "agent/common/cli_flags.hpp"
#include "agent/common/json_output.hpp"
#include "agent/common/paths.hpp"
#include "agent/scenario/scenario.hpp"
#include "idl/eval_summary.pb.h"
#include "launch/process/processes.hpp"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::atomic<int> g_signal{0};
void on_signal(int sig) { g_signal = sig; }

int usage_error(const std::string& what) {
  std::cerr << "tacc_experiment: " << what
            << "\nusage: tacc_experiment --scenario FILE --out DIR [--iterations N] "
               "[--episodes-per-iteration E] [--seed S]\n"
               "         [--eval-seeds A-B] [--methods a,b,...] [--reward eq3|conflicts] "
               "[--cost-limit-bytes B] [--smoke]\n";
  return 2;
}

struct Method {
  std::string name;
  std::vector<std::string> trainer_flags;
  // The paper's Fig. 4 / section IV figures, % vs ACBBA (NaN: not reported).
  double paper_conflicts, paper_overhead, paper_convergence;
};

constexpr double kNa = std::numeric_limits<double>::quiet_NaN();

const std::vector<Method>& all_methods() {
  static const std::vector<Method> m{
      {"mocpo", {"--algorithm", "mocpo"}, -28.13, -81.44, -84.61},
      {"macpo", {"--algorithm", "macpo"}, 520.77, kNa, kNa},
      // "HATRPO incurs significant communication overhead without reducing the conflict rate
      // (+17.69% vs. ACBBA)": which of the two the figure belongs to the text leaves open.
      {"hatrpo", {"--algorithm", "hatrpo"}, 17.69, kNa, kNa},
      {"a2po", {"--algorithm", "a2po"}, 2.59, -36.59, -40.49},
      {"mocpo-padding", {"--aggregation", "pad"}, (2.27 - 2.31) / 2.31 * 100, -29.03, -30.14},
      {"mocpo-discarding",
       {"--aggregation", "discard"},
       (1.95 - 2.31) / 2.31 * 100,
       -36.59,
       -36.30},
      {"mocpo-unconstrained", {"--unconstrained"}, 625.54, -89.51, -88.03},
  };
  return m;
}

// Runs a child to completion (stdout and stderr to `log`); its exit code, or -1. The trainer
// checkpoints on the SIGINT a signal to us forwards.
int run_child(const std::vector<std::string>& args, const fs::path& log) {
  if (g_signal) return -1;
  const int status = tacc::launch::run_to_completion(args, log, &g_signal);
  return status >= 0 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string fmt(double v, int prec) {
  if (std::isnan(v)) return "";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

std::string pct(double v) {
  if (std::isnan(v)) return "n/r";
  char b[32];
  std::snprintf(b, sizeof b, "%+.1f%%", v);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tacc;
  auto flags = Flags::parse(argc, argv,
                            {"scenario", "out", "iterations", "episodes-per-iteration", "seed",
                             "eval-seeds", "methods", "reward", "cost-limit-bytes"},
                            {"smoke"});
  if (!flags) return usage_error(flags.error().message);
  if (!flags->has("scenario") || !flags->has("out"))
    return usage_error("--scenario and --out are required");
  const bool smoke = flags->has("smoke");
  auto iterations = flags->get_int("iterations", smoke ? 3 : 70, 1, 1'000'000);
  auto episodes = flags->get_int("episodes-per-iteration", smoke ? 2 : 4, 1, 64);
  auto seed = flags->get_uint64("seed", 1);
  auto limit = flags->get_double("cost-limit-bytes", 150, 0, 1e9);
  if (auto e = first_error(iterations, episodes, seed, limit)) return usage_error(*e);
  const std::string eval_seeds = flags->get_or("eval-seeds", smoke ? "1-3" : "1-20");
  // Checked here, not after the training.
  if (auto r = flags->get_seed_range("eval-seeds", eval_seeds); !r)
    return usage_error(r.error().message);
  const std::string reward = flags->get_or("reward", "conflicts");
  if (reward != "eq3" && reward != "conflicts")
    return usage_error("--reward: must be eq3 or conflicts, got '" + reward + "'");
  std::vector<Method> methods;
  {
    std::string list = flags->get_or("methods", "");
    if (list.empty())
      methods = all_methods();
    else {
      std::stringstream ss(list);
      std::string name;
      while (std::getline(ss, name, ',')) {
        auto it = std::find_if(all_methods().begin(), all_methods().end(),
                               [&](const Method& m) { return m.name == name; });
        if (it == all_methods().end())
          return usage_error("--methods: unknown method '" + name + "'");
        methods.push_back(*it);
      }
    }
  }
  const fs::path scenario = fs::absolute(*flags->get("scenario"));
  auto file = agent::load_scenario_file(scenario.string());
  if (!file) {
    std::cerr << "tacc_experiment: " << file.error().message << "\n";
    return 2;
  }
  if (auto st = agent::validate_scenario(*file); !st) {
    std::cerr << "tacc_experiment: invalid scenario:\n" << st.message() << "\n";
    return 2;
  }
  const fs::path out = fs::absolute(*flags->get("out"));
  std::error_code ec;
  fs::create_directories(out / "train", ec);
  fs::create_directories(out / "eval", ec);
  if (ec) {
    std::cerr << "tacc_experiment: cannot create " << out << ": " << ec.message() << "\n";
    return 1;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  const fs::path bin = tacc::self_dir();
  const auto t0 = Clock::now();
  std::map<std::string, double> train_seconds;
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };

  // Training, one method after another (each trainer uses both cores).
  for (size_t k = 0; k < methods.size() && !g_signal; ++k) {
    const Method& m = methods[k];
    const fs::path dir = out / "train" / m.name;
    fs::create_directories(dir, ec);
    std::vector<std::string> args{(bin / "tacc_trainer").string(),
                                  "--scenario",
                                  scenario.string(),
                                  "--out",
                                  dir.string(),
                                  "--iterations",
                                  std::to_string(*iterations),
                                  "--episodes-per-iteration",
                                  std::to_string(*episodes),
                                  "--seed",
                                  std::to_string(*seed),
                                  "--reward",
                                  reward,
                                  "--cost-limit-bytes",
                                  fmt(*limit, 3),
                                  "--quiet"};
    args.insert(args.end(), m.trainer_flags.begin(), m.trainer_flags.end());
    double per = 0;
    for (const auto& [name, s] : train_seconds) per += s / train_seconds.size();
    std::fprintf(
        stderr, "tacc_experiment: [%zu/%zu] training %s (%lld x %lld episodes)%s\n", k + 1,
        methods.size(), m.name.c_str(), static_cast<long long>(*iterations),
        static_cast<long long>(*episodes),
        train_seconds.empty()
            ? ""
            : ("; about " + fmt(per * (methods.size() - k), 0) + " s of training left").c_str());
    const auto s0 = Clock::now();
    const int code = run_child(args, dir / "trainer.log");
    train_seconds[m.name] = std::chrono::duration<double>(Clock::now() - s0).count();
    if (g_signal) break;
    if (code != 0) {
      std::cerr << "tacc_experiment: training " << m.name << " failed (exit " << code << "); see "
                << (dir / "trainer.log") << "\n";
      return 1;
    }
  }
  if (g_signal) return 130;

  // Evaluation on the held-out seeds.
  struct Row {
    std::string name;
    idl::EvalSummary eval;
    double train_s = kNa;
    const Method* method = nullptr;
  };
  std::vector<Row> rows;
  // Learned gates twice: greedy (the more likely action, as deployed) and sampled (as trained).
  struct EvalRun {
    std::string name, gate, method;
    bool greedy = false;
  };
  std::vector<EvalRun> gates{{"acbba", "acbba", "", false}, {"event", "event", "", false}};
  for (const Method& m : methods) {
    const std::string policy = "policy:" + (out / "train" / m.name / "policy.pb").string();
    gates.push_back({m.name, policy, m.name, true});
    gates.push_back({m.name + "-sampled", policy, m.name, false});
  }
  for (size_t k = 0; k < gates.size() && !g_signal; ++k) {
    const std::string& name = gates[k].name;
    const fs::path dir = out / "eval" / name;
    std::fprintf(stderr, "tacc_experiment: [%zu/%zu] evaluating %s on seeds %s (%.0f s so far)\n",
                 k + 1, gates.size(), name.c_str(), eval_seeds.c_str(), elapsed());
    std::vector<std::string> eval_args{(bin / "tacc_eval").string(),
                                       "--scenario",
                                       scenario.string(),
                                       "--gate",
                                       gates[k].gate,
                                       "--seeds",
                                       eval_seeds,
                                       "--out",
                                       dir.string()};
    if (gates[k].greedy) eval_args.push_back("--greedy");
    const int code = run_child(eval_args, out / "eval" / (name + ".log"));
    if (g_signal) break;
    if (code != 0) {
      std::cerr << "tacc_experiment: evaluating " << name << " failed (exit " << code << "); see "
                << (out / "eval" / (name + ".log")) << "\n";
      return 1;
    }
    Row r;
    r.name = name;
    if (!read_json_file((dir / "summary.json").string(), &r.eval)) {
      std::cerr << "tacc_experiment: " << (dir / "summary.json") << " unreadable\n";
      return 1;
    }
    if (train_seconds.count(gates[k].method)) r.train_s = train_seconds[gates[k].method];
    for (const Method& m : methods)
      if (m.name == gates[k].method) r.method = &m;
    rows.push_back(std::move(r));
  }
  if (g_signal) return 130;

  // The comparison: CSV, JSON, Markdown.
  {
    std::ofstream csv(out / "comparison.csv");
    csv << "method,conflict_ratio_mean,conflict_ratio_ci95,conflict_ratio_vs_acbba_pct,"
           "conflict_ratio_end,overhead_bytes_per_frame,overhead_ci95,overhead_vs_acbba_pct,"
           "convergence_frames,convergence_frames_ci95,convergence_ms,convergence_ms_ci95,"
           "convergence_vs_acbba_pct,converged_episodes,episodes,train_s,paper_conflicts_pct,"
           "paper_overhead_pct,paper_convergence_pct\n";
    for (const Row& r : rows) {
      const auto& e = r.eval;
      csv << r.name << "," << fmt(e.mean_conflict_ratio().mean(), 6) << ","
          << fmt(e.mean_conflict_ratio().ci95(), 6) << ","
          << fmt(e.mean_conflict_ratio().change_vs_acbba_pct(), 2) << ","
          << fmt(e.conflict_ratio().mean(), 6) << "," << fmt(e.overhead_bytes_per_frame().mean(), 2)
          << "," << fmt(e.overhead_bytes_per_frame().ci95(), 2) << ","
          << fmt(e.overhead_bytes_per_frame().change_vs_acbba_pct(), 2) << ","
          << fmt(e.convergence_frames().mean(), 2) << "," << fmt(e.convergence_frames().ci95(), 2)
          << "," << fmt(e.convergence_ms().mean(), 1) << "," << fmt(e.convergence_ms().ci95(), 1)
          << "," << fmt(e.convergence_frames().change_vs_acbba_pct(), 2) << ","
          << e.converged_episodes() << "," << e.episodes() << "," << fmt(r.train_s, 1) << ","
          << (r.method ? fmt(r.method->paper_conflicts, 2) : "") << ","
          << (r.method ? fmt(r.method->paper_overhead, 2) : "") << ","
          << (r.method ? fmt(r.method->paper_convergence, 2) : "") << "\n";
    }
  }
  {
    std::string json = "{\n  \"scenario\": \"" + file->name() +
                       "\",\n  \"iterations\": " + std::to_string(*iterations) +
                       ",\n  \"episodes_per_iteration\": " + std::to_string(*episodes) +
                       ",\n  \"seed\": " + std::to_string(*seed) + ",\n  \"eval_seeds\": \"" +
                       eval_seeds + "\",\n  \"reward\": \"" + reward + "\",\n  \"rows\": [\n";
    for (size_t i = 0; i < rows.size(); ++i) {
      std::string e = to_json_file_text(rows[i].eval);
      while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
      json += "    {\"method\": \"" + rows[i].name + "\", \"train_s\": " +
              (std::isnan(rows[i].train_s) ? std::string("null") : fmt(rows[i].train_s, 1)) +
              ", \"eval\": " + e + "}" + (i + 1 < rows.size() ? "," : "") + "\n";
    }
    json += "  ]\n}\n";
    std::ofstream(out / "comparison.json") << json;
  }
  {
    std::ofstream md(out / "comparison.md");
    md << "# " << file->name() << ": " << *iterations << " iterations x " << *episodes
       << " episodes per method (seed " << *seed << ", reward " << reward
       << "), evaluated on seeds " << eval_seeds << "\n\n"
       << "Values: mean +- 95% CI over the evaluation seeds; in brackets the change vs ACBBA "
          "(always-transmit); paper: the paper's change vs ACBBA (n/r: not reported). Learned "
          "gates greedy (<method>) and sampled (<method>-sampled).\n\n"
       << "| method | conflict ratio (mean over episode) | overhead (B/frame) | convergence "
          "(frames) | convergence (ms) | conflict-free | paper conflicts / overhead / "
          "convergence |\n|---|---|---|---|---|---|---|\n";
    for (const Row& r : rows) {
      const auto& e = r.eval;
      md << "| " << r.name << " | " << fmt(e.mean_conflict_ratio().mean(), 4) << " +- "
         << fmt(e.mean_conflict_ratio().ci95(), 4) << " ("
         << pct(e.mean_conflict_ratio().change_vs_acbba_pct()) << ") | "
         << fmt(e.overhead_bytes_per_frame().mean(), 0) << " +- "
         << fmt(e.overhead_bytes_per_frame().ci95(), 0) << " ("
         << pct(e.overhead_bytes_per_frame().change_vs_acbba_pct()) << ") | "
         << fmt(e.convergence_frames().mean(), 1) << " +- " << fmt(e.convergence_frames().ci95(), 1)
         << " (" << pct(e.convergence_frames().change_vs_acbba_pct()) << ") | "
         << fmt(e.convergence_ms().mean(), 0) << " +- " << fmt(e.convergence_ms().ci95(), 0)
         << " | " << e.converged_episodes() << "/" << e.episodes() << " | "
         << (r.method ? pct(r.method->paper_conflicts) + " / " + pct(r.method->paper_overhead) +
                            " / " + pct(r.method->paper_convergence)
                      : std::string(r.name == "acbba" ? "(reference)" : ""))
         << " |\n";
    }
  }
  // Training curves, in the manner of Fig. 4: conflicts, overhead and convergence per iteration.
  {
    std::ofstream gp(out / "curves.gp");
    gp << "# gnuplot " << (out / "curves.gp").string() << "\n"
       << "set terminal pngcairo size 1500,450 font 'sans,10' noenhanced\n"
       << "set output '" << (out / "curves.png").string() << "'\n"
       << "set datafile separator ','\nset key outside bottom center horizontal\n"
       << "set multiplot layout 1,3 title '" << file->name() << ": training curves'\n"
       << "set xlabel 'iteration'\n";
    // Panel 1: the episode reward; with --reward conflicts it is minus the conflicts summed over
    // the episode's frames (the end-of-episode ratio is 0 once episodes converge).
    const std::string reward_title = reward == "conflicts"
                                         ? "episode reward = -(conflicts summed over frames)"
                                         : "episode reward (eq. 3)";
    const char* panels[][2] = {{"4", reward_title.c_str()},
                               {"6", "overhead (bytes/frame)"},
                               {"7", "convergence time t* (frames)"}};
    for (const auto& p : panels) {
      gp << "set title '" << p[1] << "'\nplot ";
      for (size_t i = 0; i < methods.size(); ++i)
        gp << (i ? ", " : "") << "'" << (out / "train" / methods[i].name / "training.csv").string()
           << "' using 1:" << p[0] << " with lines title '" << methods[i].name << "'";
      gp << "\n";
    }
    gp << "unset multiplot\n";
  }
  // No shell: paths with spaces or quotes stay one argument.
  const int plotted =
      run_child({"/usr/bin/gnuplot", (out / "curves.gp").string()}, out / "curves.log");
  std::ifstream md(out / "comparison.md");
  std::cout << md.rdbuf();
  std::fprintf(stderr, "tacc_experiment: done in %.0f s; %s/comparison.{csv,json,md}%s\n",
               elapsed(), out.c_str(),
               plotted == 0 ? ", curves.png"
                            : " (curves.png not drawn: gnuplot missing or failed, see curves.log)");
  return 0;
}
