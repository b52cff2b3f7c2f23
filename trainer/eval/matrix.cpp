#include "trainer/eval/matrix.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sstream>

#include "agent/common/json_output.hpp"
#include "agent/scenario/scenario.hpp"
#include "channel_emulator/record/run_output.hpp"
#include "trainer/env/inprocess.hpp"
#include "trainer/eval/statistics.hpp"

namespace tacc::trainer {
namespace {

namespace fs = std::filesystem;

std::string resolve(const fs::path& base, const std::string& file) {
  const fs::path p(file);
  return p.is_absolute() ? file : (base / p).lexically_normal().string();
}

Result<std::pair<uint64_t, uint64_t>> parse_seeds(const std::string& text) {
  const auto bad = [&] {
    return Error::invalid_argument(
        "seeds: must be A-B with 1 <= A <= B, at most 100000 seeds, got '" + text + "'");
  };
  const auto dash = text.find('-');
  if (dash == std::string::npos || dash == 0 || dash + 1 == text.size() || dash > 18 ||
      text.size() - dash > 19)
    return bad();
  for (size_t i = 0; i < text.size(); ++i)
    if (i != dash && !std::isdigit(static_cast<unsigned char>(text[i]))) return bad();
  const uint64_t a = std::stoull(text.substr(0, dash));
  const uint64_t b = std::stoull(text.substr(dash + 1));
  if (a < 1 || a > b || b - a >= 100000) return bad();
  return std::make_pair(a, b);
}

Result<MatrixGate> gate_of(const std::string& name, const fs::path& base, bool sampled) {
  std::string spec = name == "acbba" ? "full" : name;
  // "news-fits:GATE": GATE, a policy or an ensemble, with the news-fits rule
  // (GatePolicy::with_news_fits).
  const bool news_fits = spec.rfind("news-fits:", 0) == 0;
  if (news_fits) spec = spec.substr(10);
  // "ensemble:FILE,FILE,...": the ensemble of those single policy files (GatePolicy::ensemble);
  // not combined with ablate: or threshold:.
  if (spec.rfind("ensemble:", 0) == 0) {
    std::vector<idl::Policy> members;
    std::stringstream list(spec.substr(9));
    for (std::string file; std::getline(list, file, ',');) {
      auto p = agent::GatePolicy::load(resolve(base, file));
      if (!p) return p.error().with_context("'" + name + "'");
      members.push_back(p->to_proto());
    }
    auto e = agent::GatePolicy::ensemble(members);
    if (!e) return e.error().with_context("'" + name + "'");
    agent::GateOptions g;
    g.kind = agent::GateKind::kPolicy;
    g.policy = std::make_shared<const agent::GatePolicy>(e->with_news_fits(news_fits));
    g.greedy = !sampled;
    return MatrixGate{name, g};
  }
  // "ablate:FEATURE:policy:FILE": the policy with one feature cut off
  // (GatePolicy::without_feature).
  std::string ablated;
  if (spec.rfind("ablate:", 0) == 0) {
    const size_t colon = spec.find(':', 7);
    if (colon == std::string::npos || spec.compare(colon + 1, 7, "policy:") != 0)
      return Error::invalid_argument("'" + name + "': must be ablate:FEATURE:policy:FILE");
    ablated = spec.substr(7, colon - 7);
    spec = spec.substr(colon + 1);
  }
  // "threshold:T:policy:FILE": the policy whose greedy rule transmits iff P(transmit) > T
  // (GatePolicy::with_greedy_threshold); not combined with ablate:.
  double threshold = 0.5;
  if (spec.rfind("threshold:", 0) == 0) {
    const size_t colon = spec.find(':', 10);
    const std::string t = colon == std::string::npos ? "" : spec.substr(10, colon - 10);
    char* end = nullptr;
    threshold = t.empty() ? 0.0 : std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size() || !(threshold > 0.0 && threshold < 1.0) ||
        spec.compare(colon + 1, 7, "policy:") != 0)
      return Error::invalid_argument("'" + name +
                                     "': must be threshold:T:policy:FILE, T in (0, 1)");
    spec = spec.substr(colon + 1);
  }
  if (spec.rfind("policy:", 0) == 0) spec = "policy:" + resolve(base, spec.substr(7));
  if (spec == "policy:topic") return Error::invalid_argument("policy:topic needs the trainer");
  auto g = agent::parse_gate(spec);
  if (!g) return g.error();
  if (!ablated.empty()) {
    const auto& names = agent::feature_names(g->policy->feature_set());
    const auto at = std::find(names.begin(), names.end(), ablated);
    if (at == names.end())
      return Error::invalid_argument("'" + name + "': the policy has no feature '" + ablated + "'");
    g->policy = std::make_shared<const agent::GatePolicy>(
        g->policy->without_feature(static_cast<int>(at - names.begin())));
  }
  if (threshold != 0.5)  // 0.5 is the policy as it is: no copy
    g->policy =
        std::make_shared<const agent::GatePolicy>(g->policy->with_greedy_threshold(threshold));
  if (news_fits) {
    if (g->kind != agent::GateKind::kPolicy)
      return Error::invalid_argument("'" + name + "': news-fits: is a policy's rule "
                                     "(news-fits:policy:FILE or news-fits:ensemble:FILE,...)");
    g->policy = std::make_shared<const agent::GatePolicy>(g->policy->with_news_fits(true));
  }
  MatrixGate out{name, *g};
  out.gate.greedy = !sampled;
  return out;
}

// Per-seed values of one (variant, gate) and the references on the same seeds.
struct Cell {
  std::vector<double> tstar, bytes, conflicts;
  // B/frame before t* and from t* on, of the episodes with frames in that phase
  // (EpisodeOutcome::bytes_before_convergence).
  std::vector<double> before, after;
  std::vector<uint64_t> censored;
  int converged = 0;
};

// B/frame over frames 1 to t* - 1 (every frame of a censored episode) and over t* to the end;
// -1 when the phase has no frame.
double before_convergence(const EpisodeOutcome& e) {
  const int frames = e.converged ? e.convergence_frame - 1 : e.frames;
  return frames > 0 ? static_cast<double>(e.bytes_before_convergence) / frames : -1.0;
}
double after_convergence(const EpisodeOutcome& e) {
  const int frames = e.converged ? e.frames - e.convergence_frame + 1 : 0;
  return frames > 0 ? static_cast<double>(e.bytes_after_convergence) / frames : -1.0;
}

Cell cell_of(const std::vector<EpisodeOutcome>& outcomes, size_t first, int n, uint64_t seed0) {
  Cell c;
  for (int i = 0; i < n; ++i) {
    const EpisodeOutcome& e = outcomes[first + i];
    c.tstar.push_back(e.convergence_frame);
    c.bytes.push_back(e.bytes_per_frame);
    c.conflicts.push_back(e.mean_conflict_ratio);
    if (const double b = before_convergence(e); b >= 0) c.before.push_back(b);
    if (const double a = after_convergence(e); a >= 0) c.after.push_back(a);
    if (e.converged)
      ++c.converged;
    else
      c.censored.push_back(seed0 + i);
  }
  return c;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string seeds_text(const google::protobuf::RepeatedField<uint64_t>& seeds, char sep) {
  std::string out;
  for (uint64_t s : seeds) out += (out.empty() ? "" : std::string(1, sep)) + std::to_string(s);
  return out;
}

// "35.6 +- 1.7", or ">= 586.4 +- 216.3" when censored episodes make it a lower bound.
std::string tstar_text(const idl::MatrixRow& r) {
  const auto& t = r.convergence_frames();
  return (r.censored_seeds_size() > 0 ? ">= " : "") + fmt("%.1f", t.mean()) + " +- " +
         fmt("%.1f", t.ci95());
}

// A change in percent, "-" where the stat has none (its baseline had no value).
std::string pct_vs_event(const idl::MatrixStat& s) {
  return change_text(s.has_change_vs_event_pct(), s.change_vs_event_pct());
}
std::string pct_vs_acbba(const idl::MatrixStat& s) {
  return change_text(s.has_change_vs_acbba_pct(), s.change_vs_acbba_pct());
}

}  // namespace

idl::MatrixStat matrix_stat(const std::vector<double>& x, const std::vector<double>& event,
                            const std::vector<double>& acbba) {
  idl::MatrixStat s;
  s.set_mean(mean(x));
  s.set_ci95(ci95_half_width(x));
  // No change is defined against a baseline without values or with a mean of 0: left unset.
  if (const auto c = defined_change_pct(s.mean(), mean(event))) s.set_change_vs_event_pct(*c);
  if (const auto c = defined_change_pct(s.mean(), mean(acbba))) s.set_change_vs_acbba_pct(*c);
  return s;
}

Result<MatrixSpec> load_matrix(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    return Error::not_found("matrix file " + path + ": not found");
  idl::EvalMatrix file;
  if (!read_json_file(path, &file))
    return Error::invalid_argument("matrix file " + path + ": not an EvalMatrix in JSON");
  const fs::path base = fs::path(path).parent_path();
  MatrixSpec spec;
  spec.name = file.name().empty() ? fs::path(path).stem().string() : file.name();
  spec.sampled = file.sampled();
  auto seeds = parse_seeds(file.seeds().empty() ? "1-20" : file.seeds());
  if (!seeds) return seeds.error().with_context("matrix file " + path);
  std::tie(spec.first_seed, spec.last_seed) = *seeds;

  std::vector<std::string> names = {"acbba", "event"};
  for (const std::string& g : file.gates())
    if (std::find(names.begin(), names.end(), g) == names.end()) names.push_back(g);
  for (const std::string& name : names) {
    auto g = gate_of(name, base, spec.sampled);
    if (!g) return g.error().with_context("matrix file " + path + ": gate '" + name + "'");
    spec.gates.push_back(std::move(*g));
  }
  if (file.variants().empty())
    return Error::invalid_argument("matrix file " + path + ": variants: must list at least one");
  std::set<std::string> seen;
  for (int i = 0; i < file.variants_size(); ++i) {
    const idl::MatrixVariant& v = file.variants(i);
    const std::string field = "matrix file " + path + ": variants[" + std::to_string(i) + "]";
    if (v.name().empty()) return Error::invalid_argument(field + ".name: must be set");
    if (!seen.insert(v.name()).second)
      return Error::invalid_argument(field + ".name: '" + v.name() + "' appears twice");
    if (v.scenario().empty()) return Error::invalid_argument(field + ".scenario: must be set");
    MatrixVariantSpec vs{v.name(), resolve(base, v.scenario()), {}};
    auto scenario = agent::load_scenario_file(vs.scenario_path);
    if (!scenario) return scenario.error().with_context(field);
    auto probe = agent::resolve_scenario(*scenario, spec.first_seed);
    if (!probe)
      return Error{probe.error().code, field + ": invalid scenario:\n" + probe.error().message};
    vs.scenario = std::move(*scenario);
    spec.variants.push_back(std::move(vs));
  }
  return spec;
}

idl::Scenario ideal_medium(const idl::Scenario& scenario) {
  idl::Scenario s = scenario;
  s.mutable_map()->clear_interference_zones();
  idl::ChannelParams& c = *s.mutable_channel();
  const int n = s.agents_size();
  c.set_slots_per_frame(static_cast<uint32_t>(std::clamp(2 * n, 64, 65535)));
  c.set_mtu_bits(1'000'000);  // every message in one slot
  c.set_queue_capacity(1024);
  c.set_range_m(1e12);
  c.set_tx_power_dbm(400);  // SNR ~10^30: erfc underflows, bit error rate exactly 0
  c.set_shadowing_sigma_db(0);
  c.set_obstacle_loss_db(0);
  c.mutable_outage()->set_p_good_to_bad(0);
  c.mutable_outage()->set_bad_loss(0);
  return s;
}

idl::MatrixResult run_matrix(const MatrixSpec& spec, int threads,
                             std::vector<MatrixEpisode>* episodes, const MatrixProgress& progress) {
  const int n = static_cast<int>(spec.last_seed - spec.first_seed + 1);
  const int per_variant = static_cast<int>(spec.gates.size()) + 1;  // the gates, then the floor
  const int total = static_cast<int>(spec.variants.size()) * per_variant * n;
  std::vector<idl::Scenario> ideal;
  for (const auto& v : spec.variants) ideal.push_back(ideal_medium(v.scenario));
  agent::GateOptions always;  // the protocol's own traffic
  std::vector<EpisodeOutcome> outcomes(total);
  std::atomic<int> done{0};
  parallel_for(total, threads, [&](int job) {
    const int v = job / (per_variant * n);
    const int g = job / n % per_variant;
    const uint64_t seed = spec.first_seed + job % n;
    outcomes[job] = g < per_variant - 1
                        ? run_gated_episode(spec.variants[v].scenario, seed, spec.gates[g].gate)
                        : run_gated_episode(ideal[v], seed, always);
    outcomes[job].decisions.clear();
    const int d = ++done;
    if (progress) progress(d, total);
  });

  idl::MatrixResult r;
  r.set_name(spec.name);
  r.set_first_seed(spec.first_seed);
  r.set_last_seed(spec.last_seed);
  r.set_sampled(spec.sampled);
  for (size_t v = 0; v < spec.variants.size(); ++v) {
    const size_t base = v * per_variant * n;
    const Cell acbba = cell_of(outcomes, base, n, spec.first_seed);
    const Cell event = cell_of(outcomes, base + n, n, spec.first_seed);
    const Cell floor = cell_of(outcomes, base + (per_variant - 1) * n, n, spec.first_seed);
    idl::FloorRow& f = *r.add_floors();
    f.set_variant(spec.variants[v].name);
    f.set_episodes(n);
    f.set_converged_episodes(floor.converged);
    f.set_convergence_frames(mean(floor.tstar));
    f.set_ci95(ci95_half_width(floor.tstar));
    for (uint64_t s : floor.censored) f.add_censored_seeds(s);
    for (int g = 0; g < per_variant - 1; ++g) {
      const Cell c = cell_of(outcomes, base + g * n, n, spec.first_seed);
      idl::MatrixRow& row = *r.add_rows();
      row.set_variant(spec.variants[v].name);
      row.set_gate(spec.gates[g].name);
      row.set_episodes(n);
      row.set_converged_episodes(c.converged);
      *row.mutable_convergence_frames() = matrix_stat(c.tstar, event.tstar, acbba.tstar);
      for (uint64_t s : c.censored) row.add_censored_seeds(s);
      *row.mutable_overhead_bytes_per_frame() = matrix_stat(c.bytes, event.bytes, acbba.bytes);
      *row.mutable_mean_conflict_ratio() =
          matrix_stat(c.conflicts, event.conflicts, acbba.conflicts);
      row.set_floor_convergence_frames(f.convergence_frames());
      row.set_frames_above_floor(row.convergence_frames().mean() - f.convergence_frames());
      *row.mutable_bytes_per_frame_before_convergence() =
          matrix_stat(c.before, event.before, acbba.before);
      *row.mutable_bytes_per_frame_after_convergence() =
          matrix_stat(c.after, event.after, acbba.after);
      row.set_episodes_before_convergence(static_cast<int>(c.before.size()));
      row.set_episodes_after_convergence(static_cast<int>(c.after.size()));
    }
  }
  if (episodes) {
    episodes->clear();
    for (int job = 0; job < total; ++job) {
      const int v = job / (per_variant * n);
      const int g = job / n % per_variant;
      const EpisodeOutcome& e = outcomes[job];
      episodes->push_back(
          {spec.variants[v].name, g < per_variant - 1 ? spec.gates[g].name : std::string("floor"),
           spec.first_seed + job % n, e.converged, e.convergence_frame, e.bytes_per_frame,
           e.mean_conflict_ratio, before_convergence(e), after_convergence(e)});
    }
  }
  return r;
}

std::string matrix_markdown(const idl::MatrixResult& r) {
  std::string out =
      "| variant | gate | converged | t* (frames) | vs event | vs ACBBA | floor t* | above floor | "
      "censored seeds | B/frame | vs event | vs ACBBA | mean conflict ratio | vs event | vs ACBBA "
      "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const idl::MatrixRow& row : r.rows()) {
    const auto& t = row.convergence_frames();
    const auto& b = row.overhead_bytes_per_frame();
    const auto& c = row.mean_conflict_ratio();
    out += "| " + row.variant() + " | " + row.gate() + " | " +
           std::to_string(row.converged_episodes()) + "/" + std::to_string(row.episodes()) + " | " +
           tstar_text(row) + " | " + pct_vs_event(t) + " | " + pct_vs_acbba(t) + " | " +
           fmt("%.1f", row.floor_convergence_frames()) + " | " +
           fmt("%+.1f", row.frames_above_floor()) + " | " +
           (row.censored_seeds_size() ? seeds_text(row.censored_seeds(), ',') : "-") + " | " +
           fmt("%.0f", b.mean()) + " +- " + fmt("%.0f", b.ci95()) + " | " + pct_vs_event(b) +
           " | " + pct_vs_acbba(b) + " | " + fmt("%.4f", c.mean()) + " +- " +
           fmt("%.4f", c.ci95()) + " | " + pct_vs_event(c) + " | " + pct_vs_acbba(c) + " |\n";
  }
  return out;
}

