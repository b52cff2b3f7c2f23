// Deterministic random streams, identical on every platform and standard library.
// A stream is keyed by a seed and any number of integer keys (e.g. seed, episode, frame, link),
// so a draw never depends on the order in which other streams were used.
#pragma once

#include <array>
#include <cstdint>
#include <initializer_list>

namespace tacc {

inline uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// xoshiro256** (Blackman and Vigna), seeded through splitmix64.
class Rng {
 public:
  explicit Rng(uint64_t seed = 0) {
    uint64_t sm = seed;
    for (auto& word : s_) word = splitmix64(sm);
  }

  // A stream keyed by seed and keys; distinct key tuples give independent-looking streams.
  static Rng stream(uint64_t seed, std::initializer_list<uint64_t> keys) {
    uint64_t h = seed ^ 0x6A09E667F3BCC909ULL;
    for (uint64_t k : keys) {
      uint64_t st = h ^ k;
      h = splitmix64(st) ^ (h << 1);
    }
    return Rng(h);
  }

  // The generator's whole state, and a generator continuing from it (a training checkpoint
  // keeps its learner's stream so that a resumed run draws what the uninterrupted one would).
  // An all-zero state is xoshiro's fixed point; from_state refuses none, callers check.
  std::array<uint64_t, 4> state() const { return {s_[0], s_[1], s_[2], s_[3]}; }
  static Rng from_state(const std::array<uint64_t, 4>& state) {
    Rng r;
    for (int i = 0; i < 4; ++i) r.s_[i] = state[i];
    return r;
  }

  uint64_t next() {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1), 53 bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; bias < 2^-64 * n).
  uint64_t below(uint64_t n) {
    __extension__ using u128 = unsigned __int128;  // GCC and Clang; __extension__ for -Wpedantic
    return static_cast<uint64_t>((static_cast<u128>(next()) * n) >> 64);
  }
  bool bernoulli(double p) { return uniform() < p; }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace tacc
