#include "launch/experiments/sar_study.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <utility>

#include "agent/common/json_output.hpp"
#include "agent/common/log.hpp"
#include "agent/common/paths.hpp"
#include "agent/common/version.hpp"
#include "agent/node/agent_node.hpp"
#include "idl/run_summary.pb.h"
#include "launch/experiments/sar_pictures.hpp"
#include "launch/experiments/sar_report.hpp"
#include "launch/process/processes.hpp"

namespace tacc::launch {

namespace fs = std::filesystem;

namespace {

std::string quoted(const fs::path& p) {
  std::ostringstream s;
  s << p;
  return s.str();
}

}  // namespace

Result<std::vector<double>> parse_budgets(const std::string& list) {
  std::vector<double> budgets;
  for (const std::string& item : split_list(list)) {
    char* end = nullptr;
    const double b = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0' || !(b > 0 && b <= 3600))
      return Error::invalid_argument(
          "--budgets: each budget must be a number of seconds in (0, 3600], got '" + item + "'");
    budgets.push_back(b);
  }
  if (budgets.empty()) return Error::invalid_argument("--budgets: empty");
  return budgets;
}

Result<SarOptions> sar_options(const Flags& flags) {
  for (const char* f : {"scenario", "policy", "out"})
    if (!flags.has(f)) return Error::invalid_argument(std::string("--") + f + " is required");
  SarOptions o;
  auto budgets = parse_budgets(flags.get_or("budgets", "0.5,1"));
  if (!budgets) return budgets.error();
  o.budgets = *budgets;
  if (flags.has("seed")) {
    auto seed = flags.get_uint64("seed", 0);
    if (!seed) return seed.error();
    o.seed = *seed;
  }
  o.scenario = *flags.get("scenario");
  o.policy = *flags.get("policy");
  o.out = *flags.get("out");
  o.quiet = flags.has("quiet");
  return o;
}

Result<std::unique_ptr<SarStudy>> SarStudy::create(const SarOptions& options) {
  std::unique_ptr<SarStudy> study(new SarStudy());
  study->options_ = options;
  std::error_code ec;
  study->scenario_path_ = fs::absolute(options.scenario, ec);
  auto file = agent::load_scenario_file(study->scenario_path_.string());
  if (!file) return file.error();
  study->seed_ = options.seed.value_or(file->seed());
  auto s = agent::resolve_scenario(*file, study->seed_);
  if (!s) return Error{s.error().code, "invalid scenario:\n" + s.error().message};
  study->scenario_ = std::move(*s);
  study->policy_ = fs::absolute(options.policy, ec);
  if (auto g = agent::parse_gate("policy:" + study->policy_.string()); !g) return g.error();
  study->out_ = fs::absolute(options.out, ec);
  fs::create_directories(study->out_, ec);
  if (ec) return Error::io_error("cannot create " + quoted(study->out_) + ": " + ec.message());
  return study;
}

std::string SarStudy::provenance_line() const {
  return "tacc_sar " + tool_version() +
         (options_.command_line.empty() ? "" : ": `" + options_.command_line + "`");
}

void SarStudy::report(const std::string& line) const {
  if (options_.report)
    options_.report(line);
  else
    log::info("sar", "%s", line.c_str());
}

Status SarStudy::run(const std::atomic<int>* interrupted) {
  auto signalled = [&] { return interrupted && interrupted->load() != 0; };
  const double frame_s = scenario_.channel.frame_duration_s();
  const fs::path bin = options_.bin_dir.empty() ? tacc::self_dir() : options_.bin_dir;
  const std::vector<std::pair<std::string, std::string>> gates{
      {"acbba", "acbba"}, {"tacc", "policy:" + policy_.string()}};
  if (!options_.command_line.empty()) announce_launcher(options_.command_line);

  for (double b : options_.budgets)
    for (const auto& [name, gate] : gates) {
      if (signalled()) return Error::interrupted("interrupted");
      const int frames = std::max(1, static_cast<int>(std::floor(b / frame_s + 1e-9)));
      const std::string run_name = name + "_" + budget_name(b) + "s";
      const fs::path dir = out_ / run_name;
      if (!options_.quiet) {
        char line[256];
        std::snprintf(line, sizeof line,
                      "%s, budget %s s (%d frames of %.2f ms), realtime, %d agent processes",
                      name.c_str(), budget_name(b).c_str(), frames, 1e3 * frame_s,
                      scenario_.num_agents());
        report(line);
      }
      const int status = run_to_completion(
          {(bin / "tacc_launch").string(), "--scenario", scenario_path_.string(), "--out",
           dir.string(), "--clock", "realtime", "--nodes", "process", "--frames",
           std::to_string(frames), "--seed", std::to_string(seed_), "--gate", gate, "--quiet"},
          out_ / (run_name + ".log"), interrupted);
      if (status < 0) return Error::unavailable("cannot start tacc_launch");  // spawn said why
      if (signalled()) return Error::interrupted("interrupted");
      idl::RunSummary sum;
      // Exit code 1 with a summary that says `failed` (every node lost, the realtime clock fell
      // behind) or names nodes that never connected (the swarm did not start): it is reported
      // as such and the study goes on.
      const bool judged = WIFEXITED(status) && WEXITSTATUS(status) == 1 &&
                          read_json_file((dir / "summary.json").string(), &sum) &&
                          (sum.failed() || sum.never_connected_size() > 0);
      if (!judged && (!WIFEXITED(status) || WEXITSTATUS(status) != 0)) {
        const std::string what = "the " + name + " run for " + budget_name(b) + " s failed (" +
                                 describe_status(status) + "); see " + quoted(dir);
        report(what);
        return Error::unavailable(what);
      }
      if (!judged && !read_json_file((dir / "summary.json").string(), &sum)) {
        const std::string what = quoted(dir / "summary.json") + " unreadable";
        report(what);
        return Error::unavailable(what);
      }
      SarOutcome o = fly_allocation(scenario_, sum, b);
      o.gate = name;
      o.budget_s = b;
      o.frames = frames;
      if (!o.valid) {
        report("the " + name + " run for " + budget_name(b) + " s is " +
               (o.failed ? "not a result (failed)" : "invalid") + ":");
        for (const auto& r : o.invalid_reasons) report("  " + r);
      }
      outcomes_.push_back(std::move(o));
    }

  markdown_ = write_sar_tables(out_, scenario_, seed_, outcomes_, provenance_line());
  pictures_ = true;
  const int failed = static_cast<int>(std::count_if(outcomes_.begin(), outcomes_.end(),
                                                    [](const SarOutcome& o) { return o.failed; }));
  for (double b : options_.budgets) {
    std::vector<const SarOutcome*> runs;
    for (const SarOutcome& o : outcomes_)
      if (o.budget_s == b) runs.push_back(&o);
    write_sar_pictures(scenario_, out_, b, runs);
    // No shell: paths with spaces or quotes stay one argument.
    const int st = run_to_completion({"/usr/bin/gnuplot", pictures_script(out_, b).string()},
                                     out_ / "pictures.log");
    pictures_ &= st >= 0 && WIFEXITED(st) && WEXITSTATUS(st) == 0;
  }
  if (failed > 0) {
    const std::string what = std::to_string(failed) + " of " + std::to_string(outcomes_.size()) +
                             " runs failed and are not results (see sar.md)";
    report(what);
    return Error::unavailable(what);
  }
  return {};
}

}  // namespace tacc::launch
