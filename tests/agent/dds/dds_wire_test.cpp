// The wire conversions at the bounds of the DDS types (agent/dds/contract.hpp).
#include "agent/dds/dds_wire.hpp"

#include <gtest/gtest.h>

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

TEST(DdsWire, ADeliveryOutsideItsPayloadIsCorruption) {
  dds::Downlink down;
  ASSERT_TRUE(to_wire(deliveries(2, 3), {}, 1, 5, 0, 0, &down));
  down.deliveries()[1].length(4);
  auto back = from_wire(down);
  ASSERT_FALSE(back);
  EXPECT_EQ(back.error().code, Code::kCorruption);
}

}  // namespace
}  // namespace tacc::agent
