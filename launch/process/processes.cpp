#include "launch/process/processes.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <string_view>
#include <thread>

namespace tacc::launch {

namespace fs = std::filesystem;

DomainLock::~DomainLock() {
  if (fd_ >= 0) close(fd_);
}

bool DomainLock::try_lock(int d) {
  const std::string path = "/tmp/tacc-dds-domain-" + std::to_string(d) + ".lock";
  const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) return false;
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    close(fd);
    return false;
  }
  fd_ = fd;
  domain_ = d;
  return true;
}

bool DomainLock::acquire(int fixed) {
  if (fixed >= 0) return try_lock(fixed);
  const int start = 1 + static_cast<int>(getpid() % 232);
  for (int i = 0; i < 232; ++i)
    if (try_lock(1 + (start - 1 + i) % 232)) return true;
  return false;
}

uint64_t new_run_id() {
  std::random_device rd;
  return (static_cast<uint64_t>(rd()) << 32 | rd()) | 1;
}

namespace {
std::atomic<int> g_signal{0};
void on_signal(int sig) { g_signal = sig; }
}  // namespace

const std::atomic<int>& catch_signals(std::initializer_list<int> signals) {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  for (int sig : signals) sigaction(sig, &sa, nullptr);
  return g_signal;
}

pid_t spawn(const std::vector<std::string>& args, const fs::path& log,
            const std::vector<std::string>& env) {
  // Everything the child needs is built before fork: a process with other threads (Fast DDS's)
  // must not allocate between fork and exec.
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  auto name_of = [](std::string_view entry) { return entry.substr(0, entry.find('=')); };
  std::vector<char*> envp;
  if (!env.empty()) {
    for (char** e = environ; *e; ++e)
      if (std::none_of(env.begin(), env.end(),
                       [&](const std::string& x) { return name_of(x) == name_of(*e); }))
        envp.push_back(*e);
    for (const auto& x : env)
      if (x.find('=') != std::string::npos) envp.push_back(const_cast<char*>(x.c_str()));
    envp.push_back(nullptr);
  }
  const std::string log_path = log.string();
  const std::string exec_error = "exec " + args[0];
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    std::perror(("cannot start " + args[0]).c_str());
    return -1;
  }
  if (pid != 0) return pid;
  // The child dies with its parent, even if the parent is SIGKILLed.
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (getppid() != parent) _exit(1);
  if (!log_path.empty()) {
    const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
  }
  if (envp.empty())
    execv(argv[0], argv.data());
  else
    execve(argv[0], argv.data(), envp.data());
  std::perror(exec_error.c_str());
  _exit(127);
}

std::string describe_status(int status) {
  if (WIFEXITED(status)) return "exited with code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "killed by signal " + std::to_string(WTERMSIG(status));
  return "stopped";
}

int run_to_completion(const std::vector<std::string>& args, const fs::path& log,
                      const std::atomic<int>* interrupted) {
  const pid_t pid = spawn(args, log);
  if (pid < 0) return -1;
  int status = 0;
  bool forwarded = false;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (interrupted && interrupted->load() && !forwarded) {
      kill(pid, SIGINT);
      forwarded = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return status;
}

pid_t ChildSet::start(const std::string& name, const std::vector<std::string>& args,
                      const fs::path& log, const std::vector<std::string>& env) {
  const pid_t pid = spawn(args, log, env);
  if (pid > 0) children_[pid] = name;
  return pid;
}

bool ChildExit::clean() const { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }

std::string ChildExit::describe() const { return name + ": " + describe_status(status); }

std::vector<ChildExit> ChildSet::reap() {
  std::vector<ChildExit> out;
  for (auto it = children_.begin(); it != children_.end();) {
    int status = 0;
    if (waitpid(it->first, &status, WNOHANG) == it->first) {
      out.push_back({it->first, it->second, status});
      it = children_.erase(it);
    } else {
      ++it;
    }
  }
  return out;
}

bool ChildSet::wait_all(std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!children_.empty() && std::chrono::steady_clock::now() < end) {
    reap();
    if (!children_.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return children_.empty();
}

void ChildSet::signal_all(int sig) {
  for (const auto& [pid, name] : children_) kill(pid, sig);
}

void ChildSet::stop(std::chrono::milliseconds grace) {
  if (children_.empty()) return;
  signal_all(SIGTERM);
  if (wait_all(grace)) return;
  signal_all(SIGKILL);
  wait_all(std::chrono::milliseconds(2000));
}

}  // namespace tacc::launch
