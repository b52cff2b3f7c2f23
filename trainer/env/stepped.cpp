#include "trainer/env/stepped.hpp"

#include <algorithm>

namespace tacc::trainer {

SteppedEpisode::SteppedEpisode(const agent::Scenario& scenario, const SteppedOptions& options)
    : scenario_(std::make_unique<const agent::Scenario>(scenario)), options_(options) {
  const agent::Scenario& s = *scenario_;
  std::vector<int> ids(s.num_agents());
  for (int a = 0; a < s.num_agents(); ++a) ids[a] = a;
  agent::GateOptions gate;
  gate.kind = agent::GateKind::kExternal;
  gate.record = true;
  gate.feature_set = options.feature_set;
  gate.news_fits = options.news_fits;
  host_ = std::make_unique<channel::VirtualHost>(s, ids, options.seed, gate);
  std::vector<std::unique_ptr<channel::NodeHost>> hosts;
  hosts.push_back(std::make_unique<channel::BorrowedHost>(*host_));
  channel::EngineOptions eo;
  eo.seed = options.seed;
  eo.frames = options.frames;
  engine_ = std::make_unique<channel::FrameEngine>(s, eo, std::move(hosts));
  metrics_ = std::make_unique<channel::EpisodeMetrics>(s, engine_->frames());
  if (options.frames_csv) {
    idl::RecordHeader header;  // what RunAccumulator reads of it: the frames, no absent node
    header.set_frames(engine_->frames());
    accumulator_ = std::make_unique<channel::RunAccumulator>(s, header);
    csv_ = channel::RunAccumulator::csv_header();
  }
  figures_.sent_bytes.assign(s.num_agents(), 0);
  figures_.forced.assign(s.num_agents(), 0);
  figures_.first_frame = 1;
  run_to_decision();
}

Status SteppedEpisode::act(const std::vector<bool>& transmit) {
  const std::vector<int>& who = deciding();
  if (who.empty()) return Error::invalid_argument("the episode is over (reset it)");
  if (transmit.size() != who.size())
    return Error::invalid_argument("expected " + std::to_string(who.size()) +
                                   " actions (the deciding agents), got " +
                                   std::to_string(transmit.size()));
  for (size_t k = 0; k < who.size(); ++k) host_->set_action(who[k], transmit[k]);
  // A new step's figures, the per-agent vectors kept (no allocation per step).
  std::vector<int> sent = std::move(figures_.sent_bytes);
  std::vector<char> forced = std::move(figures_.forced);
  std::fill(sent.begin(), sent.end(), 0);
  std::fill(forced.begin(), forced.end(), 0);
  figures_ = StepFigures{};
  figures_.sent_bytes = std::move(sent);
  figures_.forced = std::move(forced);
  figures_.first_frame = engine_->frame();
  finish_frame();
  run_to_decision();
  return {};
}

void SteppedEpisode::run_to_decision() {
  waiting_ = false;
  while (!engine_->done()) {
    engine_->begin_frame();
    if (!host_->deciding().empty()) {
      waiting_ = true;
      return;
    }
    finish_frame();
  }
}

void SteppedEpisode::finish_frame() {
  engine_->finish_frame(&record_);  // one record reused: no per-frame allocation
  const idl::FrameRecord& rec = record_;
  const channel::FrameMetrics& m = metrics_->add(rec);
  if (accumulator_) csv_ += accumulator_->add(rec);
  const double r = frame_reward(options_.reward, m.truth);
  reward_sum_ += r;
  last_ratio_ = m.truth.conflict_ratio;
  StepFigures& f = figures_;
  f.last_frame = static_cast<int>(rec.frame());
  f.reward += r;
  f.bytes += m.bytes;
  for (const auto& g : rec.grants()) f.slots += static_cast<int>(g.num_slots());
  f.deliveries += rec.deliveries_size();
  f.conflicted_tasks = m.truth.conflicted_tasks;
  f.conflict_ratio = m.truth.conflict_ratio;
  for (const auto& u : rec.uplinks())
    if (u.transmit()) f.sent_bytes[u.node()] += static_cast<int>(u.message().size());
  for (int a = 0; a < scenario_->num_agents(); ++a) {
    const auto& d = host_->node(a).decisions();
    if (!d.empty() && d.back().frame == f.last_frame && d.back().forced) f.forced[a] = 1;
  }
}

EpisodeOutcome SteppedEpisode::outcome() const {
  EpisodeOutcome out;
  out.mean_reward = reward_sum_;
  fill_outcome(*metrics_, engine_->frames(), last_ratio_, out);
  return out;
}

void fill_outcome(const channel::EpisodeMetrics& metrics, int frames, double last_conflict_ratio,
                  EpisodeOutcome& out) {
  out.mean_conflict_ratio = metrics.mean_conflict_ratio();
  out.frames = frames;
  out.converged = metrics.convergence().converged();
  out.convergence_frame = metrics.convergence().convergence_step();
  out.conflict_ratio = last_conflict_ratio;
  out.bytes_per_frame = metrics.convergence().overhead_bytes_per_step();
  out.bytes_before_convergence = metrics.convergence().bytes_before_convergence();
  out.bytes_after_convergence = metrics.convergence().bytes_after_convergence();
  out.total_reward = metrics.allocation().total_reward;
}

}  // namespace tacc::trainer
