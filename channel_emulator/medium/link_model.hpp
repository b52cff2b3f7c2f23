// Whether a message from one agent reaches another: range, log-distance path loss with seeded
// log-normal shadowing, line-of-sight occlusion by the scenario's obstacle polygons,
// interference zones raising the receiver's noise floor, SNR to packet error rate for the
// message's length, and per-link Gilbert-Elliott outages.
//
//   PL(d)   = reference_loss_db + 10 * path_loss_exponent * log10(max(d, 1 m))
//   SNR     = tx_power_dbm - PL(d) - X_link - occluded * obstacle_loss_db - (noise_floor_dbm +
//   rise_rx) X_link  ~ N(0, shadowing_sigma_db), one draw per unordered link per episode rise_rx =
//   10 log10(1 + sum over zones containing the receiver of (10^{rise/10} - 1)) BER     = 0.5
//   erfc(sqrt(SNR_linear))          (coherent BPSK) PER     = 1 - (1 - BER)^bits (independent bit
//   errors)
// Beyond range_m nothing is delivered. A directed link in the Gilbert-Elliott "bad" state loses
// a message with probability bad_loss on top of the PER. Positions are the agents' start
// positions (the allocation runs before the flight).
//
// Every draw comes from a stream keyed by (seed, episode, frame or switch index, link), so the
// outcome does not depend on the order in which links are queried. Not thread-safe.
#pragma once

#include <cstdint>
#include <vector>

#include "agent/scenario/scenario.hpp"

namespace tacc::channel {

class LinkModel {
 public:
  LinkModel(const agent::Scenario& scenario, uint64_t seed, uint64_t episode);

  int num_agents() const { return n_; }
  double distance_m(int tx, int rx) const { return dist_[idx(tx, rx)]; }
  bool in_range(int tx, int rx) const { return dist_[idx(tx, rx)] <= range_m_; }
  bool occluded(int tx, int rx) const { return occluded_[idx(tx, rx)]; }
  double snr_db(int tx, int rx) const { return snr_db_[idx(tx, rx)]; }
  // Static PER (range, SNR); the outage state is not included.
  double packet_error_rate(int tx, int rx, int64_t bits) const;
  // Gilbert-Elliott state of the directed link at `frame` (frames may be queried in any order).
  bool outage(int tx, int rx, int frame);
  // One delivery decision for a message of `bits` sent at `frame` starting in `slot`.
  bool delivered(int tx, int rx, int frame, int slot, int64_t bits);

  static double ber_bpsk(double snr_db);
  static double per_from_ber(double ber, int64_t bits);

 private:
  size_t idx(int tx, int rx) const { return static_cast<size_t>(tx) * n_ + rx; }
  struct Outage {
    bool bad = false;
    int state_start = 1;  // first frame of the current state
    int next_switch = 0;  // first frame of the next state
    uint64_t switches = 0;
  };
  int draw_sojourn(int tx, int rx, uint64_t index, bool bad) const;
  // packet_error_rate() of the link's last message size, kept per link.
  double cached_packet_error_rate(int tx, int rx, int64_t bits);
  struct PerCache {
    int64_t bits = -1;
    double per = 1.0;
  };

  int n_;
  uint64_t seed_, episode_;
  double range_m_;
  agent::GilbertElliottParams ge_;
  std::vector<double> dist_, snr_db_;
  std::vector<double> ber_;        // static per link for the episode: computed once
  std::vector<double> log1m_ber_;  // log1p(-ber) of each link, for per_from_ber's formula
  std::vector<bool> occluded_;
  std::vector<Outage> outage_;
  std::vector<PerCache> per_cache_;
  // delivered(): the stream key chain of (kDelivery, episode, frame, tx).
  int prefix_frame_ = -1, prefix_tx_ = -1;
  uint64_t prefix_ = 0;
};

}  // namespace tacc::channel
