#include "launch/process/process_runner.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <thread>
#include <utility>

#include "launch/process/processes.hpp"

namespace tacc::launch {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// After the timeout's SIGKILL: how long the pipes may still take to close.
constexpr std::chrono::seconds kDrainAfterKill(2);

void close_fd(int& fd) {
  if (fd >= 0) close(fd);
  fd = -1;
}

// Closes every descriptor it holds when it goes out of scope.
struct Fds {
  std::vector<int*> held;
  ~Fds() {
    for (int* fd : held) close_fd(*fd);
  }
};

Result<int> open_output(const fs::path& path) {
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Error::io_error("cannot open " + path.string() + ": " + std::strerror(errno));
  return fd;
}

// Reads what `fd` has into `to`; closes it at end of file.
void drain(int& fd, std::string& to) {
  char buf[8192];
  const ssize_t n = read(fd, buf, sizeof buf);
  if (n > 0)
    to.append(buf, static_cast<size_t>(n));
  else if (n == 0 || (errno != EINTR && errno != EAGAIN))
    close_fd(fd);
}

}  // namespace

int ProcessResult::exit_code() const { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

std::string ProcessResult::describe() const {
  return timed_out ? "killed by the timeout" : describe_status(status);
}

Result<fs::path> find_program(const std::string& name) {
  if (name.empty()) return Error::invalid_argument("no program given");
  if (name.find('/') != std::string::npos) return fs::path(name);
  const char* env = std::getenv("PATH");
  std::stringstream dirs(env && *env ? env : "/usr/local/bin:/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / name;
    struct stat st {};
    if (stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
        access(candidate.c_str(), X_OK) == 0)
      return candidate;
  }
  return Error::not_found(name + ": not found in PATH");
}

Result<Process> Process::start(const std::vector<std::string>& argv,
                               const ProcessOptions& options) {
  if (argv.empty()) return Error::invalid_argument("no program given");
  auto exe = find_program(argv[0]);
  if (!exe) return exe.error();
  // Everything the child needs is made before fork: a process with other threads must not
  // allocate between fork and exec.
  const std::string exe_path = exe->string();
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  int out_w = -1, err_w = -1, out_r = -1, err_r = -1, report[2] = {-1, -1}, null_fd = -1;
  Fds fds{{&out_w, &err_w, &out_r, &err_r, &report[0], &report[1], &null_fd}};
  if (!options.stdout_file.empty()) {
    auto fd = open_output(options.stdout_file);
    if (!fd) return fd.error();
    out_w = *fd;
  }
  if (!options.merge_stderr && !options.stderr_file.empty()) {
    auto fd = open_output(options.stderr_file);
    if (!fd) return fd.error();
    err_w = *fd;
  }
  auto capture = [](int* read_end, int* write_end) {
    int p[2];
    if (pipe2(p, O_CLOEXEC) != 0) return false;
    *read_end = p[0];
    *write_end = p[1];
    return true;
  };
  if ((out_w < 0 && !capture(&out_r, &out_w)) ||
      (!options.merge_stderr && err_w < 0 && !capture(&err_r, &err_w)) ||
      pipe2(report, O_CLOEXEC) != 0)
    return Error::io_error(std::string("cannot make a pipe: ") + std::strerror(errno));
  null_fd = open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (null_fd < 0) return Error::io_error(std::string("/dev/null: ") + std::strerror(errno));
  const int err_target = options.merge_stderr ? out_w : err_w;

  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) return Error::io_error("cannot start " + argv[0] + ": " + std::strerror(errno));
  if (pid == 0) {
    if (options.own_process_group) setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);
    dup2(null_fd, 0);
    dup2(out_w, 1);
    dup2(err_target, 2);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    execv(exe_path.c_str(), args.data());
    const int e = errno;
    [[maybe_unused]] const ssize_t n = write(report[1], &e, sizeof e);
    _exit(127);
  }
  if (options.own_process_group) setpgid(pid, pid);  // either side may be first
  close_fd(report[1]);
  int exec_errno = 0;
  ssize_t n;
  while ((n = read(report[0], &exec_errno, sizeof exec_errno)) < 0 && errno == EINTR) {
  }
  if (n == sizeof exec_errno) {  // the exec failed: the child is gone
    waitpid(pid, nullptr, 0);
    const std::string why = "cannot run " + exe_path + ": " + std::strerror(exec_errno);
    return exec_errno == ENOENT ? Error::not_found(why) : Error::io_error(why);
  }
  Process p;
  p.pid_ = pid;
  std::swap(p.out_fd_, out_r);
  std::swap(p.err_fd_, err_r);
  p.own_group_ = options.own_process_group;
  if (options.timeout.count() > 0) p.deadline_ = Clock::now() + options.timeout;
  return p;
}

Process::Process(Process&& other) noexcept { *this = std::move(other); }

Process& Process::operator=(Process&& other) noexcept {
  if (this != &other) {
    release();
    pid_ = std::exchange(other.pid_, -1);
    out_fd_ = std::exchange(other.out_fd_, -1);
    err_fd_ = std::exchange(other.err_fd_, -1);
    own_group_ = other.own_group_;
    deadline_ = other.deadline_;
  }
  return *this;
}

Process::~Process() { release(); }

void Process::release() {
  if (pid_ > 0) {
    kill(own_group_ ? -pid_ : pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  close_fd(out_fd_);
  close_fd(err_fd_);
}

ProcessResult Process::wait() {
  ProcessResult r;
  if (pid_ <= 0) return r;
  bool exited = false;
  auto drain_until = Clock::time_point::max();
  while (true) {
    if (!exited) exited = waitpid(pid_, &r.status, WNOHANG) == pid_;
    if (exited && out_fd_ < 0 && err_fd_ < 0) break;
    const auto now = Clock::now();
    if (!r.timed_out && now >= deadline_) {
      kill(own_group_ ? -pid_ : pid_, SIGKILL);
      r.timed_out = true;
      drain_until = now + kDrainAfterKill;
    }
    if (now >= drain_until) break;  // something outside the group holds the pipes
    pollfd p[2];
    nfds_t n = 0;
    for (int fd : {out_fd_, err_fd_})
      if (fd >= 0) p[n++] = {fd, POLLIN, 0};
    // Wake up for the deadline and, once the pipes are closed, to look for the exit.
    int wait_ms = n == 0 ? 5 : 100;
    if (deadline_ != Clock::time_point::max() || drain_until != Clock::time_point::max()) {
      const auto until = r.timed_out ? drain_until : deadline_;
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(until - now).count() + 1;
      wait_ms = static_cast<int>(std::max<int64_t>(0, std::min<int64_t>(wait_ms, left)));
    }
    if (n == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(wait_ms));
      continue;
    }
    if (::poll(p, n, wait_ms) <= 0) continue;
    for (nfds_t i = 0; i < n; ++i) {
      if (!(p[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      if (p[i].fd == out_fd_)
        drain(out_fd_, r.out);
      else
        drain(err_fd_, r.err);
    }
  }
  close_fd(out_fd_);
  close_fd(err_fd_);
  if (!exited) waitpid(pid_, &r.status, 0);
  pid_ = -1;
  return r;
}

Result<ProcessResult> run_process(const std::vector<std::string>& argv,
                                  const ProcessOptions& options) {
  auto p = Process::start(argv, options);
  if (!p) return p.error();
  return p->wait();
}

}  // namespace tacc::launch
