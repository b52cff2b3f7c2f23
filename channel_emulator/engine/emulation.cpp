#include "channel_emulator/engine/emulation.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "agent/common/log.hpp"
#include "agent/gate/gate_policy.hpp"
#include "channel_emulator/engine/frame_engine.hpp"
#include "channel_emulator/metrics/run_verdict.hpp"
#include "channel_emulator/record/run_output.hpp"

namespace tacc::channel {

Result<std::vector<agent::NodeKind>> parse_node_kinds(const std::string& spec,
                                                      const agent::Scenario& s) {
  const int n = s.num_agents();
  std::vector<agent::NodeKind> kinds(n);
  if (spec == "process" || spec == "virtual") {
    kinds.assign(n, spec == "process" ? agent::NodeKind::kProcess : agent::NodeKind::kVirtual);
  } else if (spec == "scenario") {
    for (int a = 0; a < n; ++a) kinds[a] = s.agents[a].node;
  } else if (spec.rfind("mixed:", 0) == 0) {
    int k = -1;
    try {
      size_t used = 0;
      k = std::stoi(spec.substr(6), &used);
      if (used != spec.size() - 6) k = -1;
    } catch (...) {
      k = -1;
    }
    if (k < 0 || k > n)
      return Error::invalid_argument("--nodes: mixed:K needs 0 <= K <= " + std::to_string(n) +
                                     ", got '" + spec + "'");
    for (int a = 0; a < n; ++a)
      kinds[a] = a < k ? agent::NodeKind::kProcess : agent::NodeKind::kVirtual;
  } else {
    return Error::invalid_argument("--nodes: must be process, virtual, mixed:K or scenario, got '" +
                                   spec + "'");
  }
  return kinds;
}

Result<idl::RunSummary> run_emulation(const agent::Scenario& s, const EmulationOptions& o,
                                      const std::vector<agent::NodeKind>& kinds,
                                      std::vector<std::unique_ptr<NodeHost>> hosts,
                                      const std::atomic<bool>* stop) {
  using Clock = std::chrono::steady_clock;
  EngineOptions eo;
  eo.seed = o.seed;
  eo.frames = o.frames;
  eo.mark_down_on_first_miss = o.clock == ClockMode::kVirtual;
  // Realtime: a node is given up after one second of emulated time without an answer.
  eo.realtime_misses_before_down = static_cast<int>(1.0 / s.channel.frame_duration_s()) + 1;
  std::vector<NodeHost*> raw;
  for (auto& h : hosts) raw.push_back(h.get());
  FrameEngine engine(s, eo, std::move(hosts));

  idl::RecordHeader header;
  header.set_format("tacc-record-1");
  *header.mutable_scenario() = agent::to_proto(s);
  header.set_seed(o.seed);
  header.set_episode(0);
  header.set_clock(o.clock == ClockMode::kVirtual ? "virtual" : "realtime");
  header.set_frames(engine.frames());
  for (int a = 0; a < s.num_agents(); ++a) {
    auto* ni = header.add_nodes();
    ni->set_node(a);
    ni->set_kind(agent::to_string(kinds[a]));
  }
  std::vector<int> absent;
  for (NodeHost* h : raw)
    for (int node : h->absent()) absent.push_back(node);
  std::sort(absent.begin(), absent.end());
  for (int node : absent) header.add_never_connected(node);
  *header.mutable_verdict_bounds() = default_verdict_bounds(
      s.channel.frame_duration_s(), o.clock == ClockMode::kRealtime, o.realtime_scale);
  idl::Provenance& provenance = *header.mutable_provenance();
  provenance = o.provenance;
  // The digest every agent checks its scenario file against (agent::scenario_digest).
  provenance.set_scenario_digest(agent::fnv1a_hex(header.scenario().SerializeAsString()));
  provenance.set_seed(o.seed);
  auto out = RunOutput::open(o.out, s, header, o.observer);
  if (!out) return out.error();

  auto protocol_counts = [&raw] {
    FrameProtocolCounts sum;
    for (NodeHost* h : raw) {
      const FrameProtocolCounts c = h->frame_protocol();
      sum.frames = std::max(sum.frames, c.frames);
      sum.round_trips += c.round_trips;
      sum.oneway_downlinks += c.oneway_downlinks;
      sum.silent_frames = std::max(sum.silent_frames, c.silent_frames);
    }
    return sum;
  };
  const FrameProtocolCounts protocol_before = protocol_counts();
  const auto t0 = Clock::now();
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(s.channel.frame_duration_s() / o.realtime_scale));
  double max_lag = 0.0;
  idl::FrameRecord rec;  // one for every frame: its memory is reused
  while (!engine.done() && !(stop && stop->load())) {
    const int f = engine.frame() + 1;
    if (o.clock == ClockMode::kRealtime) {
      const auto start = t0 + period * (f - 1);
      const auto deadline = t0 + period * f;
      const double lag = std::max(0.0, std::chrono::duration<double>(Clock::now() - start).count());
      max_lag = std::max(max_lag, lag);
      engine.set_lag(lag);
      std::this_thread::sleep_until(start);
      for (NodeHost* h : raw) h->set_deadline(deadline);
    }
    engine.step(&rec);
    if (stop && stop->load()) {  // interrupted during the frame: not recorded
      log::info("emulation", "interrupted during frame %d: the summary is of frames 1-%d", f,
                f - 1);
      break;
    }
    if (auto st = (*out)->write_frame(rec); !st) return st.error();
    if (!o.quiet && isatty(2) && (f % 50 == 0 || engine.done()))
      std::fprintf(stderr, "\r%s: frame %d/%d", log::program_name().c_str(), f, engine.frames());
  }
  if (!o.quiet && isatty(2)) std::fprintf(stderr, "\n");
  idl::RunSummary extra;
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  extra.set_wall_time_s(wall);
  extra.mutable_realtime()->set_scale(o.clock == ClockMode::kRealtime ? o.realtime_scale : 0.0);
  extra.mutable_realtime()->set_wall_time_s(wall);
  if (o.startup.dds_nodes() > 0) {
    extra.set_startup_s(o.startup.ready_s());
    *extra.mutable_startup() = o.startup;
    const FrameProtocolCounts c = protocol_counts();
    idl::FrameProtocolFigures& fp = *extra.mutable_frame_protocol();
    fp.set_lookahead(o.lookahead);
    fp.set_frames(c.frames - protocol_before.frames);
    fp.set_round_trips(c.round_trips - protocol_before.round_trips);
    fp.set_oneway_downlinks(c.oneway_downlinks - protocol_before.oneway_downlinks);
    fp.set_silent_frames(c.silent_frames - protocol_before.silent_frames);
    fp.set_dds_nodes(o.startup.dds_nodes());
    if (fp.frames() > 0)
      fp.set_round_trips_per_frame(static_cast<double>(fp.round_trips()) / fp.frames());
  }
  return (*out)->finish(extra);
}

}  // namespace tacc::channel
