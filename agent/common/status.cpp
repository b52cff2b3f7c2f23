#include "agent/common/status.hpp"

#include <cstdio>
#include <exception>

namespace tacc {

const char* to_string(Code code) {
  switch (code) {
    case Code::kInvalidArgument: return "invalid argument";
    case Code::kNotFound: return "not found";
    case Code::kIoError: return "I/O error";
    case Code::kCorruption: return "corruption";
    case Code::kUnavailable: return "unavailable";
    case Code::kInterrupted: return "interrupted";
  }
  return "unknown";
}

int exit_code(const Error& e) {
  switch (e.code) {
    case Code::kInvalidArgument:
    case Code::kNotFound:
    case Code::kCorruption: return 2;
    case Code::kIoError:
    case Code::kUnavailable: return 1;
    case Code::kInterrupted: return 130;
  }
  return 1;
}

int guarded_main(const char* tool, int argc, char** argv, int (*body)(int, char**)) {
  try {
    return body(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", tool, e.what());
  } catch (...) {
    std::fprintf(stderr, "%s: internal error: an unknown exception\n", tool);
  }
  return 1;
}

}  // namespace tacc
