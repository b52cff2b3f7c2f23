#include "agent/dds/agent_client.hpp"

#include <algorithm>
#include <chrono>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <thread>
#include <utility>
#include <vector>

#include "agent/common/log.hpp"
#include "agent/dds/contract.hpp"
#include "agent/dds/dds_participant.hpp"
#include "agent/dds/dds_wire.hpp"
#include "agent/dds/security.hpp"
#include "agent/scenario/scenario.hpp"
#include "idl/dds/tacc_ddsPubSubTypes.h"

namespace tacc::agent {

namespace {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;
using Clock = std::chrono::steady_clock;

constexpr const char* kLog = "agent_client";
// How often a heartbeat the channel has not acted on yet (hello, ready) is written again.
constexpr std::chrono::milliseconds kSayAgain{500};

template <typename PubSubType>
Result<Topic*> make_topic(DdsParticipant& p, const std::string& name) {
  return p.topic(name, TypeSupport(new PubSubType()));
}

unsigned long long ull(uint64_t v) { return static_cast<unsigned long long>(v); }

}  // namespace

Status validate(const AgentClientOptions& o) {
  const bool policy_gate = o.gate.kind == GateKind::kPolicy;
  if (o.experience && !policy_gate)
    return Error::invalid_argument("--experience needs a policy gate");
  if (o.greedy && !policy_gate) return Error::invalid_argument("--greedy needs a policy gate");
  if (o.interface_address.empty() != o.server_address.empty())
    return Error::invalid_argument("--interface and --server: one needs the other");
  for (const auto& [flag, address] : {std::pair{"--interface", &o.interface_address},
                                      std::pair{"--server", &o.server_address}})
    if (!address->empty())
      if (auto st = check_host_address(flag, *address); !st) return st;
  return {};
}

AgentClient::AgentClient(const AgentClientOptions& options, const std::atomic<bool>* stop)
    : options_(options), gate_(options.gate), stop_(stop), follower_(options.gate.policy) {
  gate_.greedy = options.greedy;
  gate_.record = options.experience;
}

AgentClient::~AgentClient() = default;

template <typename Cond>
bool AgentClient::wait_until(Cond cond) const {
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(options_.timeout_s));
  while (!cond()) {
    if (stopping() || Clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

Status AgentClient::run() {
  if (auto st = validate(options_); !st) return st;
  if (auto st = load_scenario(); !st) return st;
  if (auto st = connect(); !st) return st;
  if (auto st = connect_training(); !st) return st;
  if (auto st = say_hello(); !st) return st;
  while (!stopping() && (options_.episodes == 0 || served_ < options_.episodes)) {
    auto start = wait_for_start();
    if (!start) return start.error();
    if (!*start) break;
    if (auto st = serve_episode(**start); !st) return st;
  }
  // Let the last uplinks and experience reach their readers before the participant goes.
  uplink_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  if (experience_) experience_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0));
  if (stopping()) return Error::interrupted("interrupted");
  return {};
}

Status AgentClient::load_scenario() {
  auto file = load_scenario_file(options_.scenario_path);
  if (!file) return file.error();
  if (auto st = validate_scenario(*file); !st)
    return Error::invalid_argument(options_.scenario_path + ": invalid scenario:\n" + st.message());
  if (options_.node < 0 || options_.node >= file->agents_size())
    return Error::invalid_argument("--node " + std::to_string(options_.node) +
                                   ": the scenario has " + std::to_string(file->agents_size()) +
                                   " agents");
  file_ = std::move(*file);
  return {};
}

Status AgentClient::connect() {
  const int id = options_.node;
  DdsConfig config;
  config.domain = options_.domain;
  config.profile_file = options_.profile;
  config.addresses = {options_.interface_address, options_.server_address};
  config.security_dir = options_.security_dir;
  config.identity = node_identity(id);
  auto participant = DdsParticipant::create(config, "tacc_agent_" + std::to_string(id));
  if (!participant) return participant.error();
  participant_ = std::move(*participant);
  DdsParticipant& p = *participant_;
  auto up_t = make_topic<dds::UplinkPubSubType>(p, kUplinkTopic);
  if (!up_t) return up_t.error();
  auto down_t = make_topic<dds::DownlinkPubSubType>(p, downlink_topic(id));
  if (!down_t) return down_t.error();
  auto ctl_t = make_topic<dds::EpisodeControlPubSubType>(p, kControlTopic);
  if (!ctl_t) return ctl_t.error();
  auto hb_t = make_topic<dds::HeartbeatPubSubType>(p, kHeartbeatTopic);
  if (!hb_t) return hb_t.error();
  // This node's samples on the shared topics go in its own partition.
  auto up_w = p.writer(*up_t, kFrameWriterProfile, node_partition(id));
  if (!up_w) return up_w.error();
  auto hb_w = p.writer(*hb_t, kStateWriterProfile, node_partition(id));
  if (!hb_w) return hb_w.error();
  auto down_r = p.reader(*down_t, kFrameReaderProfile);
  if (!down_r) return down_r.error();
  auto ctl_r = p.reader(*ctl_t, kStateReaderProfile);
  if (!ctl_r) return ctl_r.error();
  uplink_ = *up_w;
  heartbeat_ = *hb_w;
  downlink_ = *down_r;
  control_ = *ctl_r;
  return {};
}

Status AgentClient::connect_training() {
  DdsParticipant& p = *participant_;
  if (gate_.kind == GateKind::kPolicy) {
    auto t = make_topic<dds::PolicyWeightsPubSubType>(p, kPolicyWeightsTopic);
    if (!t) return t.error();
    auto r = p.reader(*t, kWeightsReaderProfile);
    if (!r) return r.error();
    weights_ = *r;
  }
  if (options_.experience) {
    auto t = make_topic<dds::ExperiencePubSubType>(p, kExperienceTopic);
    if (!t) return t.error();
    auto w = p.writer(*t, kExperienceWriterProfile, node_partition(options_.node));
    if (!w) return w.error();
    experience_ = *w;
  }
  return {};
}

Status AgentClient::say_hello() {
  // Wait for the channel's endpoints (the control topic's too: a node that says hello must hear
  // the episode start), then say hello. Blocked on the match statuses rather than polled: a
  // hundred agents polling while they start cost more CPU than their discovery.
  WaitSet matches;
  StatusCondition& up_matched = uplink_->get_statuscondition();
  StatusCondition& down_matched = downlink_->get_statuscondition();
  StatusCondition& control_matched = control_->get_statuscondition();
  up_matched.set_enabled_statuses(StatusMask::publication_matched());
  down_matched.set_enabled_statuses(StatusMask::subscription_matched());
  control_matched.set_enabled_statuses(StatusMask::subscription_matched());
  matches.attach_condition(up_matched);
  matches.attach_condition(down_matched);
  matches.attach_condition(control_matched);
  auto matched = [&] {
    PublicationMatchedStatus pm;
    SubscriptionMatchedStatus sm, cm;
    uplink_->get_publication_matched_status(pm);
    downlink_->get_subscription_matched_status(sm);
    control_->get_subscription_matched_status(cm);
    if (pm.current_count > 0 && sm.current_count > 0 && cm.current_count > 0) return true;
    ConditionSeq active;
    matches.wait(active, eprosima::fastrtps::Duration_t(0, 100'000'000));
    return false;
  };
  const bool found = wait_until(matched);
  for (StatusCondition* c : {&up_matched, &down_matched, &control_matched}) {
    matches.detach_condition(*c);
    c->set_enabled_statuses(StatusMask::all());
  }
  if (!found) {
    if (stopping()) return Error::interrupted("interrupted");
    return Error::unavailable("no channel found on domain " + std::to_string(options_.domain));
  }
  hello_.node(static_cast<uint16_t>(options_.node));
  hello_.run_id(options_.run_id);
  hello_.state(kHeartbeatConnected);
  if (heartbeat_->write(&hello_) != true) return Error::unavailable("cannot publish heartbeat");
  return {};
}

void AgentClient::drain_weights() {
  // The trainer's weights: every sample offered, the newest valid one kept.
  if (!weights_) return;
  dds::PolicyWeights w;
  SampleInfo info;
  while (weights_->take_next_sample(&w, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data || (options_.run_id != 0 && w.run_id() != options_.run_id)) continue;
    if (w.version() <= follower_.version()) continue;  // a repeat of what it has
    const std::string bytes(w.policy().begin(), w.policy().end());
    if (auto st = follower_.offer(bytes, w.version()); !st)
      log::warning(kLog, "node %d: %s; keeping version %llu", options_.node, st.message().c_str(),
                   ull(follower_.version()));
    else if (!options_.quiet)
      log::info(kLog, "node %d: policy weights version %llu", options_.node, ull(w.version()));
  }
}

void AgentClient::poll_control() {
  SampleInfo info;
  dds::EpisodeControl c;  // samples of other runs must not overwrite what we know
  while (control_->take_next_sample(&c, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data || (options_.run_id != 0 && c.run_id() != options_.run_id)) continue;
    if (c.command() == kCommandShutdown) shutdown_ = true;
    if (c.command() == kCommandStop)
      stopped_episode_ = std::max<int64_t>(stopped_episode_, c.episode());
    if (c.command() == kCommandStart && static_cast<int64_t>(c.episode()) > last_episode_)
      next_start_ = c;
  }
}

bool AgentClient::control_alive() const {
  SubscriptionMatchedStatus sm;
  control_->get_subscription_matched_status(sm);
  return sm.current_count > 0;
}

Result<std::optional<dds::EpisodeControl>> AgentClient::wait_for_start() {
  // As long as the channel is there, and `timeout` without it.
  auto gone_since = Clock::now();
  auto said = Clock::now();
  const auto silence = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.timeout_s));
  while (!stopping() && !shutdown_ && !next_start_) {
    poll_control();
    if (control_alive() && served_ > 0) gone_since = Clock::now();
    if (Clock::now() - gone_since > silence) break;
    // Until the first start the hello is said again now and then: the channel keeps one
    // heartbeat per node and takes it every few ms, and another writer's sample for this node
    // (an agent of another run on this domain, waiting for its own channel) can take its place
    // before it is taken (seen: "node 0 never connected").
    if (served_ == 0 && Clock::now() - said > kSayAgain) {
      heartbeat_->write(&hello_);
      said = Clock::now();
    }
    control_->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 50'000'000));
  }
  if (stopping() || shutdown_) return std::optional<dds::EpisodeControl>();
  if (!next_start_)
    return Error::unavailable(served_ == 0 ? "the channel never started the episode"
                                           : "the channel went away between episodes");
  std::optional<dds::EpisodeControl> start = std::move(next_start_);
  next_start_.reset();
  return start;
}

