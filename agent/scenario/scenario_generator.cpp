#include "agent/scenario/scenario_generator.hpp"

#include <algorithm>

#include "agent/common/random.hpp"

namespace tacc::agent {

idl::Scenario generate_scenario(const GeneratorOptions& o) {
  Rng rng(o.seed);
  idl::Scenario s;
  s.set_name("random_" + std::to_string(o.num_agents) + "x" + std::to_string(o.num_tasks) + "_s" +
             std::to_string(o.seed));
  s.mutable_map()->set_side_m(o.side_m);
  const int capacity =
      o.capacity > 0 ? o.capacity
                     : std::clamp((3 * o.num_tasks + 2 * o.num_agents - 1) / (2 * o.num_agents), 1,
                                  kMaxCapacity);
  for (int a = 0; a < o.num_agents; ++a) {
    auto* ag = s.add_agents();
    ag->set_id(a);
    auto* p = ag->mutable_start()->mutable_fixed();
    p->set_x(rng.uniform(0, o.side_m));
    p->set_y(rng.uniform(0, o.side_m));
    ag->set_speed_mps(o.speed_mps * rng.uniform(0.8, 1.2));
    ag->set_capacity(capacity);
  }
  for (int k = 0; k < o.num_tasks; ++k) {
    auto* t = s.add_tasks();
    t->set_id(k);
    auto* p = t->mutable_position()->mutable_fixed();
    p->set_x(rng.uniform(0, o.side_m));
    p->set_y(rng.uniform(0, o.side_m));
    t->mutable_reward()->set_base_reward(rng.uniform(0.5, 1.5));
    t->mutable_reward()->set_distance_scale_m(1000.0);
    t->set_service_time_s(o.service_time_s * rng.uniform(0.5, 1.5));
    if (rng.uniform() < o.deadline_fraction) {
      // Between the time a fast direct flight across half the map takes and four times that.
      const double base = 0.5 * o.side_m / o.speed_mps;
      t->set_deadline_s(rng.uniform(base, 4 * base));
    }
  }
  s.set_discount(o.discount);
  s.set_episode_frames(o.episode_frames);
  s.set_seed(o.seed);
  return s;
}

}  // namespace tacc::agent
