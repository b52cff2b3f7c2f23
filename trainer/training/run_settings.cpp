#include "trainer/training/run_settings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>

namespace tacc::trainer {
namespace {

template <typename... Args>
std::string format(const char* fmt, Args... args) {
  char text[1024];
  std::snprintf(text, sizeof text, fmt, args...);
  return text;
}

idl::AdamSettings adam_settings(const AdamOptions& a) {
  idl::AdamSettings s;
  s.set_learning_rate(a.learning_rate);
  s.set_beta1(a.beta1);
  s.set_beta2(a.beta2);
  s.set_epsilon(a.epsilon);
  s.set_max_grad_norm(a.max_grad_norm);
  return s;
}

AdamOptions adam_options(const idl::AdamSettings& s) {
  return {s.learning_rate(), s.beta1(), s.beta2(), s.epsilon(), s.max_grad_norm()};
}

// The first contradiction of a given flag with the checkpoint's value, as the error says it.
Error contradiction(const std::string& flag, const std::string& given, const std::string& saved) {
  return Error::invalid_argument(
      "--" + flag + (given.empty() ? "" : " " + given) + " contradicts the checkpoint's " + saved +
      " (leave the flag out to continue with the checkpoint's, or start a new run with --force)");
}

std::string seeds(uint64_t a, uint64_t b) { return std::to_string(a) + "-" + std::to_string(b); }

// The shortest of %g and %.17g that reads back as v: "0.4", but two values that differ past
// the sixth digit still print apart.
std::string shortest(double v) {
  const std::string g = format("%g", v);
  return std::strtod(g.c_str(), nullptr) == v ? g : format("%.17g", v);
}

// The thresholds a selection tries: none given means the one at 0.5 (selection.hpp).
std::vector<double> effective_thresholds(const std::vector<double>& t) {
  return t.empty() ? std::vector<double>{0.5} : t;
}

std::string thresholds_text(const std::vector<double>& t) {
  std::string out;
  for (double v : effective_thresholds(t)) out += (out.empty() ? "" : ",") + shortest(v);
  return out;
}

// "F,N,E", each value as shortest() prints it.
std::string tolerance_text(const SelectTolerance& t) {
  return shortest(t.factor) + "," + shortest(t.frames) + "," + shortest(t.mean_excess);
}

SelectTolerance tolerance_of(const idl::SelectionSettings& sel) {
  return {sel.tolerance_factor(), sel.tolerance_frames(), sel.tolerance_mean_excess()};
}

// The recorded selection settings into `o`, or the first selection flag of `given` that
// contradicts them. --select-keep-candidates is a switch: the checkpoint's or the flag's.
std::optional<Error> selection_contradiction(const TrainingOptions& given,
                                             const idl::SelectionSettings& sel,
                                             TrainingOptions& o) {
  auto has = [&](const char* flag) { return given.given_flags.count(flag) > 0; };
  const SelectRule rule = *parse_select_rule(sel.rule());  // checked when the file was read
  if (has("select-rule") && given.select_rule != rule)
    return contradiction("select-rule", to_string(given.select_rule), sel.rule());
  o.select_rule = rule;
  const SelectTolerance saved = tolerance_of(sel);
  const SelectTolerance& t = given.select_tolerance;
  if (has("select-tolerance") &&
      (t.factor != saved.factor || t.frames != saved.frames || t.mean_excess != saved.mean_excess))
    return contradiction("select-tolerance", tolerance_text(t), tolerance_text(saved));
  o.select_tolerance = saved;
  const std::vector<double> thresholds(sel.thresholds().begin(), sel.thresholds().end());
  if (has("select-thresholds") &&
      effective_thresholds(given.select_thresholds) != effective_thresholds(thresholds))
    return contradiction("select-thresholds", thresholds_text(given.select_thresholds),
                         thresholds_text(thresholds));
  o.select_thresholds = thresholds;
  o.select_keep_candidates = given.select_keep_candidates || sel.keep_candidates();
  if (has("select-average") && given.select_average != sel.average())
    return contradiction("select-average", shortest(given.select_average),
                         shortest(sel.average()));
  o.select_average = sel.average();
  return std::nullopt;
}

std::string names_text(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ",") + n;
  return out.empty() ? "none" : out;
}

}  // namespace

