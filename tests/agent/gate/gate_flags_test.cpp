#include "agent/gate/gate_flags.hpp"

#include <gtest/gtest.h>

#include <string>

namespace tacc::agent {
namespace {

TEST(GateFlags, AlwaysTransmitHasOneNameAndFullIsItsDeprecatedAlias) {
  std::string warning;
  EXPECT_EQ(canonical_gate_spec("acbba", &warning), "acbba");
  EXPECT_TRUE(warning.empty());
  EXPECT_EQ(canonical_gate_spec("full", &warning), "acbba");
  EXPECT_NE(warning.find("--gate full is deprecated"), std::string::npos) << warning;
  for (const char* spec : {"always", "event", "news", "random:0.5", "policy:topic", "policy:x.pb"}) {
    std::string none;
    EXPECT_EQ(canonical_gate_spec(spec, &none), spec);
    EXPECT_TRUE(none.empty()) << spec;
  }
  auto acbba = parse_gate_flag("acbba");
  ASSERT_TRUE(acbba) << acbba.error().message;
  EXPECT_EQ(acbba->options.kind, GateKind::kFull);
  EXPECT_EQ(acbba->spec, "acbba");
  ::testing::internal::CaptureStderr();
  auto full = parse_gate_flag("full");
  const std::string warned = ::testing::internal::GetCapturedStderr();
  ASSERT_TRUE(full) << full.error().message;
  EXPECT_EQ(full->options.kind, GateKind::kFull);
  EXPECT_EQ(full->spec, "acbba");
  EXPECT_NE(warned.find("deprecated"), std::string::npos) << warned;
}

TEST(GateFlags, ABadSpecNamesTheSpellingsOfTheCommandLine) {
  auto bad = parse_gate_flag("sometimes");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, Code::kInvalidArgument);
  EXPECT_EQ(bad.error().message,
            "--gate: must be always, acbba, event, news, random:P or policy:FILE, got 'sometimes'");
  auto p = parse_gate_flag("random:2");
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message.find("random:P needs 0 <= P <= 1"), std::string::npos);
  auto topic = parse_gate_flag("policy:topic");
  ASSERT_TRUE(topic) << topic.error().message;
  EXPECT_EQ(topic->spec, "policy:topic");
  EXPECT_EQ(topic->options.kind, GateKind::kPolicy);
}

}  // namespace
}  // namespace tacc::agent