Status AgentClient::serve_episode(const dds::EpisodeControl& start) {
  const int id = options_.node;
  const uint64_t run = start.run_id();
  const uint32_t episode = start.episode();
  last_episode_ = episode;
  auto scenario = resolve_scenario(file_, start.seed());
  if (!scenario) return scenario.error();
  const std::string digest = scenario_digest(to_proto(*scenario).SerializeAsString());
  if (digest != start.scenario_digest().to_string())
    return Error::invalid_argument("scenario mismatch: this file resolves to " + digest +
                                   ", the channel runs " + start.scenario_digest().to_string());
  const int frames = static_cast<int>(start.frames());
  lookahead_ = start.lookahead();

  AgentNodeOptions options;
  options.allocation = allocation_options_for(*scenario);
  options.gate = gate_;
  if (gate_.kind == GateKind::kPolicy)
    if (auto st = take_policy(episode, start.policy_version(), &options.gate); !st) return st;
  AgentNode node(*scenario, id, start.seed(), options);
  ready_ = hello_;
  ready_.run_id(run);
  ready_.state(kHeartbeatReady);
  ready_.episode(episode);
  ready_.policy_version(follower_.version());
  ready_.scenario_digest(digest);
  if (heartbeat_->write(&ready_) != true) return Error::unavailable("cannot publish heartbeat");
  if (!options_.quiet)
    log::info(kLog, "node %d: episode %u started (%d frames)", id, episode, frames);

  auto answered = answer_frames(node, run, episode, frames);
  if (!answered) return answered.error();
  ++served_;
  if (experience_) publish_experience(node, run, episode);
  if (!options_.quiet)
    log::info(kLog, "node %d: episode %u done after %d frames, %d rounds", id, episode, *answered,
              node.rounds());
  return {};
}

