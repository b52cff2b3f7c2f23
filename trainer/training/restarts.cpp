#include "trainer/training/restarts.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "agent/gate/gate_policy.hpp"
#include "agent/scenario/bounded_file.hpp"
#include "idl/policy.pb.h"
#include "trainer/env/inprocess.hpp"
#include "trainer/training/checkpoint.hpp"
#include "trainer/training/episode_source.hpp"
#include "trainer/training/run_files.hpp"
#include "trainer/training/run_settings.hpp"
#include "trainer/training/selection.hpp"

namespace tacc::trainer {
namespace {

namespace fs = std::filesystem;

// One restart's selected policy, judged again on the selection seeds.
struct Judged {
  int restart = 0;
  uint64_t seed = 0;
  bool has_best = false;
  idl::Policy file;  // the restart's best_policy.pb as stored, read once (has_best)
  // The best's version: the iteration it was chosen at.
  uint64_t iteration() const { return file.version(); }
  SelectionScore score;
  bool qualifies = false, within = false, chosen = false;
  double excess = 0.0;
};

std::string fixed(double v, int digits) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}


// A policy file read once, under GatePolicy::load's limits and checks: the policy, and its
// message as stored (an ensemble keeps its members verbatim; the version is the iteration).
struct PolicyFile {
  agent::GatePolicy policy;
  idl::Policy message;
};
Result<PolicyFile> read_policy(const fs::path& path) {
  auto bytes = agent::read_bounded_file(path.string(), agent::kMaxPolicyFileBytes, "policy");
  if (!bytes)  // too large is a corrupt policy file, as GatePolicy::load says
    return bytes.error().code == Code::kNotFound ? bytes.error()
                                                 : Error::corruption(bytes.error().message);
  auto policy = agent::GatePolicy::parse(*bytes);
  if (!policy) return policy.error().with_context(path.string());
  PolicyFile f{std::move(*policy), {}};
  f.message.ParseFromString(*bytes);  // parse() accepted these bytes
  return f;
}

Status write_restarts_csv(const fs::path& dir, const std::vector<Judged>& judged) {
  const fs::path path = dir / "restarts.csv", tmp = dir / "restarts.csv.tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << "restart,seed,iteration,convergence_frame,bytes_per_decision,converged_share,"
           "transmit_share,qualifies,within_reference,excess,chosen\n";
    for (const Judged& j : judged) {
      out << j.restart << "," << j.seed << "," << j.iteration() << ",";
      if (j.has_best)
        out << fixed(j.score.convergence_frame, 3) << ","
            << fixed(1000 * j.score.kb_per_decision, 4) << ","
            << fixed(j.score.converged_share, 4) << "," << fixed(j.score.transmit_share, 6)
            << "," << (j.qualifies ? 1 : 0) << "," << (j.within ? 1 : 0) << ","
            << fixed(j.excess, 6) << "," << (j.chosen ? 1 : 0) << "\n";
      else
        out << ",,,,,,,0\n";
    }
    if (!out.flush()) return Error::io_error(tmp.string() + ": cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return Error::io_error(path.string() + ": cannot write: " + ec.message());
  return {};
}

Status copy_best(const fs::path& from, const fs::path& dir) {
  const fs::path to = dir / "best_policy.pb", tmp = dir / "best_policy.pb.tmp";
  std::error_code ec;
  fs::copy_file(from, tmp, fs::copy_options::overwrite_existing, ec);
  if (!ec) fs::rename(tmp, to, ec);
  if (ec) return Error::io_error(to.string() + ": cannot write: " + ec.message());
  return {};
}


// The delivered policy, and what it is, for the note.
struct Delivered {
  agent::GatePolicy policy;
  std::string what;
};

// DIR/best_policy.pb as options.ensemble and options.news_fits say: the ensemble of every
// restart that kept a policy (restart order), or the chosen restart's policy; with the news-fits
// rule when asked. Written atomically.
Result<Delivered> deliver(const TrainingOptions& options, const std::string& command,
                          const fs::path& dir,
                          const std::vector<Judged>& judged, int chosen) {
  std::vector<idl::Policy> members;
  std::string names;
  uint64_t version = 0;
  for (const Judged& j : judged) {
    if (!j.has_best || (!options.ensemble && !j.chosen)) continue;
    members.push_back(j.file);
    names += (names.empty() ? "" : ", ") + std::to_string(j.restart);
    version = std::max(version, j.iteration());
  }
  // The rule is the ensemble's, not its members' (a member is a single network): the
  // restarts of --train-with-news-fits hold it in their own files.
  const bool rule = options.news_fits || options.train_news_fits;
  if (members.size() >= 2)
    for (idl::Policy& m : members)
      if (m.news_fits() && m.members_size() == 0) {
        auto single = agent::GatePolicy::from_proto(m);
        if (!single) return single.error().with_context("restarts " + names);
        m = single->with_news_fits(false).to_proto(m.version(), m.trained_by());
      }
  Result<agent::GatePolicy> policy = members.size() >= 2
                                         ? agent::GatePolicy::ensemble(members)
                                         : agent::GatePolicy::from_proto(members.front());
  if (!policy) return policy.error().with_context("restarts " + names);
  std::string what = members.size() >= 2
                         ? "the ensemble of restarts " + names + " of " +
                               std::to_string(judged.size())
                         : "restart " + names + " of " + std::to_string(judged.size());
  if (options.ensemble && members.size() < 2)
    what += " (the only one that kept a policy: no ensemble)";
  if (members.size() >= 2) policy->set_provenance(members.front().provenance());
  if (rule) {
    *policy = policy->with_news_fits(true);
    what += options.train_news_fits ? ", with the news-fits rule it was trained with"
                                    : ", with the news-fits rule";
  }
  const fs::path to = dir / "best_policy.pb", tmp = dir / "best_policy.pb.tmp";
  if (members.size() == 1 && (!rule || members.front().news_fits())) {  // the restart's file
    if (auto st = copy_best(restart_dir(dir, judged[chosen].restart) / "best_policy.pb", dir); !st)
      return st.error();
  } else {
    const std::string trained_by =
        members.size() == 1 ? members.front().trained_by() : command;
    if (auto st = policy->save(tmp.string(), version, trained_by); !st) return st.error();
    std::error_code ec;
    fs::rename(tmp, to, ec);
    if (ec) return Error::io_error(to.string() + ": cannot write: " + ec.message());
  }
  return Delivered{std::move(*policy), what};
}

}  // namespace

uint64_t restart_seed(uint64_t seed, int restarts, int r) {
  return static_cast<uint64_t>(restarts) * (seed - 1) + static_cast<uint64_t>(r);
}

fs::path restart_dir(const fs::path& dir, int r) { return dir / ("restart_" + std::to_string(r)); }

Result<int> restarts_in(const fs::path& dir) {
  std::error_code ec;
  int highest = 0, count = 0;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    const auto r = restart_folder_index(it->path().filename().string());
    if (!r || !it->is_directory()) continue;
    highest = std::max(highest, *r);
    ++count;
  }
  if (count != highest)
    return Error::invalid_argument(dir.string() + " holds restart folders with a gap (" +
                                   std::to_string(count) + " of restart_1..restart_" +
                                   std::to_string(highest) + ")");
  return count;
}

