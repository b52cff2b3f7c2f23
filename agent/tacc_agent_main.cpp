// tacc_agent: one UAV as its own process. Binds an AgentNode to DDS: it answers every Downlink
// of the channel with one Uplink, for the whole episode; then it exits, or (--episodes N, or 0
// for as many as the channel starts until it shuts the swarm down) waits for the next episode.
// A policy gate also follows the trainer's weights topic: between episodes it swaps to the
// newest valid PolicyWeights (a bad sample is refused with the reason and the old policy stays),
// and waits for the version the episode start asks for. With --experience it publishes every
// gate decision, numbered, on the experience topic, and an episode end with the count.
// Exit codes: 0 episodes done or stopped, 2 bad flags, scenario or episode mismatch,
// 1 DDS failure, a silent channel or missing weights, 130 interrupted.
#include <csignal>
#include <cstdio>
#include <iostream>
#include <optional>
#include <thread>

#include "agent/common/cli_flags.hpp"
#include "agent/dds/dds_participant.hpp"
#include "agent/dds/dds_wire.hpp"
#include "agent/gate/policy_follower.hpp"
#include "agent/scenario/scenario.hpp"
#include "idl/dds/tacc_ddsPubSubTypes.h"

namespace {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

constexpr const char* kUsage =
    "usage: tacc_agent --node N --scenario FILE [--domain D] [--profile XML] [--run-id R]\n"
    "         [--timeout-s S] [--gate always|full|event|random:P|policy:FILE|policy:topic]\n"
    "         [--episodes N] [--experience] [--greedy] [--quiet]\n";

int fail(const std::string& what, int code) {
  std::cerr << "tacc_agent: " << what << "\n";
  return code;
}

template <typename Cond>
bool wait_until(Cond cond, std::chrono::duration<double> timeout) {
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(timeout);
  while (!cond()) {
    if (g_stop || Clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tacc;
  auto flags = Flags::parse(
      argc, argv,
      {"node", "scenario", "domain", "profile", "run-id", "timeout-s", "gate", "episodes"},
      {"quiet", "help", "experience", "greedy"});
  if (!flags) return fail(flags.error().message + "\n" + kUsage, 2);
  if (flags->has("help")) {
    std::cout << kUsage;
    return 0;
  }
  if (!flags->has("node") || !flags->has("scenario"))
    return fail(std::string("--node and --scenario are required\n") + kUsage, 2);
  auto node_id = flags->get_int("node", 0, 0, agent::kMaxAgents - 1);
  auto domain = flags->get_int("domain", 0, 0, 232);
  auto run_id = flags->get_uint64("run-id", 0);
  auto timeout = flags->get_double("timeout-s", 30.0, 0.1, 86400.0);
  auto episodes = flags->get_int("episodes", 1, 0, 100'000'000);
  if (auto e = first_error(node_id, domain, run_id, timeout, episodes)) return fail(*e, 2);
  const bool quiet = flags->has("quiet");
  const bool experience = flags->has("experience");
  auto gate = agent::parse_gate(flags->get_or("gate", "always"));
  if (!gate) return fail(gate.error().message, 2);
  const bool policy_gate = gate->kind == agent::GateKind::kPolicy;
  if (experience && !policy_gate) return fail("--experience needs a policy gate", 2);
  if (flags->has("greedy") && !policy_gate) return fail("--greedy needs a policy gate", 2);
  gate->greedy = flags->has("greedy");
  gate->record = experience;
  auto file = agent::load_scenario_file(*flags->get("scenario"));
  if (!file) return fail(file.error().message, 2);
  if (auto st = agent::validate_scenario(*file); !st)
    return fail(*flags->get("scenario") + ": invalid scenario:\n" + st.message(), 2);
  const int id = static_cast<int>(*node_id);
  if (id >= file->agents_size())
    return fail("--node " + std::to_string(id) + ": the scenario has " +
                    std::to_string(file->agents_size()) + " agents",
                2);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  auto participant =
      agent::DdsParticipant::create({static_cast<int>(*domain), flags->get_or("profile", "")},
                                    "tacc_agent_" + std::to_string(id));
  if (!participant) return fail(participant.error().message, 1);
  auto& p = **participant;
  auto up_t = p.topic(agent::kUplinkTopic, TypeSupport(new tacc::dds::UplinkPubSubType()));
  auto down_t =
      p.topic(agent::downlink_topic(id), TypeSupport(new tacc::dds::DownlinkPubSubType()));
  auto ctl_t =
      p.topic(agent::kControlTopic, TypeSupport(new tacc::dds::EpisodeControlPubSubType()));
  auto hb_t = p.topic(agent::kHeartbeatTopic, TypeSupport(new tacc::dds::HeartbeatPubSubType()));
  for (auto* t : {&up_t, &down_t, &ctl_t, &hb_t})
    if (!*t) return fail(t->error().message, 1);
  auto up_w = p.writer(*up_t, "tacc_frame_writer");
  auto hb_w = p.writer(*hb_t, "tacc_state_writer");
  auto down_r = p.reader(*down_t, "tacc_frame_reader");
  auto ctl_r = p.reader(*ctl_t, "tacc_state_reader");
  if (!up_w || !hb_w || !down_r || !ctl_r)
    return fail((!up_w     ? up_w.error()
                 : !hb_w   ? hb_w.error()
                 : !down_r ? down_r.error()
                           : ctl_r.error())
                    .message,
                1);
  DataReader* weights_r = nullptr;
  DataWriter* experience_w = nullptr;
  if (policy_gate) {
    auto t =
        p.topic(agent::kPolicyWeightsTopic, TypeSupport(new tacc::dds::PolicyWeightsPubSubType()));
    if (!t) return fail(t.error().message, 1);
    auto r = p.reader(*t, "tacc_weights_reader");
    if (!r) return fail(r.error().message, 1);
    weights_r = *r;
  }
  if (experience) {
    auto t = p.topic(agent::kExperienceTopic, TypeSupport(new tacc::dds::ExperiencePubSubType()));
    if (!t) return fail(t.error().message, 1);
    auto w = p.writer(*t, "tacc_experience_writer");
    if (!w) return fail(w.error().message, 1);
    experience_w = *w;
  }

  // Wait for the channel's endpoints, then say hello.
  auto matched = [&] {
    PublicationMatchedStatus pm;
    SubscriptionMatchedStatus sm;
    (*up_w)->get_publication_matched_status(pm);
    (*down_r)->get_subscription_matched_status(sm);
    return pm.current_count > 0 && sm.current_count > 0;
  };
  if (!wait_until(matched, std::chrono::duration<double>(*timeout)))
    return g_stop ? 130 : fail("no channel found on domain " + std::to_string(*domain), 1);
  tacc::dds::Heartbeat hello;
  hello.node(static_cast<uint16_t>(id));
  hello.run_id(*run_id);
  hello.state(agent::kHeartbeatConnected);
  if ((*hb_w)->write(&hello) != true) return fail("cannot publish heartbeat", 1);

  // The trainer's weights: every sample offered, the newest valid one kept.
  agent::PolicyFollower follower(gate->policy);
  auto drain_weights = [&] {
    if (!weights_r) return;
    tacc::dds::PolicyWeights w;
    SampleInfo info;
    while (weights_r->take_next_sample(&w, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || (*run_id != 0 && w.run_id() != *run_id)) continue;
      if (w.version() <= follower.version()) continue;  // a repeat of what it has
      const std::string bytes(w.policy().begin(), w.policy().end());
      if (auto st = follower.offer(bytes, w.version()); !st)
        std::fprintf(stderr, "tacc_agent %d: %s; keeping version %llu\n", id, st.message().c_str(),
                     static_cast<unsigned long long>(follower.version()));
      else if (!quiet)
        std::fprintf(stderr, "tacc_agent %d: policy weights version %llu\n", id,
                     static_cast<unsigned long long>(w.version()));
    }
  };

  // Episode control. A start for a later episode that arrives early is kept for the next turn.
  std::optional<tacc::dds::EpisodeControl> next_start;
  bool shutdown = false;
  int64_t last_episode = -1;
  int64_t stopped_episode = -1;  // the last episode the channel said was over
  auto poll_control = [&] {
    SampleInfo info;
    tacc::dds::EpisodeControl c;  // samples of other runs must not overwrite what we know
    while ((*ctl_r)->take_next_sample(&c, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || (*run_id != 0 && c.run_id() != *run_id)) continue;
      if (c.command() == agent::kCommandShutdown) shutdown = true;
      if (c.command() == agent::kCommandStop)
        stopped_episode = std::max<int64_t>(stopped_episode, c.episode());
      if (c.command() == agent::kCommandStart && static_cast<int64_t>(c.episode()) > last_episode)
        next_start = c;
    }
  };
  auto control_alive = [&] {
    SubscriptionMatchedStatus sm;
    (*ctl_r)->get_subscription_matched_status(sm);
    return sm.current_count > 0;
  };

  uint64_t sequence = 0;
  int served = 0;
  while (!g_stop && (*episodes == 0 || served < *episodes)) {
    // Wait for the episode to start: as long as the channel is there, and `timeout` without it.
    auto gone_since = Clock::now();
    const auto silence =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(*timeout));
    while (!g_stop && !shutdown && !next_start) {
      poll_control();
      if (control_alive() && served > 0) gone_since = Clock::now();
      if (Clock::now() - gone_since > silence) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    if (g_stop) break;
    if (shutdown) break;
    if (!next_start) {
      if (served == 0) return fail("the channel never started the episode", 1);
      return fail("the channel went away between episodes", 1);
    }
    const tacc::dds::EpisodeControl start = *next_start;
    next_start.reset();
    const uint64_t run = start.run_id();
    const uint32_t episode = start.episode();
    last_episode = episode;
    auto scenario = agent::resolve_scenario(*file, start.seed());
    if (!scenario) return fail(scenario.error().message, 2);
    const std::string digest =
        agent::scenario_digest(agent::to_proto(*scenario).SerializeAsString());
    if (digest != start.scenario_digest().to_string())
      return fail("scenario mismatch: this file resolves to " + digest + ", the channel runs " +
                      start.scenario_digest().to_string(),
                  2);
    const int frames = static_cast<int>(start.frames());

    agent::AgentNodeOptions options;
    options.allocation = agent::allocation_options_for(*scenario);
    options.gate = *gate;
    if (policy_gate) {
      drain_weights();
      const uint64_t want = start.policy_version();
      if (follower.version() < want && !wait_until(
                                           [&] {
                                             drain_weights();
                                             return follower.version() >= want;
                                           },
                                           std::chrono::duration<double>(*timeout)))
        return g_stop
                   ? 130
                   : fail("episode " + std::to_string(episode) + " needs policy weights version " +
                              std::to_string(want) + ", have " + std::to_string(follower.version()),
                          1);
      if (!follower.current())
        return fail("--gate policy:topic: no policy weights received for episode " +
                        std::to_string(episode),
                    1);
      if (want != 0 && follower.version() != want)
        std::fprintf(stderr,
                     "tacc_agent %d: holds policy weights version %llu (not from this trainer?), "
                     "episode %u needs %llu; the channel will not start it with this node\n",
                     id, static_cast<unsigned long long>(follower.version()), episode,
                     static_cast<unsigned long long>(want));
      options.gate.policy = follower.current();
    }
    agent::AgentNode node(*scenario, id, start.seed(), options);
    tacc::dds::Heartbeat ready = hello;
    ready.run_id(run);
    ready.state(agent::kHeartbeatReady);
    ready.episode(episode);
    ready.policy_version(follower.version());
    ready.scenario_digest(digest);
    if ((*hb_w)->write(&ready) != true) return fail("cannot publish heartbeat", 1);
    if (!quiet)
      std::fprintf(stderr, "tacc_agent %d: episode %u started (%d frames)\n", id, episode, frames);

    tacc::dds::Downlink down;
    tacc::dds::Uplink up;
    int expected = 1;
    auto last_heard = Clock::now();
    while (!g_stop && expected <= frames) {
      poll_control();
      if (shutdown || next_start) break;
      if (stopped_episode >= static_cast<int64_t>(episode)) break;
      if (!(*down_r)->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 200'000'000))) {
        if (Clock::now() - last_heard > silence) return fail("the channel went silent", 1);
        continue;
      }
      SampleInfo info;
      while (!g_stop && (*down_r)->take_next_sample(&down, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data || down.run_id() != run || down.node() != id ||
            down.episode() != episode)
          continue;
        last_heard = Clock::now();
        const int f = static_cast<int>(down.frame());
        if (f < expected) continue;  // a duplicate
        auto deliveries = agent::from_wire(down);
        while (expected <= f) {
          // Frames lost on the way (a realtime node far behind) are stepped with no deliveries.
          static const std::vector<agent::ReceivedMessage> kNone;
          const bool current = expected == f;
          agent::NodeFrameOutput out =
              node.step(expected, current && deliveries ? *deliveries : kNone,
                        current ? agent::feedback_from_wire(down) : agent::ChannelFeedback{});
          if (current && !deliveries) ++out.rejected_messages;
          if (auto st = agent::to_wire(out, run, episode, &up); !st) {
            std::fprintf(stderr, "tacc_agent %d: frame %d: %s; not transmitting\n", id, expected,
                         st.message().c_str());
            out.transmit = false;
            out.message.clear();
            (void)agent::to_wire(out, run, episode, &up);
          }
          if (!(*up_w)->write(&up))
            std::fprintf(stderr, "tacc_agent %d: frame %d: uplink write failed\n", id, expected);
          ++expected;
        }
      }
    }
    ++served;
    if (experience_w) {
      // After the channel's stop: a burst of experience while other agents still send their
      // last uplinks would cost them a repair round.
      wait_until(
          [&] {
            poll_control();
            return shutdown || next_start || stopped_episode >= static_cast<int64_t>(episode);
          },
          std::chrono::duration<double>(*timeout));
      // Every decision of the episode, then its end: reliable and keep-all, numbered from 1.
      tacc::dds::Experience x;
      x.run_id(run);
      for (const agent::GateDecision& d : node.decisions()) {
        agent::to_wire(d, id, episode, follower.version(), &x);
        x.sequence_number(++sequence);
        if (!experience_w->write(&x))
          std::fprintf(stderr, "tacc_agent %d: experience sample %llu not written\n", id,
                       static_cast<unsigned long long>(sequence));
      }
      tacc::dds::Experience end;
      end.node(static_cast<uint16_t>(id));
      end.run_id(run);
      end.episode(episode);
      end.kind(agent::kExperienceEpisodeEnd);
      end.policy_version(follower.version());
      end.decisions(static_cast<uint32_t>(node.decisions().size()));
      end.sequence_number(++sequence);
      if (!experience_w->write(&end))
        std::fprintf(stderr, "tacc_agent %d: experience episode end not written\n", id);
    }
    if (!quiet)
      std::fprintf(stderr, "tacc_agent %d: episode %u done after %d frames, %d rounds\n", id,
                   episode, expected - 1, node.rounds());
  }
  // Let the last uplinks and experience reach their readers before the participant goes.
  (*up_w)->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  if (experience_w) experience_w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0));
  return g_stop ? 130 : 0;
}
