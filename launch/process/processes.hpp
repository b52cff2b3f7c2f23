// Starting and holding the project's processes: the DDS domain a run takes (a lock file per
// domain, released by the kernel if the holder dies), child processes that die with their parent,
// and a set of children torn down on destruction. Used by tacc_launch and by tacc_trainer's DDS
// mode.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace tacc::launch {

// Holds /tmp/tacc-dds-domain-D.lock for the run's lifetime.
class DomainLock {
 public:
  DomainLock() = default;
  ~DomainLock();
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;
  // `fixed` >= 0: that domain or nothing; otherwise the first free one of 1-232, starting from
  // one picked by the pid. False if none could be taken.
  bool acquire(int fixed);
  int domain() const { return domain_; }

 private:
  bool try_lock(int d);
  int fd_ = -1;
  int domain_ = -1;
};

// A run id that is not 0 (0 means "any run" to the channel).
uint64_t new_run_id();

// Starts `args` (args[0] is the program's path) with stdout and stderr to `log` (empty: inherit).
// The child gets SIGTERM if the parent dies. Returns the pid, or -1 with the reason printed.
pid_t spawn(const std::vector<std::string>& args, const std::filesystem::path& log);

// "exited with code N" / "killed by signal N".
std::string describe_status(int wait_status);

// Starts `args` (as spawn) and waits for it. When `*interrupted` becomes non-zero the child gets
// SIGINT once (our tools checkpoint or tear down on it); polled, so a signal that came before the
// wait still reaches it. Returns the wait status, or -1 if it could not be started.
int run_to_completion(const std::vector<std::string>& args, const std::filesystem::path& log,
                      const std::atomic<int>* interrupted = nullptr);

// Children started together, stopped together: on destruction (or stop()) they get SIGTERM, and
// SIGKILL after `grace`.
class ChildSet {
 public:
  ~ChildSet() { stop(); }
  pid_t start(const std::string& name, const std::vector<std::string>& args,
              const std::filesystem::path& log);
  // Reaps children that have exited; returns "name: status" for each.
  std::vector<std::string> reap();
  // Waits up to `timeout` for every child to exit by itself; returns true if all did.
  bool wait_all(std::chrono::milliseconds timeout);
  void stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));
  size_t running() const { return children_.size(); }

 private:
  std::map<pid_t, std::string> children_;
};

}  // namespace tacc::launch