std::string phases_markdown(const idl::MatrixResult& r) {
  std::string out =
      "Where the bytes go: B/frame before t* (frames 1 to t* - 1; a censored episode's every "
      "frame) and from t* on (the settled allocation's refreshes and repairs), each over the "
      "episodes with such frames.\n\n| variant | gate | before t* | vs event | episodes | "
      "after t* | vs event | episodes |\n|---|---|---|---|---|---|---|---|\n";
  const auto cell = [](const idl::MatrixStat& s, int episodes) {
    if (episodes == 0) return std::string("- | - | 0");
    return fmt("%.0f", s.mean()) + " +- " + fmt("%.0f", s.ci95()) + " | " + pct_vs_event(s) +
           " | " + std::to_string(episodes);
  };
  for (const idl::MatrixRow& row : r.rows())
    out += "| " + row.variant() + " | " + row.gate() + " | " +
           cell(row.bytes_per_frame_before_convergence(), row.episodes_before_convergence()) +
           " | " + cell(row.bytes_per_frame_after_convergence(), row.episodes_after_convergence()) +
           " |\n";
  return out;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

Status write_matrix(const fs::path& dir, const idl::MatrixResult& r,
                    const std::vector<MatrixEpisode>& episodes) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (auto st = channel::write_text_file(dir / "matrix.json", to_json_file_text(r)); !st) return st;
  std::string csv =
      "variant,gate,episodes,converged,censored_seeds,tstar_frames,tstar_ci95,tstar_lower_bound,"
      "tstar_vs_event_pct,tstar_vs_acbba_pct,floor_tstar_frames,frames_above_floor,"
      "bytes_per_frame,bytes_ci95,bytes_vs_event_pct,bytes_vs_acbba_pct,mean_conflict_ratio,"
      "conflict_ci95,conflict_vs_event_pct,conflict_vs_acbba_pct,bytes_before_tstar,"
      "before_ci95,before_vs_event_pct,before_vs_acbba_pct,before_episodes,bytes_after_tstar,"
      "after_ci95,after_vs_event_pct,after_vs_acbba_pct,after_episodes\n";
  for (const idl::MatrixRow& row : r.rows()) {
    const auto line = [](const idl::MatrixStat& s, const char* f) {
      return fmt(f, s.mean()) + "," + fmt(f, s.ci95()) + ",";
    };
    const auto changes = [](const idl::MatrixStat& s) {
      // An empty cell where no change is defined.
      return (s.has_change_vs_event_pct() ? fmt("%.2f", s.change_vs_event_pct()) : "") + "," +
             (s.has_change_vs_acbba_pct() ? fmt("%.2f", s.change_vs_acbba_pct()) : "");
    };
    csv += csv_field(row.variant()) + "," + csv_field(row.gate()) + "," +
           std::to_string(row.episodes()) + "," +
           std::to_string(row.converged_episodes()) + "," + seeds_text(row.censored_seeds(), ';') +
           "," + line(row.convergence_frames(), "%.2f") +
           (row.censored_seeds_size() ? "1," : "0,") + changes(row.convergence_frames()) + "," +
           fmt("%.2f", row.floor_convergence_frames()) + "," +
           fmt("%.2f", row.frames_above_floor()) + "," +
           line(row.overhead_bytes_per_frame(), "%.1f") + changes(row.overhead_bytes_per_frame()) +
           "," + line(row.mean_conflict_ratio(), "%.5f") + changes(row.mean_conflict_ratio()) +
           "," + line(row.bytes_per_frame_before_convergence(), "%.1f") +
           changes(row.bytes_per_frame_before_convergence()) + "," +
           std::to_string(row.episodes_before_convergence()) + "," +
           line(row.bytes_per_frame_after_convergence(), "%.1f") +
           changes(row.bytes_per_frame_after_convergence()) + "," +
           std::to_string(row.episodes_after_convergence()) + "\n";
  }
  if (auto st = channel::write_text_file(dir / "matrix.csv", csv); !st) return st;
  std::string md = "# Hold-out matrix: " + r.name() + "\n\nSeeds " +
                   std::to_string(r.first_seed()) + "-" + std::to_string(r.last_seed()) + ", " +
                   (r.sampled() ? "policies sampled" : "policies greedy (as deployed)") +
                   ". Means +- 95% CI over the seeds; t* counts a censored episode at the "
                   "episode length, so a t* with censored seeds is a lower bound (>=). floor t*: "
                   "the always gate on an ideal medium with the same compute delays.\n\n" +
                   matrix_markdown(r);
  md += "\n" + phases_markdown(r);
  md += "\n| variant | floor t* (frames) | converged |\n|---|---|---|\n";
  for (const idl::FloorRow& f : r.floors())
    md += "| " + f.variant() + " | " + fmt("%.1f", f.convergence_frames()) + " +- " +
          fmt("%.1f", f.ci95()) + " | " + std::to_string(f.converged_episodes()) + "/" +
          std::to_string(f.episodes()) + " |\n";
  md += "\nMade by: `" + r.provenance().command_line() + "` (" + r.provenance().tool_version() +
        ")\n";
  if (auto st = channel::write_text_file(dir / "matrix.md", md); !st) return st;
  std::string ep =
      "variant,gate,seed,converged,convergence_frame,bytes_per_frame,mean_conflict_ratio,"
      "bytes_before_tstar,bytes_after_tstar\n";
  // A phase without frames is left empty.
  const auto phase = [](double v) { return v < 0 ? std::string() : fmt("%.2f", v); };
  for (const MatrixEpisode& e : episodes)
    ep += csv_field(e.variant) + "," + csv_field(e.gate) + "," + std::to_string(e.seed) + "," +
          (e.converged ? "1," : "0,") + std::to_string(e.convergence_frame) + "," +
          fmt("%.2f", e.bytes_per_frame) + "," + fmt("%.6f", e.mean_conflict_ratio) + "," +
          phase(e.bytes_per_frame_before_convergence) + "," +
          phase(e.bytes_per_frame_after_convergence) + "\n";
  return channel::write_text_file(dir / "episodes.csv", ep);
}

}  // namespace tacc::trainer
