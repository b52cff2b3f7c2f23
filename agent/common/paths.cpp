#include "agent/common/paths.hpp"

namespace tacc {

namespace fs = std::filesystem;

fs::path self_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path(".") : exe.parent_path();
}

fs::path data_dir() { return (self_dir() / ".." / "share" / "tacc").lexically_normal(); }

}  // namespace tacc
