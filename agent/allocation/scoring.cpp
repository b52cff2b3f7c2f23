#include "agent/allocation/scoring.hpp"

#include <cmath>
#include <limits>

namespace tacc::agent {

Scorer::Scorer(const Scenario& s, int agent)
    : agent_(agent), capacity_(s.agents[agent].capacity), discount_(s.discount) {
  const AgentSpec& a = s.agents[agent];
  const int m = s.num_tasks();
  weight_.resize(m);
  travel_s_.resize(m);
  service_s_.resize(m);
  service_discount_.resize(m);
  deadline_s_.resize(m);
  for (int k = 0; k < m; ++k) {
    const TaskSpec& t = s.tasks[k];
    const double d = distance(a.start, t.position);
    travel_s_[k] = d / a.speed_mps;
    const double static_reward = t.base_reward * std::exp(-d / t.distance_scale_m);
    weight_[k] = static_reward * std::pow(discount_, travel_s_[k]);
    service_s_[k] = t.service_time_s;
    service_discount_[k] = std::pow(discount_, t.service_time_s);
    deadline_s_[k] = t.deadline_s ? *t.deadline_s : std::numeric_limits<double>::infinity();
  }
}

double Scorer::path_score(std::span<const int> path) const {
  double score = 0.0, wait_s = 0.0, factor = 1.0;
  for (int k : path) {
    if (travel_s_[k] + wait_s <= deadline_s_[k]) score += weight_[k] * factor;
    wait_s += service_s_[k];
    factor *= service_discount_[k];
  }
  return score;
}

double Scorer::arrival_time_s(std::span<const int> path, int index) const {
  double wait_s = 0.0;
  for (int i = 0; i < index; ++i) wait_s += service_s_[path[i]];
  return travel_s_[path[index]] + wait_s;
}

Scorer::Insertion Scorer::best_insertion(std::span<const int> path, int task) const {
  const int n = static_cast<int>(path.size());
  Insertion best;
  double wait_s = 0.0, factor = 1.0;  // service time and discount of path[0..l)
  for (int l = 0; l <= n; ++l) {
    bool feasible = travel_s_[task] + wait_s <= deadline_s_[task];
    double gain = weight_[task] * factor;
    // Tasks from l on are delayed by the new task's service time.
    double w_after = wait_s, f_after = factor;
    for (int i = l; i < n && feasible; ++i) {
      const int k = path[i];
      if (travel_s_[k] + w_after + service_s_[task] > deadline_s_[k]) feasible = false;
      gain -= weight_[k] * f_after * (1.0 - service_discount_[task]);
      w_after += service_s_[k];
      f_after *= service_discount_[k];
    }
    if (feasible && (!best.feasible() || gain > best.gain)) best = {gain, l};
    if (l < n) {
      wait_s += service_s_[path[l]];
      factor *= service_discount_[path[l]];
    }
  }
  return best;
}

}  // namespace tacc::agent
