// Starting and holding the project's processes: the DDS domain a run takes (a lock file per
// domain, released by the kernel if the holder dies), child processes that die with their parent,
// and a set of children torn down on destruction. Used by tacc_launch, the experiments and
// tacc_trainer's DDS mode (through Supervisor, launch/process/supervisor.hpp).
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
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

// Installs one handler for `signals` that records the last one delivered (no SA_RESTART); returns
// that record: 0 until a signal comes. For a program's main; the flag is process-wide.
const std::atomic<int>& catch_signals(std::initializer_list<int> signals);

// Starts `args` (args[0] is the program's path) with stdout and stderr to `log` (empty: inherit),
// in the caller's process group (a terminal's Ctrl-C reaches it too). The child gets SIGTERM if
// the parent dies. Returns the pid, or -1 with the reason printed; an exec that fails is the
// child's exit code 127, with the reason in `log`. `env`: the child's environment is this
// process's with each "NAME=VALUE" of `env` set and each "NAME" (no '=') removed, without
// touching this process's own (setenv is not safe while other threads read the environment).
pid_t spawn(const std::vector<std::string>& args, const std::filesystem::path& log,
            const std::vector<std::string>& env = {});

// "exited with code N" / "killed by signal N".
std::string describe_status(int wait_status);

// Starts `args` (as spawn) and waits for it. When `*interrupted` becomes non-zero the child gets
// SIGINT once (our tools checkpoint or tear down on it); polled, so a signal that came before the
// wait still reaches it. Returns the wait status, or -1 if it could not be started.
int run_to_completion(const std::vector<std::string>& args, const std::filesystem::path& log,
                      const std::atomic<int>* interrupted = nullptr);

// A child that has exited, as reaped.
struct ChildExit {
  pid_t pid = -1;
  std::string name;
  int status = 0;  // the wait status

  // Exited by itself with code 0.
  bool clean() const;
  // "name: exited with code N" / "name: killed by signal N".
  std::string describe() const;
};

// Children started together, stopped together: on destruction (or stop()) they get SIGTERM, and
// SIGKILL after `grace`. Owns its children's pids (reaps them): not copyable. Not thread-safe.
class ChildSet {
 public:
  ChildSet() = default;
  ~ChildSet() { stop(); }
  ChildSet(const ChildSet&) = delete;
  ChildSet& operator=(const ChildSet&) = delete;

  // Starts `args` as spawn() does (with `env`) under `name`; the pid, or -1 (nothing added).
  pid_t start(const std::string& name, const std::vector<std::string>& args,
              const std::filesystem::path& log, const std::vector<std::string>& env = {});
  // Reaps children that have exited, in pid order.
  std::vector<ChildExit> reap();
  // Waits up to `timeout` for every child to exit by itself; returns true if all did.
  bool wait_all(std::chrono::milliseconds timeout);
  // Sends `sig` to every child still running.
  void signal_all(int sig);
  void stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));
  size_t running() const { return children_.size(); }
  // The children still running: pid -> name.
  const std::map<pid_t, std::string>& children() const { return children_; }

 private:
  std::map<pid_t, std::string> children_;
};

}  // namespace tacc::launch
