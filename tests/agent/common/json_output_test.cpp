#include "agent/common/json_output.hpp"

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include "idl/run_summary.pb.h"

namespace tacc {
namespace {

TEST(JsonOutput, PrintsEveryFieldAndSixtyFourBitIntegersAsNumbers) {
  idl::RunSummary s;
  s.set_algorithm("acbba");
  s.set_seed(18446744073709551615ull);
  s.mutable_metrics()->set_total_bytes(-12);
  const std::string json = to_json_file_text(s);
  EXPECT_NE(json.find("\"seed\": 18446744073709551615"), std::string::npos) << json;
  EXPECT_NE(json.find("\"total_bytes\": -12"), std::string::npos) << json;
  EXPECT_NE(json.find("\"converged\": false"), std::string::npos) << json;  // defaults printed
  idl::RunSummary back;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &back).ok());
  EXPECT_EQ(back.seed(), s.seed());
  EXPECT_EQ(back.metrics().total_bytes(), -12);
}

}  // namespace
}  // namespace tacc
