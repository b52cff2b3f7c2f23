// Logging for library code: one line on stderr per message, "<program> [<component>]: <text>",
// the program being the running executable's name (so the frame engine says "tacc_trainer" when
// the trainer runs it). Thread-safe: a line is written whole. Programs print their own user-facing
// output (results, usage, progress) themselves; libraries never name a program.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace tacc::log {

enum class Level { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3 };

// Messages below `level` are dropped (default kInfo; TACC_LOG_LEVEL=debug|info|warning|error).
void set_level(Level level);
bool enabled(Level level);

// Writes one line. `component` is the library part that speaks ("frame_engine", "channel_dds").
void write(Level level, std::string_view component, std::string_view text);

// printf-style helpers: log::warning("frame_engine", "frame %d: node %d marked down", f, n).
template <typename... Args>
void format(Level level, std::string_view component, const char* fmt, Args... args) {
  if (!enabled(level)) return;
  char buf[1024];
  if constexpr (sizeof...(Args) == 0) {
    write(level, component, fmt);
  } else {
    std::snprintf(buf, sizeof buf, fmt, args...);
    write(level, component, buf);
  }
}
template <typename... Args>
void info(std::string_view component, const char* fmt, Args... args) {
  format(Level::kInfo, component, fmt, args...);
}
template <typename... Args>
void warning(std::string_view component, const char* fmt, Args... args) {
  format(Level::kWarning, component, fmt, args...);
}
template <typename... Args>
void error(std::string_view component, const char* fmt, Args... args) {
  format(Level::kError, component, fmt, args...);
}

// The running program's name (basename of /proc/self/exe; "tacc" if unknown).
const std::string& program_name();

}  // namespace tacc::log
