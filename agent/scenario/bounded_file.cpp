#include "agent/scenario/bounded_file.hpp"

#include <fstream>

namespace tacc::agent {

Result<std::string> read_bounded_file(const std::string& path, size_t max_bytes,
                                      std::string_view what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error::not_found(path + ": cannot open " + std::string(what) + " file");
  std::string bytes;
  constexpr size_t kChunk = 1 << 16;
  while (in && bytes.size() <= max_bytes) {
    const size_t at = bytes.size();
    bytes.resize(at + kChunk);
    in.read(bytes.data() + at, static_cast<std::streamsize>(kChunk));
    bytes.resize(at + static_cast<size_t>(in.gcount()));
  }
  if (bytes.size() > max_bytes)
    return Error::invalid_argument(path + ": " + std::string(what) +
                                   " file larger than the limit of " + std::to_string(max_bytes) +
                                   " bytes");
  if (in.bad()) return Error::not_found(path + ": cannot read " + std::string(what) + " file");
  return bytes;
}

}  // namespace tacc::agent
