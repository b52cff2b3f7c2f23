// tacc_bench_gate: the learned gate's cost per decision (observation features plus MLP inference,
// aim: under 1 us) on a 30-agent swarm's state, and the in-process training throughput (agent
// decisions per second, episodes of swarm_30uav.json on the given threads). Prints figures only.
//   tacc_bench_gate [--decisions N] [--episodes E] [--threads T]
#include <chrono>
#include <cstdio>
#include <thread>

#include "agent/common/cli_flags.hpp"
#include "agent/gate/observation.hpp"
#include "agent/scenario/scenario_generator.hpp"
#include "trainer/env/inprocess.hpp"
#include "trainer/rl/mocpo.hpp"

int main(int argc, char** argv) {
  using namespace tacc;
  using Clock = std::chrono::steady_clock;
  auto flags = Flags::parse(argc, argv, {"decisions", "episodes", "threads"});
  if (!flags) return 2;
  const int decisions = static_cast<int>(*flags->get_int("decisions", 200000, 1, 100'000'000));
  const int episodes = static_cast<int>(*flags->get_int("episodes", 8, 1, 10000));
  const int threads = static_cast<int>(*flags->get_int("threads", 2, 1, 64));

  // A 30-agent, 60-task state: the agent has heard everyone and knows their claims.
  agent::GeneratorOptions g;
  g.num_agents = 30;
  g.num_tasks = 60;
  auto s = *agent::resolve_scenario(agent::generate_scenario(g), 1);
  agent::AllocationAgent me(s, 0, {});
  me.compute(1);
  agent::ObservationTracker tracker(30, 60, 0, 400);
  for (int k = 1; k < 30; ++k) {
    agent::AllocationAgent other(s, k, {});
    other.compute(1);
    auto m = other.outgoing(1);
    if (m) tracker.on_message(*m, 5);
  }
  const auto pending = me.pending_entries(1);
  const agent::MlpShape shape = trainer::MocpoOptions{}.actor;  // what tacc_trainer trains
  const agent::GatePolicy policy = agent::GatePolicy::initial(shape, 1);
  const agent::ChannelFeedback fb{1, 4, 0.4, true};
  const agent::SendState send{true, 2, 10};
  double sink = 0;
  auto t0 = Clock::now();
  for (int i = 0; i < decisions; ++i) sink += tracker.observe(me, pending, 6, fb, send)(0);
  const double features_us =
      std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / decisions;
  t0 = Clock::now();
  for (int i = 0; i < decisions / 20; ++i)
    sink += tracker.observe_reference(me, pending, 6, fb, send)(0);
  const double reference_us =
      std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / (decisions / 20);
  const agent::Observation o = tracker.observe(me, pending, 6, fb, send);
  t0 = Clock::now();
  for (int i = 0; i < decisions; ++i) sink += policy.transmit_probability(o);
  const double infer_us =
      std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / decisions;

  // With churn: before each decision one neighbour's message arrives and changes the agent's
  // beliefs (ACBBA messages of a 30-agent all-to-all exchange, replayed in order); the message's
  // bookkeeping (on_message) and the decision are timed, the agent's own merge is not.
  std::vector<agent::BidMessage> traffic;
  {
    std::vector<agent::AllocationAgent> swarm;
    for (int k = 0; k < 30; ++k) swarm.emplace_back(s, k, agent::AllocationOptions{});
    for (int step = 1; step <= 12; ++step) {
      std::vector<agent::BidMessage> sent;
      for (int k = 1; k < 30; ++k) {
        swarm[k].compute(step);
        if (auto m = swarm[k].outgoing(step)) sent.push_back(*m);
      }
      for (const auto& m : sent)
        for (int k = 1; k < 30; ++k) (void)swarm[k].receive(m, step);
      traffic.insert(traffic.end(), sent.begin(), sent.end());
    }
  }
  // Replayed from the start, with a fresh agent and tracker, until `decisions` are timed.
  const int per_replay = static_cast<int>(traffic.size());
  const int replays = std::max(1, decisions / 20 / per_replay);
  const int churn = replays * per_replay;
  std::vector<agent::BidEntry> out;
  double churn_s = 0;
  for (int r = 0; r < replays; ++r) {
    agent::AllocationAgent fresh(s, 0, {});
    agent::ObservationTracker churn_tracker(30, 60, 0, 400);
    for (int i = 0; i < per_replay; ++i) {
      const int frame = 2 + i / 29;
      (void)fresh.receive(traffic[i], frame);
      fresh.compute(frame);
      fresh.pending_entries(frame, &out);
      const auto a = Clock::now();
      churn_tracker.on_message(traffic[i], frame);
      sink += churn_tracker.observe(fresh, out, frame, fb, send)(0);
      churn_s += std::chrono::duration<double>(Clock::now() - a).count();
    }
  }
  const auto c0 = Clock::now();  // the cost of reading the clock, subtracted
  for (int i = 0; i < churn; ++i) sink += std::chrono::duration<double>(Clock::now() - c0).count();
  const double clock_us =
      std::chrono::duration<double, std::micro>(Clock::now() - c0).count() / churn;
  const double churn_us = std::max(0.0, 1e6 * churn_s / churn - clock_us);

  std::printf(
      "features per decision:  %.3f us  (30 neighbours heard, %zu entries to send; %.3f us "
      "computed from the definitions)\n",
      features_us, pending.size(), reference_us);
  std::printf(
      "  with churn:           %.3f us  (one message in and belief changes per decision, "
      "%d decisions)\n",
      churn_us, churn);
  std::printf("inference per decision: %.3f us  (%dx%d tanh MLP)\n", infer_us, shape.layers,
              shape.hidden);
  std::printf("features + inference:   %.3f us, with churn %.3f us  (aim: under 1 us)\n",
              features_us + infer_us, churn_us + infer_us);

  auto file = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) +
                                        "/launch/scenarios/swarm_30uav.json");
  if (!file) return 1;
  std::vector<size_t> counts(episodes, 0);
  t0 = Clock::now();
  trainer::parallel_for(episodes, threads, [&](int e) {
    counts[e] = trainer::run_episode(*file, 100 + e, policy, false).decisions.size();
  });
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  size_t total = 0;
  for (size_t c : counts) total += c;
  std::printf(
      "in-process training episodes: %d x swarm_30uav on %d threads: %.0f decisions/s (%.2f s)\n",
      episodes, threads, total / wall, wall);
  std::printf("over DDS: see tacc_bench_training\n");
  return sink == 12345.678 ? 1 : 0;
}