std::string selection_settings_text(const TrainingOptions& o) {
  std::string text = std::string("--select-rule ") + to_string(o.select_rule);
  if (o.select_rule == SelectRule::kEventTstar)
    text += " --select-tolerance " + tolerance_text(o.select_tolerance);
  text += " --select-thresholds " + thresholds_text(o.select_thresholds);
  if (o.select_average > 0) text += " --select-average " + shortest(o.select_average);
  return text;
}

std::string dropped_features_text(const TrainingOptions& o) {
  return names_text(o.dropped_features);
}

namespace {

// The learning flags (training_flags.hpp's kLearningFlags) and the recorded setting each sets.
struct LearningFlag {
  const char* flag;
  double (*value)(const idl::LearningSettings&);
};
constexpr LearningFlag kLearningSettingOf[] = {
    {"actor-hidden", [](const idl::LearningSettings& s) { return double(s.actor_hidden()); }},
    {"actor-layers", [](const idl::LearningSettings& s) { return double(s.actor_layers()); }},
    {"critic-hidden", [](const idl::LearningSettings& s) { return double(s.critic_hidden()); }},
    {"critic-layers", [](const idl::LearningSettings& s) { return double(s.critic_layers()); }},
    {"actor-lr", [](const idl::LearningSettings& s) { return s.actor_adam().learning_rate(); }},
    {"critic-lr", [](const idl::LearningSettings& s) { return s.critic_adam().learning_rate(); }},
    {"clip", [](const idl::LearningSettings& s) { return s.clip(); }},
    {"entropy", [](const idl::LearningSettings& s) { return s.entropy_coef(); }},
    {"gae-lambda", [](const idl::LearningSettings& s) { return s.gae_lambda(); }},
    {"gamma", [](const idl::LearningSettings& s) { return s.gamma(); }},
    {"epochs", [](const idl::LearningSettings& s) { return double(s.epochs()); }},
    {"minibatch", [](const idl::LearningSettings& s) { return double(s.minibatch()); }},
    {"episode-weights", [](const idl::LearningSettings& s) { return double(s.episode_weights()); }},
};

// The first learning flag in `given` whose value is not the checkpoint's. The network sizes of a
// checkpoint written before they were recorded are its weights' shapes.
std::optional<Error> learning_contradiction(const TrainingOptions& given,
                                            const idl::TrainerCheckpoint& p) {
  idl::LearningSettings saved = p.run().learning();
  if (saved.actor_hidden() == 0) {
    saved.set_actor_hidden(p.policy().actor().hidden());
    saved.set_actor_layers(p.policy().actor().layers());
    saved.set_critic_hidden(p.critic().hidden());
    saved.set_critic_layers(p.critic().layers());
  }
  const idl::LearningSettings wanted = learning_settings(given.learner);
  for (const LearningFlag& f : kLearningSettingOf) {
    if (!given.given_flags.count(f.flag)) continue;
    const double a = f.value(wanted), b = f.value(saved);
    if (std::fabs(a - b) > 1e-12 * std::max({1.0, std::fabs(a), std::fabs(b)}))
      return f.flag == std::string("episode-weights")
                 ? contradiction(f.flag, a != 0 ? "episodes" : "decisions",
                                 b != 0 ? "episodes" : "decisions")
                 : contradiction(f.flag, format("%g", a), format("%g", b));
  }
  return std::nullopt;
}

}  // namespace

idl::LearningSettings learning_settings(const MocpoOptions& o) {
  idl::LearningSettings s;
  s.set_gamma(o.gamma);
  s.set_gae_lambda(o.gae_lambda);
  s.set_clip(o.clip);
  s.set_entropy_coef(o.entropy_coef);
  s.set_epochs(static_cast<uint32_t>(o.epochs));
  s.set_minibatch(static_cast<uint32_t>(o.minibatch));
  *s.mutable_actor_adam() = adam_settings(o.actor_adam);
  *s.mutable_critic_adam() = adam_settings(o.critic_adam);
  s.set_lambda_init(o.lambda_init);
  s.set_lambda_lr(o.lambda_lr);
  s.set_lambda_kp(o.lambda_kp);
  s.set_cost_scale(o.cost_scale);
  const BaselineOptions& b = o.baseline;
  s.set_baseline_clip(b.clip);
  s.set_baseline_product_clip(b.product_clip);
  s.set_baseline_epochs(static_cast<uint32_t>(b.epochs));
  s.set_baseline_minibatch(static_cast<uint32_t>(b.minibatch));
  s.set_baseline_entropy_coef(b.entropy_coef);
  s.set_baseline_max_kl(b.max_kl);
  s.set_baseline_cg_iterations(static_cast<uint32_t>(b.cg_iterations));
  s.set_baseline_cg_damping(b.cg_damping);
  s.set_baseline_line_search_steps(static_cast<uint32_t>(b.line_search_steps));
  s.set_baseline_backtrack(b.backtrack);
  s.set_baseline_fvp_samples(b.fvp_samples);
  s.set_actor_hidden(static_cast<uint32_t>(o.actor.hidden));
  s.set_actor_layers(static_cast<uint32_t>(o.actor.layers));
  s.set_critic_hidden(static_cast<uint32_t>(o.critic.hidden));
  s.set_critic_layers(static_cast<uint32_t>(o.critic.layers));
  s.set_episode_weights(o.episode_weights == EpisodeWeights::kEpisodes ? 1 : 0);
  return s;
}

