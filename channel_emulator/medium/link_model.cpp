#include "channel_emulator/medium/link_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "agent/common/random.hpp"
#include "agent/common/random_streams.hpp"
#include "channel_emulator/medium/geometry.hpp"

namespace tacc::channel {

namespace {

// One step of Rng::stream's key chain (agent/common/random.hpp): stream(seed, {k1, ..., kn}) is
// Rng(chain(...chain(seed ^ 0x6A09E667F3BCC909, k1)..., kn)). Stepping it lets the draws of one
// message share the steps of their common keys.
uint64_t chain(uint64_t h, uint64_t key) {
  uint64_t st = h ^ key;
  return splitmix64(st) ^ (h << 1);
}

double gaussian(Rng& rng) {
  const double u1 = std::max(rng.uniform(), 1e-300), u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace

double LinkModel::ber_bpsk(double snr_db) {
  const double snr = std::pow(10.0, snr_db / 10.0);
  return 0.5 * std::erfc(std::sqrt(snr));
}

double LinkModel::per_from_ber(double ber, int64_t bits) {
  if (ber >= 0.5) return 1.0;
  return -std::expm1(static_cast<double>(bits) * std::log1p(-ber));
}

LinkModel::LinkModel(const agent::Scenario& s, uint64_t seed, uint64_t episode)
    : n_(s.num_agents()),
      seed_(seed),
      episode_(episode),
      range_m_(s.channel.range_m),
      ge_(s.channel.outage),
      dist_(static_cast<size_t>(n_) * n_, 0.0),
      snr_db_(static_cast<size_t>(n_) * n_, 0.0),
      ber_(static_cast<size_t>(n_) * n_, 0.5),
      occluded_(static_cast<size_t>(n_) * n_, false),
      outage_(static_cast<size_t>(n_) * n_),
      per_cache_(static_cast<size_t>(n_) * n_) {
  const auto& ch = s.channel;
  std::vector<double> rise_db(n_, 0.0);
  for (int r = 0; r < n_; ++r) {
    double excess = 0.0;
    for (const auto& z : s.interference_zones)
      if (agent::distance(s.agents[r].start, z.center) <= z.radius_m)
        excess += std::pow(10.0, z.noise_rise_db / 10.0) - 1.0;
    rise_db[r] = 10.0 * std::log10(1.0 + excess);
  }
  for (int a = 0; a < n_; ++a)
    for (int b = a + 1; b < n_; ++b) {
      const Vec2 pa = s.agents[a].start, pb = s.agents[b].start;
      const double d = agent::distance(pa, pb);
      bool blocked = false;
      for (const auto& poly : s.obstacles)
        blocked = blocked || segment_crosses_polygon(pa, pb, poly);
      Rng rng = Rng::stream(
          seed, {streams::kShadowing, episode, static_cast<uint64_t>(a), static_cast<uint64_t>(b)});
      const double shadow = ch.shadowing_sigma_db * gaussian(rng);
      const double loss = ch.reference_loss_db +
                          10.0 * ch.path_loss_exponent * std::log10(std::max(d, 1.0)) + shadow +
                          (blocked ? ch.obstacle_loss_db : 0.0);
      for (auto [tx, rx] : {std::pair{a, b}, std::pair{b, a}}) {
        dist_[idx(tx, rx)] = d;
        occluded_[idx(tx, rx)] = blocked;
        snr_db_[idx(tx, rx)] = ch.tx_power_dbm - loss - (ch.noise_floor_dbm + rise_db[rx]);
        ber_[idx(tx, rx)] = ber_bpsk(snr_db_[idx(tx, rx)]);
      }
    }
  log1m_ber_.resize(ber_.size());
  for (size_t i = 0; i < ber_.size(); ++i) log1m_ber_[i] = std::log1p(-ber_[i]);
  for (int tx = 0; tx < n_; ++tx)
    for (int rx = 0; rx < n_; ++rx) {
      Outage& o = outage_[idx(tx, rx)];
      o.next_switch = 1 + draw_sojourn(tx, rx, 0, false);
    }
}

double LinkModel::packet_error_rate(int tx, int rx, int64_t bits) const {
  if (tx == rx || !in_range(tx, rx)) return 1.0;
  // per_from_ber(ber, bits) with the link's log1p(-ber) computed once.
  const size_t i = idx(tx, rx);
  if (ber_[i] >= 0.5) return 1.0;
  return -std::expm1(static_cast<double>(bits) * log1m_ber_[i]);
}

double LinkModel::cached_packet_error_rate(int tx, int rx, int64_t bits) {
  // A sender's messages have few sizes (a full resend has the same one round after round).
  PerCache& c = per_cache_[idx(tx, rx)];
  if (c.bits != bits) {
    c.bits = bits;
    c.per = packet_error_rate(tx, rx, bits);
  }
  return c.per;
}

int LinkModel::draw_sojourn(int tx, int rx, uint64_t index, bool bad) const {
  // Frames spent in a state: geometric with the probability of leaving it.
  const double p_leave = bad ? ge_.p_bad_to_good : ge_.p_good_to_bad;
  if (p_leave <= 0.0) return std::numeric_limits<int>::max() / 2;
  if (p_leave >= 1.0) return 1;
  Rng rng = Rng::stream(seed_, {streams::kOutage, episode_, static_cast<uint64_t>(tx),
                                static_cast<uint64_t>(rx), index});
  const double u = std::max(rng.uniform(), 1e-300);
  const double frames = std::ceil(std::log(u) / std::log1p(-p_leave));
  return static_cast<int>(std::clamp(frames, 1.0, 1e9));
}

bool LinkModel::outage(int tx, int rx, int frame) {
  Outage& o = outage_[idx(tx, rx)];
  if (frame < o.state_start) {  // asked about the past: replay the chain from the start
    o = Outage{};
    o.next_switch = 1 + draw_sojourn(tx, rx, 0, false);
  }
  while (frame >= o.next_switch) {
    o.bad = !o.bad;
    o.state_start = o.next_switch;
    ++o.switches;
    o.next_switch = o.state_start + draw_sojourn(tx, rx, o.switches, o.bad);
  }
  return o.bad;
}

bool LinkModel::delivered(int tx, int rx, int frame, int slot, int64_t bits) {
  const double per = cached_packet_error_rate(tx, rx, bits);
  if (per >= 1.0) return false;
  // Rng::stream(seed_, {kDelivery, episode_, frame, tx, rx, slot}), its first keys' steps shared
  // by the receivers of one message.
  if (frame != prefix_frame_ || tx != prefix_tx_) {
    uint64_t h = seed_ ^ 0x6A09E667F3BCC909ULL;
    for (uint64_t k : {static_cast<uint64_t>(streams::kDelivery), episode_,
                       static_cast<uint64_t>(frame), static_cast<uint64_t>(tx)})
      h = chain(h, k);
    prefix_ = h;
    prefix_frame_ = frame;
    prefix_tx_ = tx;
  }
  // A link without bit errors (per 0) loses nothing to the first draw, which is uniform in
  // [0, 1): it is made only when the outage state needs the second.
  if (per <= 0.0 && !outage(tx, rx, frame)) return true;
  Rng rng(chain(chain(prefix_, static_cast<uint64_t>(rx)), static_cast<uint64_t>(slot)));
  if (rng.uniform() < per) return false;
  if (outage(tx, rx, frame) && rng.uniform() < ge_.bad_loss) return false;
  return true;
}

}  // namespace tacc::channel
