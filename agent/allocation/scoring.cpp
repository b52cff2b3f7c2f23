#include "agent/allocation/scoring.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tacc::agent {

namespace {

// Gains equal to this relative precision are ties (path reading); tours within this are equal.
constexpr double kGainTieRelative = 1e-12;
constexpr double kTourTieM = 1e-9;

bool same_gain(double a, double b) {
  return std::abs(a - b) <= kGainTieRelative * std::max(std::abs(a), std::abs(b));
}

}  // namespace

Scorer::Scorer(const Scenario& s, int agent)
    : agent_(agent),
      capacity_(s.agents[agent].capacity),
      reading_(s.distance_reading),
      discount_(s.discount),
      log_discount_(std::log(s.discount)),
      speed_mps_(s.agents[agent].speed_mps),
      start_(s.agents[agent].start) {
  const AgentSpec& a = s.agents[agent];
  const int m = s.num_tasks();
  position_.resize(m);
  start_distance_m_.resize(m);
  base_reward_.resize(m);
  distance_scale_m_.resize(m);
  weight_.resize(m);
  travel_s_.resize(m);
  service_s_.resize(m);
  service_discount_.resize(m);
  deadline_s_.resize(m);
  for (int k = 0; k < m; ++k) {
    const TaskSpec& t = s.tasks[k];
    const double d = distance(a.start, t.position);
    position_[k] = t.position;
    start_distance_m_[k] = d;
    base_reward_[k] = t.base_reward;
    distance_scale_m_[k] = t.distance_scale_m;
    travel_s_[k] = d / a.speed_mps;
    const double static_reward = t.base_reward * std::exp(-d / t.distance_scale_m);
    weight_[k] = static_reward * std::pow(discount_, travel_s_[k]);
    service_s_[k] = t.service_time_s;
    service_discount_[k] = std::pow(discount_, t.service_time_s);
    deadline_s_[k] = t.deadline_s ? *t.deadline_s : std::numeric_limits<double>::infinity();
  }
}

double Scorer::leg_m(int from, int to) const {
  return from < 0 ? start_distance_m_[to] : distance(position_[from], position_[to]);
}

double Scorer::term(int k, double d_m, double tau_s) const {
  if (tau_s > deadline_s_[k]) return 0.0;
  return base_reward_[k] * std::exp(tau_s * log_discount_ - d_m / distance_scale_m_[k]);
}

double Scorer::path_score(std::span<const int> path) const {
  double score = 0.0;
  if (reading_ == DistanceReading::kStart) {
    double wait_s = 0.0, factor = 1.0;
    for (int k : path) {
      if (travel_s_[k] + wait_s <= deadline_s_[k]) score += weight_[k] * factor;
      wait_s += service_s_[k];
      factor *= service_discount_[k];
    }
    return score;
  }
  // Flown: t advances leg by leg and by each service time, exactly as the flight model does.
  double d_m = 0.0, t_s = 0.0;
  int at = -1;
  for (int k : path) {
    const double leg = leg_m(at, k);
    d_m += leg;
    t_s += leg / speed_mps_;
    score += term(k, d_m, t_s);
    t_s += service_s_[k];
    at = k;
  }
  return score;
}

double Scorer::arrival_time_s(std::span<const int> path, int index) const {
  if (reading_ == DistanceReading::kStart) {
    double wait_s = 0.0;
    for (int i = 0; i < index; ++i) wait_s += service_s_[path[i]];
    return travel_s_[path[index]] + wait_s;
  }
  double t_s = 0.0;
  int at = -1;
  for (int i = 0; i <= index; ++i) {
    if (i > 0) t_s += service_s_[at];
    t_s += leg_m(at, path[i]) / speed_mps_;
    at = path[i];
  }
  return t_s;
}

double Scorer::tour_length_m(std::span<const int> path) const {
  double d_m = 0.0;
  int at = -1;
  for (int k : path) {
    d_m += leg_m(at, k);
    at = k;
  }
  return d_m;
}

