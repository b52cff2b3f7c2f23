// Reading a whole input file with a size limit: reading stops just past `max_bytes`, whatever
// the path is (a FIFO, /dev/zero, a growing file), so a reader's memory and time stay bounded.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "agent/common/status.hpp"

namespace tacc::agent {

// The contents of `path`. Errors: kNotFound "PATH: cannot open WHAT file"; kInvalidArgument
// "PATH: WHAT file larger than the limit of N bytes" (reading stops within 64 KiB past it).
Result<std::string> read_bounded_file(const std::string& path, size_t max_bytes,
                                      std::string_view what);

}  // namespace tacc::agent