void apply_learning_settings(const idl::LearningSettings& s, MocpoOptions& o) {
  o.gamma = s.gamma();
  o.gae_lambda = s.gae_lambda();
  o.clip = s.clip();
  o.entropy_coef = s.entropy_coef();
  o.epochs = static_cast<int>(s.epochs());
  o.minibatch = static_cast<int>(s.minibatch());
  o.actor_adam = adam_options(s.actor_adam());
  o.critic_adam = adam_options(s.critic_adam());
  o.lambda_init = s.lambda_init();
  o.lambda_lr = s.lambda_lr();
  o.lambda_kp = s.lambda_kp();
  o.cost_scale = s.cost_scale();
  BaselineOptions& b = o.baseline;
  b.clip = s.baseline_clip();
  b.product_clip = s.baseline_product_clip();
  b.epochs = static_cast<int>(s.baseline_epochs());
  b.minibatch = static_cast<int>(s.baseline_minibatch());
  b.entropy_coef = s.baseline_entropy_coef();
  b.max_kl = s.baseline_max_kl();
  b.cg_iterations = static_cast<int>(s.baseline_cg_iterations());
  b.cg_damping = s.baseline_cg_damping();
  b.line_search_steps = static_cast<int>(s.baseline_line_search_steps());
  b.backtrack = s.baseline_backtrack();
  b.fvp_samples = static_cast<size_t>(s.baseline_fvp_samples());
  if (s.actor_hidden() > 0)
    o.actor = {o.actor.inputs, static_cast<int>(s.actor_hidden()),
               static_cast<int>(s.actor_layers())};
  if (s.critic_hidden() > 0)
    o.critic = {o.critic.inputs, static_cast<int>(s.critic_hidden()),
                static_cast<int>(s.critic_layers())};
  o.episode_weights =
      s.episode_weights() == 1 ? EpisodeWeights::kEpisodes : EpisodeWeights::kDecisions;
}