Scorer::Insertion Scorer::best_insertion(std::span<const int> path, int task) const {
  if (reading_ == DistanceReading::kStart) return best_insertion_start(path, task);
  thread_local PreparedPath prepared;
  prepare(path, &prepared);
  return best_insertion_path(prepared, task);
}

Scorer::Insertion Scorer::best_insertion(const PreparedPath& prepared, int task) const {
  return reading_ == DistanceReading::kStart ? best_insertion_start(prepared.path, task)
                                             : best_insertion_path(prepared, task);
}

void Scorer::prepare(std::span<const int> path, PreparedPath* out) const {
  const int n = static_cast<int>(path.size());
  out->path.assign(path.begin(), path.end());
  if (reading_ == DistanceReading::kStart) return;
  out->leg_m.resize(n);
  out->d_m.resize(n);
  out->t_s.resize(n);
  out->value.resize(n);
  out->tail.assign(n + 1, 0.0);
  // Flown exactly as path_score() flies it.
  double d_m = 0.0, t_s = 0.0;
  for (int i = 0; i < n; ++i) {
    const double leg = leg_m(i == 0 ? -1 : path[i - 1], path[i]);
    d_m += leg;
    t_s += leg / speed_mps_;
    out->leg_m[i] = leg;
    out->d_m[i] = d_m;
    out->t_s[i] = t_s;
    out->value[i] = term(path[i], d_m, t_s);
    t_s += service_s_[path[i]];
  }
  for (int i = n - 1; i >= 0; --i) out->tail[i] = out->tail[i + 1] + out->value[i];
}

Scorer::Insertion Scorer::best_insertion_start(std::span<const int> path, int task) const {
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

Scorer::Insertion Scorer::best_insertion_path(const PreparedPath& p, int task) const {
  const std::vector<int>& path = p.path;
  const int n = static_cast<int>(path.size());
  Insertion best;
  double best_tour_m = 0.0;
  for (int l = 0; l <= n; ++l) {
    const int prev = l == 0 ? -1 : path[l - 1];
    // Leave prev (or the start) when the current path does, fly to the task, then on, with the
    // additions path_score() makes for the new path: a position judged feasible here is on time
    // when the new path is flown.
    double cd = l == 0 ? 0.0 : p.d_m[l - 1];
    double ct = l == 0 ? 0.0 : p.t_s[l - 1] + service_s_[prev];
    const double leg = leg_m(prev, task);
    cd += leg;
    ct += leg / speed_mps_;
    if (ct > deadline_s_[task]) continue;
    double new_value = term(task, cd, ct);
    ct += service_s_[task];
    bool feasible = true;
    if (l < n) {
      // Every later task is reached after the same extra distance and time; its term is scaled
      // by exp(-extra_d / scale) * phi^extra_t (one exp per distance scale).
      double extra_d = 0.0, extra_t = 0.0, scale = 0.0, factor = 1.0;
      for (int i = l; i < n && feasible; ++i) {
        const int k = path[i];
        const double lk = i == l ? distance(position_[task], position_[k]) : p.leg_m[i];
        cd += lk;
        ct += lk / speed_mps_;
        feasible = ct <= deadline_s_[k];
        if (i == l) {
          extra_d = cd - p.d_m[l];
          extra_t = ct - p.t_s[l];
        }
        if (distance_scale_m_[k] != scale) {
          scale = distance_scale_m_[k];
          factor = std::exp(extra_t * log_discount_ - extra_d / scale);
        }
        new_value += p.value[i] * factor;
        ct += service_s_[k];
      }
    }
    if (!feasible) continue;
    const double gain = new_value - p.tail[l];
    // cd is now the new path's tour length.
    bool take = !best.feasible() || gain > best.gain;
    if (best.feasible() && same_gain(gain, best.gain))
      take = cd <= best_tour_m + kTourTieM;  // the shorter tour, then the later position
    if (take) {
      best = {gain, l};
      best_tour_m = cd;
    }
  }
  return best;
}

}  // namespace tacc::agent
