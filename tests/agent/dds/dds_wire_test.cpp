// The wire conversions at the bounds of the DDS types (agent/dds/contract.hpp).
#include "agent/dds/dds_wire.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

namespace tacc::agent {
namespace {

TEST(DdsWire, AnUplinkCarriesAMessageUpToTheWireBound) {
  NodeFrameOutput out;
  out.node = 4;
  out.frame = 9;
  out.status = NodeStatus::kDecided;
  out.transmit = true;
  out.message.assign(kMaxWireMessageBytes, 0x5A);
  out.bundle = {3, 1};
  out.path = {1, 3};
  dds::Uplink up;
  ASSERT_TRUE(to_wire(out, 77, 2, &up));
  EXPECT_EQ(up.run_id(), 77u);
  EXPECT_EQ(up.episode(), 2u);
  const NodeFrameOutput back = from_wire(up);
  EXPECT_EQ(back.node, 4);
  EXPECT_EQ(back.frame, 9);
  EXPECT_EQ(back.status, NodeStatus::kDecided);
  EXPECT_EQ(back.message, out.message);
  EXPECT_EQ(back.bundle, out.bundle);
  EXPECT_EQ(back.path, out.path);

  out.message.push_back(0);
  auto st = to_wire(out, 77, 2, &up);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, Code::kCorruption);
}

std::vector<ReceivedMessage> deliveries(size_t count, size_t bytes) {
  std::vector<ReceivedMessage> d;
  for (size_t i = 0; i < count; ++i)
    d.push_back({static_cast<int>(i % 7), static_cast<int>(i),
                 make_wire_message(std::vector<uint8_t>(bytes, static_cast<uint8_t>(i)))});
  return d;
}

TEST(DdsWire, ADownlinkCarriesAtMostTheBoundedDeliveriesAndPayload) {
  dds::Downlink down;
  ASSERT_TRUE(to_wire(deliveries(kMaxDeliveriesPerFrame, 2), {}, 1, 5, 0, 0, &down));
  auto back = from_wire(down);
  ASSERT_TRUE(back);
  ASSERT_EQ(back->size(), kMaxDeliveriesPerFrame);
  EXPECT_EQ((*back)[10].slot, 10);
  EXPECT_EQ((*back)[10].message->bytes(), std::vector<uint8_t>(2, 10));

  EXPECT_FALSE(to_wire(deliveries(kMaxDeliveriesPerFrame + 1, 2), {}, 1, 5, 0, 0, &down));
  EXPECT_TRUE(to_wire(deliveries(2, kMaxWireMessageBytes / 2), {}, 1, 5, 0, 0, &down));
  auto st = to_wire(deliveries(3, kMaxWireMessageBytes / 2), {}, 1, 5, 0, 0, &down);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, Code::kCorruption);
}

// The gate's channel-access features cross the wire unchanged (the engine rounds its shares to
// float, as the Downlink carries them); a non-finite share from a faulty channel reads as the
// feature's neutral value.
TEST(DdsWire, TheFeedbackCrossesTheWireUnchanged) {
  ChannelFeedback fb;
  fb.queue_length = 3;
  fb.queue_capacity = 8;
  fb.slot_occupancy = 0.171875;
  fb.last_delivered = true;
  fb.reception_share = 0.375;
  dds::Downlink down;
  ASSERT_TRUE(to_wire(deliveries(1, 2), fb, 1, 5, 0, 0, &down));
  const ChannelFeedback back = feedback_from_wire(down);
  EXPECT_EQ(back.queue_length, 3);
  EXPECT_EQ(back.queue_capacity, 8);
  EXPECT_EQ(back.slot_occupancy, 0.171875);
  EXPECT_TRUE(back.last_delivered);
  EXPECT_EQ(back.reception_share, 0.375);
  down.reception_share(std::numeric_limits<float>::quiet_NaN());
  down.slot_occupancy(std::numeric_limits<float>::infinity());
  EXPECT_EQ(feedback_from_wire(down).reception_share, 1.0);
  EXPECT_EQ(feedback_from_wire(down).slot_occupancy, 0.0);
}

TEST(DdsWire, ADeliveryOutsideItsPayloadIsCorruption) {
  dds::Downlink down;
  ASSERT_TRUE(to_wire(deliveries(2, 3), {}, 1, 5, 0, 0, &down));
  down.deliveries()[1].length(4);
  auto back = from_wire(down);
  ASSERT_FALSE(back);
  EXPECT_EQ(back.error().code, Code::kCorruption);
}

TEST(DdsWire, ALookaheadClaimIsCheckedAgainstItsFrameAndTheEpisode) {
  dds::Uplink up;
  up.frame(10);
  to_wire(Lookahead{15, {11, 13}}, &up);
  auto ok = claim_from_wire(up, 100);
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok->next_act_frame, 15);
  EXPECT_EQ(ok->idle_round_ends, (std::vector<int>{11, 13}));

  auto refused = [&](const Lookahead& claim, const char* why) {
    to_wire(claim, &up);
    auto r = claim_from_wire(up, 100);
    ASSERT_FALSE(r) << why;
    EXPECT_EQ(r.error().code, Code::kCorruption);
    EXPECT_NE(r.error().message.find(why), std::string::npos) << r.error().message;
  };
  refused(Lookahead{10, {}}, "goes backwards");
  refused(Lookahead{3, {}}, "goes backwards");
  refused(Lookahead{101, {}}, "beyond the episode");
  refused(Lookahead{15, {13, 11}}, "not increasing");
  refused(Lookahead{15, {10}}, "not increasing");
  refused(Lookahead{15, {15}}, "not increasing");
  // The last frame may claim the frame after it: there is nothing left to act in.
  up.frame(100);
  to_wire(Lookahead{101, {}}, &up);
  EXPECT_TRUE(claim_from_wire(up, 100));
}

TEST(DdsWire, ALookaheadClaimLongerThanTheWireBoundEndsAtItsFirstDroppedRoundEnd) {
  Lookahead claim;
  for (int r = 2; r < 2 + 2 * static_cast<int>(kMaxLookaheadRounds) + 4; r += 2)
    claim.idle_round_ends.push_back(r);
  claim.next_act_frame = claim.idle_round_ends.back() + 2;
  dds::Uplink up;
  up.frame(1);
  to_wire(claim, &up);
  auto back = claim_from_wire(up, 10'000);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->idle_round_ends.size(), kMaxLookaheadRounds);
  EXPECT_EQ(back->next_act_frame, claim.idle_round_ends[kMaxLookaheadRounds]);
}

}  // namespace
}  // namespace tacc::agent