Status AgentClient::take_policy(uint32_t episode, uint64_t want, GateOptions* gate) {
  drain_weights();
  if (follower_.version() < want && !wait_until([&] {
        drain_weights();
        return follower_.version() >= want;
      })) {
    if (stopping()) return Error::interrupted("interrupted");
    return Error::unavailable("episode " + std::to_string(episode) +
                              " needs policy weights version " + std::to_string(want) + ", have " +
                              std::to_string(follower_.version()));
  }
  if (!follower_.current())
    return Error::unavailable("--gate policy:topic: no policy weights received for episode " +
                              std::to_string(episode));
  if (want != 0 && follower_.version() != want)
    log::warning(kLog,
                 "node %d: holds policy weights version %llu (not from this trainer?), episode %u "
                 "needs %llu; the channel will not start it with this node",
                 options_.node, ull(follower_.version()), episode, ull(want));
  gate->policy = follower_.current();
  return {};
}

Result<int> AgentClient::answer_frames(AgentNode& node, uint64_t run, uint32_t episode,
                                       int frames) {
  const auto silence = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.timeout_s));
  int expected = 1;
  auto last_heard = Clock::now();
  bool heard = false;  // a downlink of this episode: the channel took the ready heartbeat
  auto said = Clock::now();
  while (!stopping() && expected <= frames) {
    poll_control();
    if (shutdown_ || next_start_) break;
    if (stopped_episode_ >= static_cast<int64_t>(episode)) break;
    // Ready said again until the episode's first downlink, as the hello (wait_for_start).
    if (!heard && Clock::now() - said > kSayAgain) {
      heartbeat_->write(&ready_);
      said = Clock::now();
    }
    if (!downlink_->wait_for_unread_message(
            eprosima::fastrtps::Duration_t(0, heard ? 200'000'000 : 100'000'000))) {
      // With lookahead a node may rightly hear nothing for long (its claim covers the frames):
      // silence then counts only once the channel's control writer is gone too.
      if (lookahead_ && control_alive()) last_heard = Clock::now();
      if (Clock::now() - last_heard > silence) return Error::unavailable("the channel went silent");
      continue;
    }
    SampleInfo info;
    while (!stopping() && downlink_->take_next_sample(&down_, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || down_.run_id() != run || down_.node() != options_.node ||
          down_.episode() != episode)
        continue;
      last_heard = Clock::now();
      heard = true;
      answer(node, down_, run, episode, frames, &expected);
    }
  }
  return expected - 1;
}

