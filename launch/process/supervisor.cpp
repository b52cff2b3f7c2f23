#include "launch/process/supervisor.hpp"

#include <signal.h>

#include <thread>

#include "launch/process/dds_shm.hpp"

namespace tacc::launch {

namespace {
constexpr std::chrono::milliseconds kPollInterval(10);
}  // namespace

Supervisor::Supervisor() : dds_files_before_(dds_shm_files()) {}

Supervisor::~Supervisor() {
  if (running() > 0) stop();
  remove_dead_dds_files();
}

std::vector<std::string> Supervisor::remove_dead_dds_files() {
  return launch::remove_dead_dds_files(dds_files_before_);
}

pid_t Supervisor::start(const std::string& name, const std::vector<std::string>& args,
                        const std::filesystem::path& log, const std::vector<std::string>& env) {
  return children_.start(name, args, log, env);
}

std::vector<ChildExit> Supervisor::poll() {
  std::vector<ChildExit> out = children_.reap();
  exits_.insert(exits_.end(), out.begin(), out.end());
  advance_teardown();
  return out;
}

std::optional<ChildExit> Supervisor::wait_for(const std::string& name,
                                              std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (true) {
    poll();
    for (const ChildExit& e : exits_)
      if (e.name == name) return e;
    if (Clock::now() >= end) return std::nullopt;
    std::this_thread::sleep_for(kPollInterval);
  }
}

bool Supervisor::wait_all(std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  while (true) {
    poll();
    if (running() == 0) return true;
    if (Clock::now() >= end) return false;
    std::this_thread::sleep_for(kPollInterval);
  }
}

void Supervisor::tear_down(std::chrono::milliseconds term_after,
                           std::chrono::milliseconds kill_after) {
  if (tearing_down_) return;
  tearing_down_ = true;
  term_at_ = Clock::now() + term_after;
  kill_at_ = *term_at_ + kill_after;
  advance_teardown();
}

void Supervisor::advance_teardown() {
  const auto now = Clock::now();
  if (term_at_ && now >= *term_at_) {
    children_.signal_all(SIGTERM);
    term_at_.reset();
  }
  if (kill_at_ && now >= *kill_at_) {
    children_.signal_all(SIGKILL);
    kill_at_.reset();
    killed_at_ = now;
  }
}

void Supervisor::stop(std::chrono::milliseconds grace) {
  tear_down(std::chrono::milliseconds(0), grace);
  // A SIGKILLed child is gone at once unless the kernel holds it (uninterruptible I/O): after
  // 2 s it is left to ChildSet's destructor.
  while (poll(), running() > 0) {
    if (killed_at_ && Clock::now() >= *killed_at_ + std::chrono::seconds(2)) return;
    std::this_thread::sleep_for(kPollInterval);
  }
}

}  // namespace tacc::launch