Status check_run_settings(const idl::TrainerRunSettings& r) {
  auto bad = [](const std::string& what) { return Error::corruption(what); };
  if (r.iterations() < 1 || r.iterations() > static_cast<uint32_t>(kMaxIterations))
    return bad("iterations " + std::to_string(r.iterations()) + " not within 1.." +
               std::to_string(kMaxIterations));
  if (r.episodes_per_iteration() < 1 || r.episodes_per_iteration() > 64)
    return bad("episodes_per_iteration " + std::to_string(r.episodes_per_iteration()) +
               " not within 1..64");
  if (r.select_every() > static_cast<uint32_t>(kMaxIterations))
    return bad("select_every " + std::to_string(r.select_every()) + " beyond " +
               std::to_string(kMaxIterations));
  if (r.select_every() > 0 && (r.select_first_seed() > r.select_last_seed() ||
                               r.select_last_seed() - r.select_first_seed() >= 1000))
    return bad("select seeds " + seeds(r.select_first_seed(), r.select_last_seed()) +
               " not a range of 1..1000 seeds");
  if (r.has_selection()) {
    const idl::SelectionSettings& sel = r.selection();
    if (!parse_select_rule(sel.rule()))
      return bad("selection: rule '" + sel.rule() + "' is neither reward nor event-tstar");
    const SelectTolerance tolerance = tolerance_of(sel);
    if (!tolerance.in_bounds())
      return bad("selection: tolerance " + tolerance_text(tolerance) +
                 " not within [1, 10], [0, 1000], [0, 1]");
    if (sel.thresholds_size() > static_cast<int>(kMaxSelectThresholds))
      return bad("selection: " + std::to_string(sel.thresholds_size()) + " thresholds");
    for (int i = 0; i < sel.thresholds_size(); ++i) {
      const double t = sel.thresholds(i);
      if (!(t > 0 && t < 1))
        return bad("selection: threshold " + format("%g", t) + " not in (0, 1)");
      for (int j = 0; j < i; ++j)
        if (sel.thresholds(j) == t)
          return bad("selection: threshold " + format("%g", t) + " twice");
    }
    if (!(sel.average() >= 0 && sel.average() <= kMaxSelectAverage))
      return bad("selection: average " + format("%g", sel.average()) + " not within [0, " +
                 shortest(kMaxSelectAverage) + "]");
    if (sel.average() > 0 && r.select_every() == 0)
      return bad("selection: average " + format("%g", sel.average()) +
                 " without selection rounds (select_every 0)");
  }
  const idl::LearningSettings& s = r.learning();
  for (double v : {s.gamma(), s.gae_lambda(), s.clip(), s.entropy_coef(), s.lambda_init(),
                   s.lambda_lr(), s.lambda_kp(), s.cost_scale(), s.baseline_clip(),
                   s.baseline_product_clip(), s.baseline_entropy_coef(), s.baseline_max_kl(),
                   s.baseline_cg_damping(), s.baseline_backtrack()})
    if (!std::isfinite(v)) return bad("learning: a non-finite setting");
  for (const idl::AdamSettings* a : {&s.actor_adam(), &s.critic_adam()})
    for (double v : {a->learning_rate(), a->beta1(), a->beta2(), a->epsilon(), a->max_grad_norm()})
      if (!std::isfinite(v)) return bad("learning: a non-finite Adam setting");
  if (s.episode_weights() > 1)
    return bad("learning: episode_weights " + std::to_string(s.episode_weights()) +
               " is neither 0 (decisions) nor 1 (episodes)");
  if (s.gamma() < 0 || s.gamma() > 1 || s.gae_lambda() < 0 || s.gae_lambda() > 1)
    return bad("learning: gamma and gae_lambda must be within [0, 1]");
  if (s.cost_scale() <= 0) return bad("learning: cost_scale must be > 0");
  if (s.epochs() < 1 || s.epochs() > 1000 || s.baseline_epochs() < 1 || s.baseline_epochs() > 1000)
    return bad("learning: epochs not within 1..1000");
  if (s.minibatch() < 1 || s.minibatch() > (1u << 24) || s.baseline_minibatch() < 1 ||
      s.baseline_minibatch() > (1u << 24))
    return bad("learning: minibatch not within 1..2^24");
  if (s.baseline_cg_iterations() > 1000 || s.baseline_line_search_steps() > 1000 ||
      s.baseline_fvp_samples() > (uint64_t{1} << 24))
    return bad("learning: a baseline count beyond its bound");
  // Network sizes: 0 in checkpoints from before they were recorded (their weights' shapes).
  for (const auto& [hidden, layers] :
       {std::pair{s.actor_hidden(), s.actor_layers()}, {s.critic_hidden(), s.critic_layers()}})
    if ((hidden != 0 || layers != 0) && (hidden < 1 || hidden > 4096 || layers < 1 || layers > 8))
      return bad("learning: a network of " + std::to_string(layers) + " x " +
                 std::to_string(hidden) + " units, not within 1..8 x 1..4096");
  return {};
}

idl::TrainerRunSettings run_settings(const TrainingOptions& o, const std::string& scenario_file,
                                     const std::string& scenario_digest) {
  idl::TrainerRunSettings r;
  r.set_scenario_file(scenario_file);
  r.set_scenario_digest(scenario_digest);
  r.set_scenario_is_family(o.family);
  r.set_episodes_per_iteration(static_cast<uint32_t>(o.episodes_per_iteration));
  r.set_constrained(o.constrained);
  r.set_select_every(static_cast<uint32_t>(o.select_every));
  r.set_select_first_seed(o.select_first_seed);
  r.set_select_last_seed(o.select_last_seed);
  r.set_iterations(static_cast<uint32_t>(o.iterations));
  if (o.cost_before_tstar != 1.0) r.set_cost_before_tstar(o.cost_before_tstar);
  idl::SelectionSettings& sel = *r.mutable_selection();
  sel.set_rule(to_string(o.select_rule));
  sel.set_tolerance_factor(o.select_tolerance.factor);
  sel.set_tolerance_frames(o.select_tolerance.frames);
  sel.set_tolerance_mean_excess(o.select_tolerance.mean_excess);
  for (double t : effective_thresholds(o.select_thresholds)) sel.add_thresholds(t);
  sel.set_keep_candidates(o.select_keep_candidates);
  sel.set_average(o.select_average);
  for (const std::string& f : o.dropped_features) r.add_dropped_features(f);
  r.set_ensemble(o.ensemble);
  r.set_news_fits(o.news_fits);
  r.set_train_news_fits(o.train_news_fits);
  return r;
}

