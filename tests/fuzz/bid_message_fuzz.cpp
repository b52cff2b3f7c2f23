// libFuzzer target for the bid-message decoder: untrusted bytes must never crash it, and any
// message it accepts must re-encode to exactly the bytes it came from. Build and run with
// tests/fuzz/run_fuzzer.sh (clang, -fsanitize=fuzzer,address,undefined).
#include <cstdint>
#include <cstdlib>

#include "agent/allocation/bid_message.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  // The first two bytes choose the swarm the receiver believes in.
  const tacc::agent::DecodeLimits limits{1 + data[0] % 64, 1 + data[1] % 128};
  const std::span<const uint8_t> bytes(data + 2, size - 2);
  auto decoded = tacc::agent::decode(bytes, limits);
  if (decoded.ok()) {
    const auto again = tacc::agent::encode(*decoded);
    if (again.size() != bytes.size() || !std::equal(again.begin(), again.end(), bytes.begin()))
      std::abort();
  }
  return 0;
}
