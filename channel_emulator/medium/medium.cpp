#include "channel_emulator/medium/medium.hpp"

#include <algorithm>
#include <sstream>

#include "agent/common/random.hpp"
#include "agent/common/random_streams.hpp"

namespace tacc::channel {

void IdealMedium::send(int step, int sender, const std::vector<uint8_t>& bytes) {
  for (int r = 0; r < num_agents_; ++r)
    if (r != sender) queue_.push_back({r, sender, step, bytes});
}

std::vector<Delivery> IdealMedium::deliver(int /*step*/) {
  std::vector<Delivery> out;
  out.swap(queue_);
  return out;
}

LossyMedium::LossyMedium(int num_agents, const LossyMediumOptions& options)
    : num_agents_(num_agents), options_(options) {
  options_.max_delay_steps = std::max(1, options_.max_delay_steps);
}

std::string LossyMedium::name() const {
  std::ostringstream os;
  os << "lossy(loss=" << options_.loss_probability << ",max_delay=" << options_.max_delay_steps
     << ",seed=" << options_.seed << ")";
  return os.str();
}

void LossyMedium::send(int step, int sender, const std::vector<uint8_t>& bytes) {
  for (int r = 0; r < num_agents_; ++r) {
    if (r == sender) continue;
    Rng rng = Rng::stream(options_.seed, {static_cast<uint64_t>(step),
                                          static_cast<uint64_t>(sender), static_cast<uint64_t>(r)});
    if (rng.bernoulli(options_.loss_probability)) continue;
    const int delay = 1 + static_cast<int>(rng.below(options_.max_delay_steps));
    in_flight_[step + delay].push_back({r, sender, step, bytes});
  }
}

std::vector<Delivery> LossyMedium::deliver(int step) {
  std::vector<Delivery> out;
  auto it = in_flight_.find(step);
  if (it == in_flight_.end()) return out;
  out = std::move(it->second);
  in_flight_.erase(it);
  // Reorder: sort by a key drawn per (seed, step, sender, sent step, receiver).
  std::vector<std::pair<uint64_t, size_t>> key(out.size());
  for (size_t i = 0; i < out.size(); ++i) {
    Rng rng = Rng::stream(
        options_.seed ^ streams::kLossyReorderSalt,
        {static_cast<uint64_t>(step), static_cast<uint64_t>(out[i].sender),
         static_cast<uint64_t>(out[i].sent_step), static_cast<uint64_t>(out[i].receiver)});
    key[i] = {rng.next(), i};
  }
  std::sort(key.begin(), key.end());
  std::vector<Delivery> shuffled;
  shuffled.reserve(out.size());
  for (auto& [k, i] : key) shuffled.push_back(std::move(out[i]));
  return shuffled;
}

}  // namespace tacc::channel