idl::TrainerRunSettings default_run_settings() { return run_settings(TrainingOptions{}, "", ""); }

Result<TrainingOptions> resumed_options(const TrainingOptions& given, const Checkpoint& c) {
  TrainingOptions o = given;
  const idl::TrainerCheckpoint& p = c.proto();
  auto has = [&](const char* flag) { return given.given_flags.count(flag) > 0; };

  if (has("seed") && given.seed != p.seed())
    return contradiction("seed", std::to_string(given.seed), std::to_string(p.seed()));
  o.seed = p.seed();

  // Checkpoints from before the reward was recorded were trained with the old default, eq3.
  const std::string reward = p.reward().empty() ? "eq3" : p.reward();
  if (has("reward") && reward != to_string(given.reward))
    return contradiction("reward", to_string(given.reward), reward);
  o.reward = *parse_reward(reward);

  if (has("aggregation") && p.aggregation() != to_string(given.aggregation))
    return contradiction("aggregation", to_string(given.aggregation), p.aggregation());
  o.aggregation = *parse_aggregation(p.aggregation());

  const std::string algorithm = p.algorithm().empty() ? "mocpo" : p.algorithm();
  if (has("algorithm") && algorithm != to_string(given.algorithm))
    return contradiction("algorithm", to_string(given.algorithm), algorithm);
  o.algorithm = *parse_algorithm(algorithm);

  // c_sup: the checkpoint's in kB per decision, the flag's in bytes.
  const double saved_bytes = p.cost_limit() * 1000.0;
  if (has("cost-limit-bytes") &&
      std::fabs(given.cost_limit_bytes - saved_bytes) > 1e-9 * std::max(1.0, saved_bytes))
    return contradiction("cost-limit-bytes", format("%g", given.cost_limit_bytes),
                         format("%g (c_sup in bytes per decision)", saved_bytes));
  o.cost_limit_bytes = saved_bytes;

  // Checkpoints without the weight (older ones, and every run with 1) charged every byte alike.
  const double before =
      p.has_run() && p.run().has_cost_before_tstar() ? p.run().cost_before_tstar() : 1.0;
  if (has("cost-before-tstar") && given.cost_before_tstar != before)
    return contradiction("cost-before-tstar", format("%g", given.cost_before_tstar),
                         format("%g", before));
  o.cost_before_tstar = before;

  if (p.has_run()) {
    const idl::TrainerRunSettings& r = p.run();
    if (has("episodes-per-iteration") &&
        static_cast<uint32_t>(given.episodes_per_iteration) != r.episodes_per_iteration())
      return contradiction("episodes-per-iteration", std::to_string(given.episodes_per_iteration),
                           std::to_string(r.episodes_per_iteration()));
    o.episodes_per_iteration = static_cast<int>(r.episodes_per_iteration());
    if (has("unconstrained") && !given.constrained && r.constrained())
      return contradiction("unconstrained", "", "constrained run (lambda is learnt)");
    o.constrained = r.constrained();
    if (has("select-every") && static_cast<uint32_t>(given.select_every) != r.select_every())
      return contradiction(
          "select-every", std::to_string(given.select_every),
          r.select_every() ? std::to_string(r.select_every()) : "0 (no selection)");
    o.select_every = static_cast<int>(r.select_every());
    if (has("select-seeds") && (given.select_first_seed != r.select_first_seed() ||
                                given.select_last_seed != r.select_last_seed()))
      return contradiction("select-seeds", seeds(given.select_first_seed, given.select_last_seed),
                           seeds(r.select_first_seed(), r.select_last_seed()));
    o.select_first_seed = r.select_first_seed();
    o.select_last_seed = r.select_last_seed();
    if (r.has_selection()) {  // and dropped_features, recorded with it
      if (auto e = selection_contradiction(given, r.selection(), o)) return *e;
      const std::vector<std::string> dropped(r.dropped_features().begin(),
                                             r.dropped_features().end());
      // A set: the order they were named in does not matter.
      std::vector<std::string> a = given.dropped_features, b = dropped;
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      if (has("drop-features") && a != b)
        return contradiction("drop-features", names_text(given.dropped_features),
                             names_text(dropped));
      o.dropped_features = dropped;
    }
    // What a run of restarts delivers: a switch and a choice, each the checkpoint's when
    // recorded (an older checkpoint takes them as given).
    if (r.has_ensemble()) {
      if (has("combine") && given.ensemble != r.ensemble())
        return contradiction("combine", given.ensemble ? "ensemble" : "best",
                             r.ensemble() ? "ensemble" : "best");
      o.ensemble = r.ensemble();
    }
    if (r.has_news_fits()) {
      if (has("news-fits") && !r.news_fits())
        return contradiction("news-fits", "", "delivery without the news-fits rule");
      o.news_fits = r.news_fits();
    }
    // Trained with the rule or without it from the first iteration: a resume cannot switch it
    // (a checkpoint from before it was recorded trained without it).
    const bool trained_with_rule = r.has_train_news_fits() && r.train_news_fits();
    if (has("train-with-news-fits") && !trained_with_rule)
      return contradiction("train-with-news-fits", "", "training without the news-fits rule");
    o.train_news_fits = trained_with_rule;
    if (auto e = learning_contradiction(given, p)) return *e;
    if (!has("iterations")) o.iterations = static_cast<int>(r.iterations());
    if (has("scenario") && r.scenario_is_family())
      return contradiction("scenario", given.scenario_path,
                           "a family, --family " + r.scenario_file());
    if (has("family") && !r.scenario_is_family())
      return contradiction("family", given.scenario_path,
                           "a scenario, --scenario " + r.scenario_file());
    if (!has("scenario") && !has("family")) {
      o.scenario_path = r.scenario_file();
      o.family = r.scenario_is_family();
      // The rule's default follows the run's kind, as for a fresh run (event-tstar for a
      // family), not the resumed command line's (which names neither); a checkpoint that
      // records its rule gave it above.
      if (!has("select-rule") && !r.has_selection())
        o.select_rule = o.family ? SelectRule::kEventTstar : SelectRule::kReward;
    }
  }
  // Refused by the flags for a fresh run; a resume knows its rule and its rounds only here.
  if (has("select-tolerance") && o.select_rule != SelectRule::kEventTstar)
    return Error::invalid_argument(
        "--select-tolerance is event-tstar's bound; the resumed run's --select-rule is reward");
  if (o.select_average > 0 && o.select_every == 0)
    return Error::invalid_argument(
        "--select-average averages the selection's candidates: the resumed run has no "
        "selection rounds (--select-every 0)");
  if (o.scenario_path.empty())  // older checkpoints: their policy's provenance, if any
    o.scenario_path = p.policy().provenance().scenario_file();
  if (o.scenario_path.empty())
    return Error::invalid_argument(
        "--scenario is needed: the checkpoint does not record its scenario file");
  if (o.iterations < c.iteration())
    return Error::invalid_argument("--iterations " + std::to_string(o.iterations) +
                                   ": the checkpoint has done " + std::to_string(c.iteration()) +
                                   " iterations already (--iterations is the run's total)");
  return o;
}

Status check_resumed_scenario(const Checkpoint& c, const std::string& scenario_path,
                              const std::string& digest) {
  const idl::TrainerCheckpoint& p = c.proto();
  std::string saved = p.run().scenario_digest(), file = p.run().scenario_file();
  if (saved.empty()) {  // older checkpoints: their policy's provenance, if any
    saved = p.policy().provenance().scenario_digest();
    file = p.policy().provenance().scenario_file();
  }
  if (saved.empty() || saved == digest) return {};
  return Error::invalid_argument("--scenario " + scenario_path + ": digest " + digest +
                                 " contradicts the checkpoint's " + saved + " (trained on " +
                                 (file.empty() ? std::string("an unnamed file") : file) + ")");
}

}  // namespace tacc::trainer
