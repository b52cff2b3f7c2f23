// Supervision of a set of children: who has exited (and how), and a teardown on a schedule
// (SIGTERM after a delay, SIGKILL some time after that) that the caller advances by polling.
// tacc_launch runs its channel and agents under one; tacc_trainer's DDS mode its agents.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "launch/process/processes.hpp"

namespace tacc::launch {

// Not thread-safe: one thread starts, polls and tears down. Destruction stops what still runs
// (SIGTERM, SIGKILL after 3 s), as ChildSet does, and then removes the Fast DDS files that the
// run's killed processes left in /dev/shm (remove_dead_dds_files).
class Supervisor {
 public:
  Supervisor();
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  // Starts `args` under `name` (spawn(): log, parent-death signal); the pid, or -1.
  pid_t start(const std::string& name, const std::vector<std::string>& args,
              const std::filesystem::path& log, const std::vector<std::string>& env = {});

  // Reaps the children that have exited since the last call (in pid order) and sends the
  // teardown's signals that are due. Does not block.
  std::vector<ChildExit> poll();
  // The exit of child `name`: reaped before, or within `timeout` (polling). Empty if it still
  // runs (or no child has that name).
  std::optional<ChildExit> wait_for(const std::string& name, std::chrono::milliseconds timeout);
  // Polls for up to `timeout` until every child has exited; true if all did.
  bool wait_all(std::chrono::milliseconds timeout);

  // Schedules the teardown of every child still running: SIGTERM once `term_after` has passed
  // (zero: now), SIGKILL `kill_after` later. A teardown already scheduled is kept as it is.
  void tear_down(std::chrono::milliseconds term_after, std::chrono::milliseconds kill_after);
  bool tearing_down() const { return tearing_down_; }
  // Tears down now (SIGTERM, SIGKILL after `grace`; a teardown under way keeps its schedule) and
  // waits until every child is gone.
  void stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));

  size_t running() const { return children_.running(); }
  // The children still running: pid -> name (ascending pids, which is not the start order once
  // pids wrap around).
  const std::map<pid_t, std::string>& children() const { return children_.children(); }
  // Every exit reaped so far, in the order reaped.
  const std::vector<ChildExit>& exits() const { return exits_; }
  // Removes the Fast DDS files that appeared in /dev/shm since this supervisor was made and no
  // live process uses (launch/process/dds_shm.hpp): what killed children left. Their names.
  std::vector<std::string> remove_dead_dds_files();

 private:
  using Clock = std::chrono::steady_clock;
  void advance_teardown();

  ChildSet children_;
  std::vector<ChildExit> exits_;
  bool tearing_down_ = false;
  std::optional<Clock::time_point> term_at_, kill_at_;  // cleared once sent
  std::optional<Clock::time_point> killed_at_;
  std::set<std::string> dds_files_before_;
};

}  // namespace tacc::launch