Result<int> restarts_to_run(const fs::path& dir, bool resume, int given, bool given_explicitly) {
  if (!resume) return given;
  auto found = restarts_in(dir);
  if (!found) return found.error();
  if (given_explicitly && *found != given && !(given == 1 && *found == 0))
    return Error::invalid_argument(
        "--resume: --restarts " + std::to_string(given) + " contradicts " + dir.string() +
        ", which holds " +
        (*found == 0 ? std::string("a single run") : std::to_string(*found) + " restarts"));
  return std::max(1, *found);
}

Status run_restarts(const TrainingOptions& given, int restarts, TrainingOutput output,
                    const std::atomic<bool>* stop) {
  const fs::path& dir = given.out_dir;
  if (restarts < 2 || restarts > kMaxRestarts)
    return Error::invalid_argument("--restarts: must be 2 to " + std::to_string(kMaxRestarts));
  if (!given.resume) {
    if (auto st = claim_run_folder(dir, given.force); !st) return st;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) return Error::io_error(dir.string() + ": cannot create: " + ec.message());
  }
  std::mutex lines;  // the restarts' notes and progress lines, one at a time
  auto say = [&](const std::function<void(const std::string&)>& to, const std::string& s) {
    if (!to) return;
    std::lock_guard<std::mutex> lock(lines);
    to(s);
  };
  // All at once, the threads shared out (a restart gets at least one): K restarts on T < K
  // cores take about K / T runs' time, not the ceil(K / T) rounds a pool of T would.
  const int threads_each = std::max(1, given.threads / restarts);

  // Resuming, a restart killed before its first checkpoint starts afresh with the settings of
  // the first restart that has one (a bare --resume gives none), and the seed of its place.
  std::optional<TrainingOptions> sibling;
  if (given.resume) {
    for (int r = 1; r <= restarts && !sibling; ++r) {
      std::error_code ec;
      const fs::path file = restart_dir(dir, r) / "checkpoint.pb";
      if (!fs::exists(file, ec)) continue;
      auto c = Checkpoint::load(file);
      if (!c) return c.error().with_context("restart " + std::to_string(r));
      TrainingOptions asked = given;
      asked.given_flags.erase("seed");  // each restart's own, checked when it is opened
      auto o = resumed_options(asked, *c);
      if (!o) return o.error().with_context("restart " + std::to_string(r));
      o->seed = c->proto().seed() - static_cast<uint64_t>(r - 1);  // restart 1's seed
      sibling = std::move(*o);
    }
    if (!sibling)
      return Error::invalid_argument(dir.string() + ": no restart has a checkpoint yet, so "
                                     "there is nothing to resume (--force starts afresh)");
  }

  std::vector<std::unique_ptr<TrainingRun>> runs;
  for (int r = 1; r <= restarts; ++r) {
    const std::string name = "restart " + std::to_string(r);
    std::error_code ec;
    // A restart killed before its first checkpoint has nothing to keep: it starts afresh.
    const bool afresh = given.resume && !fs::exists(restart_dir(dir, r) / "checkpoint.pb", ec);
    TrainingOptions o = afresh ? *sibling : given;
    o.out_dir = restart_dir(dir, r);
    o.seed = afresh ? sibling->seed + static_cast<uint64_t>(r - 1)
                    : restart_seed(given.seed, restarts, r);
    o.threads = threads_each;
    o.trained_by = given.trained_by + " (" + name + " of " + std::to_string(restarts) +
                   ": training seed " + std::to_string(o.seed) + ")";
    if (afresh) {
      o.resume = false;
      o.force = true;
      say(output.note, name + ": no checkpoint yet, starts afresh");
    }
    TrainingOutput mine;
    mine.note = [&, name](const std::string& s) { say(output.note, name + ": " + s); };
    if (output.progress)
      mine.progress = [&, name](const std::string& s) { say(output.progress, name + ": " + s); };
    auto run = TrainingRun::open(o, mine, stop);
    if (!run) return run.error().with_context(name);
    runs.push_back(std::move(*run));
  }

  std::vector<Status> done(runs.size());
  parallel_for(static_cast<int>(runs.size()), restarts, [&](int i) {
    const TrainingOptions& o = runs[i]->options();
    InProcessEpisodes source(runs[i]->episode_scenarios(), o.seed, o.threads, o.reward);
    done[i] = runs[i]->run(source);
  });
  for (size_t i = 0; i < done.size(); ++i)
    if (!done[i] && done[i].error().code == Code::kInterrupted)
      return Error::interrupted("interrupted; every restart checkpointed in " + dir.string() +
                                "/restart_r (--resume continues them)");
  for (size_t i = 0; i < done.size(); ++i)
    if (!done[i]) return done[i].error().with_context("restart " + std::to_string(i + 1));

  // Every restart's best judged again, on the first restart's selection settings (the same
  // seeds, rule and bound for all; a c_sup derived from the scenario is restart 1's).
  SelectionOptions so = runs.front()->selection_options();
  so.threads = std::max(1, given.threads);
  const EpisodeScenarios& scenarios = runs.front()->episode_scenarios();
  const SelectionScore reference =
      so.rule == SelectRule::kEventTstar ? event_score(scenarios, so) : SelectionScore{};
  BestCandidate best(so.cost_limit_kb, so.rule, reference, so.tolerance);
  std::vector<Judged> judged;
  int chosen = -1;
  for (int r = 1; r <= restarts; ++r) {
    Judged j;
    j.restart = r;
    j.seed = runs[r - 1]->options().seed;
    const fs::path file = restart_dir(dir, r) / "best_policy.pb";
    std::error_code ec;
    if (fs::exists(file, ec)) {
      auto read = read_policy(file);
      if (!read) return read.error().with_context("restart " + std::to_string(r));
      j.has_best = true;
      j.file = std::move(read->message);
      j.score = greedy_score(scenarios, read->policy, so);
      j.qualifies = best.candidate_qualifies(j.score);
      j.within = best.within_reference(j.score);
      j.excess = best.excess(j.score);
      if (best.offer(j.score)) chosen = r - 1;
    }
    judged.push_back(std::move(j));
  }
  // The options that shape the run are the checkpoint's on --resume: restart 1's.
  const TrainingOptions& settings = runs.front()->options();
  if (chosen >= 0) judged[chosen].chosen = true;
  if (chosen >= 0 && settings.ensemble)
    for (Judged& j : judged) j.chosen = j.has_best;
  if (auto st = write_restarts_csv(dir, judged); !st) return st;

  if (chosen < 0) {
    std::error_code ec;
    fs::remove(dir / "best_policy.pb", ec);
    say(output.note, "no restart kept a candidate (none converged on every selection seed), so "
                     "there is no " + (dir / "best_policy.pb").string() +
                     "; each restart's policy.pb is its final iterate, not a selected policy");
    return {};
  }
  auto delivered = deliver(settings, given.trained_by, dir, judged, chosen);
  if (!delivered) return delivered.error();
  // The best restart's score, or the delivered gate's own when it is not that file.
  const Judged& w = judged[chosen];
  const bool own = settings.ensemble || settings.news_fits;
  const SelectionScore score = own ? greedy_score(scenarios, delivered->policy, so) : w.score;
  const std::string from =
      settings.ensemble ? delivered->what
                        : delivered->what + ", training seed " + std::to_string(w.seed) +
                              ", iteration " + std::to_string(w.iteration());
  say(output.note, "policy to use: " + (dir / "best_policy.pb").string() + " (" + from +
                       ": t* " + fixed(score.convergence_frame, 1) + ", " +
                       fixed(1000 * score.kb_per_decision, 1) +
                       " B per decision on the selection seeds; " +
                       (dir / "restarts.csv").string() + " compares the restarts)");
  if (so.rule == SelectRule::kEventTstar && !best.within_reference(score)) {
    if (own) {
      // Where: the selection seeds beyond the bound, and by how much at most.
      int beyond = 0;
      double most = 0.0;
      const auto& ref = reference.convergence_frames;
      for (size_t d = 0; d < ref.size() && d < score.convergence_frames.size(); ++d) {
        const double over = score.convergence_frames[d] - so.tolerance.bound(ref[d]);
        if (over > 0) ++beyond, most = std::max(most, over);
      }
      say(output.note, "warning: the delivered policy is beyond the event gate's bound "
                       "(--select-tolerance) on " + std::to_string(beyond) + " of " +
                       std::to_string(ref.size()) + " selection seeds, by at most " +
                       fixed(most, 1) + " frames");
    } else {
      say(output.note, "warning: no restart's policy was within the event gate's t* on the "
                       "selection seeds (--select-tolerance); the one least beyond it is kept");
    }
  }
  if (score.transmit_share <= 0)
    say(output.note, "warning: the delivered policy never transmits on the selection seeds");
  return {};
}

}  // namespace tacc::trainer
