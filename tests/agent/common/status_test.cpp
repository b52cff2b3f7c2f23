#include "agent/common/status.hpp"

#include <gtest/gtest.h>

#include <new>
#include <stdexcept>

namespace tacc {
namespace {

TEST(Status, ExitCodesFollowTheCategory) {
  EXPECT_EQ(exit_code(Error::invalid_argument("x")), 2);
  EXPECT_EQ(exit_code(Error::not_found("x")), 2);
  EXPECT_EQ(exit_code(Error::corruption("x")), 2);
  EXPECT_EQ(exit_code(Error::io_error("x")), 1);
  EXPECT_EQ(exit_code(Error::unavailable("x")), 1);
  EXPECT_EQ(exit_code(Error::interrupted("x")), 130);
}

TEST(Status, WithContextKeepsTheCategory) {
  const Error e = Error::corruption("bad byte").with_context("record.pb");
  EXPECT_EQ(e.code, Code::kCorruption);
  EXPECT_EQ(e.message, "record.pb: bad byte");
}

int returns_seven(int, char**) { return 7; }
int throws_runtime_error(int, char**) { throw std::runtime_error("boom"); }
int throws_bad_alloc(int, char**) { throw std::bad_alloc(); }
int throws_an_int(int, char**) { throw 3; }

TEST(Status, GuardedMainPassesTheBodysExitCode) {
  EXPECT_EQ(guarded_main("tool", 0, nullptr, returns_seven), 7);
}

TEST(Status, GuardedMainTurnsAnEscapingExceptionIntoExitCode1WithItsMessage) {
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(guarded_main("tacc_x", 0, nullptr, throws_runtime_error), 1);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "tacc_x: internal error: boom\n");
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(guarded_main("tacc_x", 0, nullptr, throws_bad_alloc), 1);
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("tacc_x: internal error: "),
            std::string::npos);
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(guarded_main("tacc_x", 0, nullptr, throws_an_int), 1);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "tacc_x: internal error: an unknown exception\n");
}

}  // namespace
}  // namespace tacc
