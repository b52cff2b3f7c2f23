#include "agent/allocation/bid_message.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <string>

namespace tacc::agent {

namespace {

size_t entry_bytes(Protocol p) { return p == Protocol::kAcbba ? 12 : 8; }

// Little-endian loads and stores of the wire format's fields.
template <typename T>
T little(T v) {
  if constexpr (std::endian::native == std::endian::big) {
    if constexpr (sizeof(T) == 2) return static_cast<T>(__builtin_bswap16(v));
    if constexpr (sizeof(T) == 4) return static_cast<T>(__builtin_bswap32(v));
  }
  return v;
}

// Writes into a buffer sized beforehand (encoded_size), without growing it byte by byte.
class Writer {
 public:
  explicit Writer(uint8_t* out) : p_(out) {}
  void u8(uint8_t v) { *p_++ = v; }
  void u16(uint16_t v) { put(little(v)); }
  void u32(uint32_t v) { put(little(v)); }
  void f32(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    u32(bits);
  }

 private:
  template <typename T>
  void put(T v) {
    std::memcpy(p_, &v, sizeof v);
    p_ += sizeof v;
  }
  uint8_t* p_;
};

class Reader {
 public:
  explicit Reader(std::span<const uint8_t> b) : b_(b) {}
  size_t remaining() const { return b_.size() - pos_; }
  uint8_t u8() { return b_[pos_++]; }
  uint16_t u16() { return little(get<uint16_t>()); }
  uint32_t u32() { return little(get<uint32_t>()); }
  float f32() {
    uint32_t bits = u32();
    float v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }

 private:
  template <typename T>
  T get() {
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  std::span<const uint8_t> b_;
  size_t pos_ = 0;
};

}  // namespace

size_t encoded_size(const BidMessage& m) {
  return encoded_size(m.protocol, m.entries.size(), m.timestamps.size());
}

size_t encoded_size(Protocol protocol, size_t entries, size_t timestamps) {
  size_t n = kBidHeaderBytes + entries * entry_bytes(protocol);
  if (protocol == Protocol::kCbba) n += 2 + 4 * timestamps;
  return n;
}

std::vector<uint8_t> encode(const BidMessage& m) {
  std::vector<uint8_t> out;
  encode(m, &out);
  return out;
}

void encode(const BidMessage& m, std::vector<uint8_t>* out) {
  out->resize(encoded_size(m));
  Writer w(out->data());
  w.u8(kBidMagic);
  w.u8(static_cast<uint8_t>(m.protocol));
  w.u16(static_cast<uint16_t>(m.sender));
  w.u16(static_cast<uint16_t>(m.entries.size()));
  if (m.protocol == Protocol::kCbba) {
    w.u16(static_cast<uint16_t>(m.timestamps.size()));
    for (double t : m.timestamps) w.f32(static_cast<float>(t));
  }
  for (const BidEntry& e : m.entries) {
    w.u16(static_cast<uint16_t>(e.task));
    w.u16(e.winner == kNoAgent ? kWireNoAgent : static_cast<uint16_t>(e.winner));
    w.f32(e.bid);
    if (m.protocol == Protocol::kAcbba) w.u32(e.time);
  }
}

Result<BidMessage> decode(std::span<const uint8_t> bytes, const DecodeLimits& limits) {
  auto fail = [](std::string why) {
    return Error::corruption("bid message rejected: " + std::move(why));
  };
  if (bytes.size() < kBidHeaderBytes)
    return fail("truncated header (" + std::to_string(bytes.size()) + " bytes)");
  Reader r(bytes);
  if (r.u8() != kBidMagic) return fail("bad magic byte");
  const uint8_t kind = r.u8();
  if (kind != static_cast<uint8_t>(Protocol::kAcbba) &&
      kind != static_cast<uint8_t>(Protocol::kCbba))
    return fail("unknown kind " + std::to_string(kind));
  BidMessage m;
  m.protocol = static_cast<Protocol>(kind);
  m.sender = r.u16();
  if (m.sender >= limits.num_agents)
    return fail("sender " + std::to_string(m.sender) + " out of range");
  const size_t count = r.u16();
  if (count > static_cast<size_t>(limits.num_tasks))
    return fail(std::to_string(count) + " entries for " + std::to_string(limits.num_tasks) +
                " tasks");
  if (m.protocol == Protocol::kCbba) {
    if (r.remaining() < 2) return fail("truncated timestamp count");
    const size_t n = r.u16();
    if (n != static_cast<size_t>(limits.num_agents))
      return fail("timestamp count " + std::to_string(n) +
                  " != " + std::to_string(limits.num_agents) + " agents");
    if (r.remaining() < 4 * n) return fail("truncated timestamps");
    m.timestamps.resize(n);
    for (size_t a = 0; a < n; ++a) {
      m.timestamps[a] = r.f32();
      if (!std::isfinite(m.timestamps[a]) || m.timestamps[a] < 0)
        return fail("timestamp of agent " + std::to_string(a) + " is not a finite time");
    }
  }
  const size_t need = count * entry_bytes(m.protocol);
  if (r.remaining() < need) return fail("truncated entries");
  if (r.remaining() > need) return fail(std::to_string(r.remaining() - need) + " trailing bytes");
  thread_local std::vector<uint8_t> seen;  // kept from one message to the next for its memory
  seen.assign(static_cast<size_t>(limits.num_tasks), 0);
  m.entries.resize(count);
  for (size_t e = 0; e < count; ++e) {
    BidEntry& x = m.entries[e];
    x.task = r.u16();
    const uint16_t winner = r.u16();
    x.bid = r.f32();
    if (m.protocol == Protocol::kAcbba) x.time = r.u32();
    auto where = [e] { return "entry " + std::to_string(e) + ": "; };
    if (x.task >= limits.num_tasks)
      return fail(where() + "task " + std::to_string(x.task) + " out of range");
    if (seen[x.task]) return fail(where() + "duplicate task " + std::to_string(x.task));
    seen[x.task] = true;
    if (winner != kWireNoAgent && winner >= limits.num_agents)
      return fail(where() + "winner " + std::to_string(winner) + " out of range");
    x.winner = winner == kWireNoAgent ? kNoAgent : winner;
    if (!std::isfinite(x.bid)) return fail(where() + "non-finite bid");
    if (x.winner == kNoAgent ? x.bid != 0.0f : x.bid <= 0.0f)
      return fail(where() + "bid " + std::to_string(x.bid) + " inconsistent with winner");
  }
  return m;
}

}  // namespace tacc::agent
