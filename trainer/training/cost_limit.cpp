#include "trainer/training/cost_limit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace tacc::trainer {

double mean_message_bytes(const EpisodeOutcome& episode) {
  double bytes = 0;
  int sent = 0;
  for (const auto& d : episode.decisions)
    if (d.action) bytes += d.cost, ++sent;
  return sent ? bytes / sent : 0.0;
}

void weigh_cost_before_convergence(EpisodeOutcome& episode, double weight) {
  if (weight == 1.0) return;
  for (auto& d : episode.decisions)
    if (!episode.converged || d.frame < episode.convergence_frame) d.cost *= weight;
}

CostLimit supportable_cost_limit(const agent::Scenario& s, double mean_bytes) {
  const double slots_per_msg = std::max(1.0, std::ceil(8 * mean_bytes / s.channel.mtu_bits));
  const double rounds_per_frame = 2.0 / (s.nodes.compute_frames_min + s.nodes.compute_frames_max);
  const double p_sup = std::clamp(
      s.channel.slots_per_frame / (s.num_agents() * rounds_per_frame * slots_per_msg), 0.0, 1.0);
  CostLimit c;
  c.kb_per_decision = p_sup * mean_bytes / 1000.0;
  char text[320];
  std::snprintf(text, sizeof text,
                "c_sup = p_sup * E[message] = %.3f * %.0f B = %.1f B per decision "
                "(p_sup = %d slots / (%d agents * %.2f rounds/frame * %.0f slots/message))",
                p_sup, mean_bytes, 1000 * c.kb_per_decision, s.channel.slots_per_frame,
                s.num_agents(), rounds_per_frame, slots_per_msg);
  c.derivation = text;
  return c;
}

CostLimit derive_cost_limit(const idl::Scenario& file, const agent::Scenario& scenario,
                            uint64_t seed, const agent::GatePolicy& policy) {
  const auto warm = run_episode(file, seed + 999'999, policy, false);
  return supportable_cost_limit(scenario, mean_message_bytes(warm));
}

CostLimit given_cost_limit(double kb_per_decision, const std::string& source) {
  char text[320];
  std::snprintf(text, sizeof text, "c_sup = %.1f B per decision (%s)", 1000 * kb_per_decision,
                source.c_str());
  return {kb_per_decision, text};
}

}  // namespace tacc::trainer
