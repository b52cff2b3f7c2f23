#include "agent/common/log.hpp"

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>

namespace tacc::log {

namespace {

Level initial_level() {
  const char* env = std::getenv("TACC_LOG_LEVEL");
  if (!env) return Level::kInfo;
  if (!std::strcmp(env, "debug")) return Level::kDebug;
  if (!std::strcmp(env, "warning")) return Level::kWarning;
  if (!std::strcmp(env, "error")) return Level::kError;
  return Level::kInfo;
}

std::atomic<int> g_level{static_cast<int>(initial_level())};
std::mutex g_mu;

const char* tag(Level level) {
  switch (level) {
    case Level::kDebug: return "debug: ";
    case Level::kWarning: return "warning: ";
    case Level::kError: return "error: ";
    case Level::kInfo: break;
  }
  return "";
}

}  // namespace

void set_level(Level level) { g_level = static_cast<int>(level); }
bool enabled(Level level) { return static_cast<int>(level) >= g_level.load(); }

const std::string& program_name() {
  static const std::string name = [] {
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return ec || exe.filename().empty() ? std::string("tacc") : exe.filename().string();
  }();
  return name;
}

void write(Level level, std::string_view component, std::string_view text) {
  if (!enabled(level)) return;
  std::string line = program_name();
  line += " [";
  line += component;
  line += "]: ";
  line += tag(level);
  line += text;
  line += '\n';
  std::lock_guard<std::mutex> lock(g_mu);
  std::fwrite(line.data(), 1, line.size(), stderr);
}

}  // namespace tacc::log
