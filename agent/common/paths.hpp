// Where the running program and its data files are. The build tree mirrors the install layout:
// executables in <prefix>/bin, data (DDS profiles) in <prefix>/share/tacc, so a tool finds its
// files relative to itself whether it runs from build/ or from an install prefix.
#pragma once

#include <filesystem>

namespace tacc {

// The directory of the running executable ("." if /proc/self/exe cannot be read).
std::filesystem::path self_dir();

// <self_dir>/../share/tacc: the DDS profiles (dds/), scenarios and policies.
std::filesystem::path data_dir();

}  // namespace tacc
