// libFuzzer target for the policy reader (--gate policy:FILE): any bytes are parsed as a policy
// file; nothing may crash, and a policy that loads must give a probability in [0, 1] for any
// observation. The first input byte half of the time re-seals the policy with a valid checksum so
// that the shape and value checks behind it are reached. Seeded with launch/policies/*.pb.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "agent/gate/gate_policy.hpp"

namespace {

void check(const tacc::Result<tacc::agent::GatePolicy>& g, const uint8_t* data, size_t size) {
  if (!g) return;
  tacc::agent::Observation o = tacc::agent::Observation::Zero();
  for (int i = 0; i < tacc::agent::kObservationSize && size >= 8 * static_cast<size_t>(i + 1);
       ++i) {
    double v;
    std::memcpy(&v, data + 8 * i, 8);
    o(i) = std::isfinite(v) && std::abs(v) < 1e6 ? v : 0.0;
  }
  const double p = g->transmit_probability(o);
  if (!(p >= 0 && p <= 1)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  check(tacc::agent::GatePolicy::parse(bytes), data, size);
  tacc::idl::Policy p;
  if (size > 0 && (data[0] & 1) && p.ParseFromString(bytes)) {
    p.set_checksum(tacc::agent::policy_checksum(p));
    check(tacc::agent::GatePolicy::from_proto(p), data, size);
  }
  return 0;
}
