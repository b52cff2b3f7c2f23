// The bid type. Bids travel as 32-bit floats; every comparison between bids uses the quantised
// value, so an agent's own bid and the same bid decoded from a message are identical.
#pragma once

namespace tacc::agent {

using Bid = float;
inline Bid quantize_bid(double gain) { return static_cast<Bid>(gain); }

}  // namespace tacc::agent
