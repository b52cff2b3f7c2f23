// Running a program without a shell: argv as given (no quoting, no word splitting), stdout and
// stderr captured into strings or written to files, a timeout that kills the child's whole process
// group, and the exit status. For tools and tests that drive the project's executables.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "agent/common/status.hpp"

namespace tacc::launch {

struct ProcessOptions {
  // 0: none. Measured from the start; when it passes, the child's process group gets SIGKILL.
  std::chrono::milliseconds timeout{0};
  // Empty: captured into ProcessResult::out / err. Otherwise the file is truncated and written.
  std::filesystem::path stdout_file;
  std::filesystem::path stderr_file;
  // stderr goes where stdout goes (one stream, in the order written: the shell's 2>&1).
  bool merge_stderr = false;
  // The child leads a process group of its own, so that the timeout reaches its children too.
  // false: it stays in the caller's group (and the timeout kills the child alone).
  bool own_process_group = true;
};

struct ProcessResult {
  int status = 0;          // the wait status
  bool timed_out = false;  // killed by the timeout
  std::string out, err;    // what was captured (empty for streams written to files)

  // The exit code; -1 if the child was killed by a signal.
  int exit_code() const;
  // "exited with code N" / "killed by signal N" / "killed by the timeout".
  std::string describe() const;
};

// A running child. Movable, not copyable; one thread uses it. The child gets SIGTERM if the thread
// that started it ends, and stdin from /dev/null. Destroying a Process that has not been waited
// for kills its group and reaps it.
class Process {
 public:
  // argv[0] is a path, or a name looked up in PATH. Errors: not_found (no such program),
  // io_error (an output file, a pipe or the fork), or the exec's own failure.
  static Result<Process> start(const std::vector<std::string>& argv,
                               const ProcessOptions& options = {});
  Process(Process&& other) noexcept;
  Process& operator=(Process&& other) noexcept;
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  ~Process();

  pid_t pid() const { return pid_; }
  // Reads the captured output until the child has exited and closed its ends (its own children
  // may hold them), or until the timeout. A child writing more than a pipe holds (64 KiB) before
  // wait() blocks until wait() reads. Call once.
  ProcessResult wait();

 private:
  Process() = default;
  void release();

  pid_t pid_ = -1;
  int out_fd_ = -1, err_fd_ = -1;  // the read ends of the capture pipes, or -1
  bool own_group_ = true;
  std::chrono::steady_clock::time_point deadline_ = std::chrono::steady_clock::time_point::max();
};

// start() then wait().
Result<ProcessResult> run_process(const std::vector<std::string>& argv,
                                  const ProcessOptions& options = {});

// The path `name` runs as: itself if it has a '/', else the first executable in PATH.
Result<std::filesystem::path> find_program(const std::string& name);

}  // namespace tacc::launch