void AgentClient::answer(AgentNode& node, const dds::Downlink& down, uint64_t run, uint32_t episode,
                         int frames, int* expected) {
  const int id = options_.node;
  const int f = static_cast<int>(down.frame());
  if (f < *expected) return;  // a duplicate
  auto deliveries = from_wire(down);
  for (; *expected <= f; ++*expected) {
    // Frames before f: with lookahead, frames the channel skipped (their uplinks are the ones
    // the last claim implies: nothing is written); without, frames lost on the way (a realtime
    // node far behind), answered late. Both are stepped with no deliveries and no feedback:
    // with lookahead the gate decides (and reads the feedback) only in frames the channel sends
    // for, so a feature that accumulated feedback over frames would need the skipped ones.
    static const std::vector<ReceivedMessage> kNone;
    const bool current = *expected == f;
    NodeFrameOutput out = node.step(*expected, current && deliveries ? *deliveries : kNone,
                                    current ? feedback_from_wire(down) : ChannelFeedback{});
    if (current && !deliveries) ++out.rejected_messages;
    if (lookahead_ && !(current && down.reply())) continue;
    if (auto st = to_wire(out, run, episode, &up_); !st) {
      log::warning(kLog, "node %d: frame %d: %s; not transmitting", id, *expected,
                   st.message().c_str());
      out.transmit = false;
      out.message.clear();
      (void)to_wire(out, run, episode, &up_);
    }
    // Without lookahead the claim is the next frame: the channel asks every frame anyway.
    const Lookahead claim = lookahead_ ? node.lookahead(*expected, frames, kMaxLookaheadRounds)
                                       : Lookahead{*expected + 1, {}};
    to_wire(claim, &up_);
    if (!uplink_->write(&up_))
      log::warning(kLog, "node %d: frame %d: uplink write failed", id, *expected);
  }
}

void AgentClient::publish_experience(const AgentNode& node, uint64_t run, uint32_t episode) {
  const int id = options_.node;
  // After the channel's stop: a burst of experience while other agents still send their last
  // uplinks would cost them a repair round.
  wait_until([&] {
    poll_control();
    return shutdown_ || next_start_ || stopped_episode_ >= static_cast<int64_t>(episode);
  });
  // Every decision of the episode, then its end: reliable and keep-all, numbered from 1.
  dds::Experience x;
  x.run_id(run);
  for (const GateDecision& d : node.decisions()) {
    to_wire(d, id, episode, follower_.version(), &x);
    x.sequence_number(++sequence_);
    if (!experience_->write(&x))
      log::warning(kLog, "node %d: experience sample %llu not written", id, ull(sequence_));
  }
  dds::Experience end;
  end.node(static_cast<uint16_t>(id));
  end.run_id(run);
  end.episode(episode);
  end.kind(kExperienceEpisodeEnd);
  end.policy_version(follower_.version());
  end.decisions(static_cast<uint32_t>(node.decisions().size()));
  end.sequence_number(++sequence_);
  if (!experience_->write(&end))
    log::warning(kLog, "node %d: experience episode end not written", id);
}

}  // namespace tacc::agent
