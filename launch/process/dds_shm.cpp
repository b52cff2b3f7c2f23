#include "launch/process/dds_shm.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <map>

namespace tacc::launch {

namespace fs = std::filesystem;

namespace {

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool is_dds_file(const std::string& name) {
  return starts_with(name, "fastrtps_") || starts_with(name, "sem.fastrtps_") ||
         starts_with(name, "fast_datasharing_");
}

// The segment or port a file belongs to: fastrtps_X for fastrtps_X, fastrtps_X_el, fastrtps_X_sl
// and sem.fastrtps_X_mutex.
std::string group_of(std::string name) {
  if (starts_with(name, "sem.")) {
    name = name.substr(4);
    if (ends_with(name, "_mutex")) name.resize(name.size() - 6);
    return name;
  }
  if (ends_with(name, "_el") || ends_with(name, "_sl")) name.resize(name.size() - 3);
  return name;
}

// Whether someone holds the lock file at `path` (false if it does not exist).
bool locked(const fs::path& path) {
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = flock(fd, LOCK_EX | LOCK_NB) != 0;
  if (!held) flock(fd, LOCK_UN);
  close(fd);
  return held;
}

// The files in `dir` that processes map (those of processes whose maps this user may read: its
// own): by any process, and by any but this one.
struct Mapped {
  std::set<std::string> by_any;
  std::set<std::string> by_others;
};
Mapped mapped_files(const fs::path& dir) {
  Mapped out;
  const std::string prefix = dir.string() + "/";
  const std::string self = std::to_string(getpid());
  std::error_code ec;
  for (auto it = fs::directory_iterator("/proc", ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    const std::string pid = it->path().filename().string();
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream maps(it->path() / "maps");
    for (std::string line; std::getline(maps, line);) {
      const auto at = line.find(prefix);
      if (at == std::string::npos) continue;
      std::string name = line.substr(at + prefix.size());
      if (ends_with(name, " (deleted)")) continue;
      out.by_any.insert(name);
      if (pid != self) out.by_others.insert(name);
    }
  }
  return out;
}

}  // namespace

std::set<std::string> dds_shm_files(const fs::path& dir) {
  std::set<std::string> out;
  std::error_code ec;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (is_dds_file(name)) out.insert(name);
  }
  return out;
}

namespace {

// The dead groups of `dir`: every file of a segment or port group that nobody locks or maps,
// all regular and this user's, by group. A group whose lock file is there and held by no one has
// a dead owner (a live one holds it, this process's own participants included: flock conflicts
// between open files of one process too), so this process's own mappings of it do not count: they
// can only be what its transport kept of a peer that died (a supervisor's participant that read
// a killed child's segment would otherwise find it in use by itself and leave it). A group
// without a lock file (a port) has only the mappings to tell, all of them.
std::map<std::string, std::vector<std::string>> dead_groups(const fs::path& dir) {
  std::map<std::string, std::vector<std::string>> groups;
  for (const std::string& name : dds_shm_files(dir)) groups[group_of(name)].push_back(name);
  std::map<std::string, std::vector<std::string>> dead;
  if (groups.empty()) return dead;
  const Mapped mapped = mapped_files(dir);
  const uid_t me = geteuid();
  for (const auto& [group, names] : groups) {
    const std::string lock = group + "_el";
    const bool has_lock = std::find(names.begin(), names.end(), lock) != names.end();
    bool unused = !has_lock || !locked(dir / lock);
    const std::set<std::string>& users = has_lock ? mapped.by_others : mapped.by_any;
    for (const std::string& name : names) {
      struct stat st {};
      unused = unused && !users.count(name) && lstat((dir / name).c_str(), &st) == 0 &&
               S_ISREG(st.st_mode) && st.st_uid == me;
    }
    if (unused) dead.emplace(group, names);
  }
  return dead;
}

}  // namespace

std::set<std::string> dead_dds_files(const fs::path& dir) {
  std::set<std::string> dead;
  for (const auto& [group, names] : dead_groups(dir)) dead.insert(names.begin(), names.end());
  return dead;
}

std::vector<std::string> remove_dead_dds_files(const std::set<std::string>& before,
                                               const fs::path& dir) {
  std::vector<std::string> removed;
  for (const auto& [group, names] : dead_groups(dir)) {
    // A segment or port that was there before the run is not the run's.
    bool new_since = true;
    for (const std::string& name : names) new_since = new_since && !before.count(name);
    if (!new_since) continue;
    for (const std::string& name : names) {
      std::error_code ec;
      if (fs::remove(dir / name, ec)) removed.push_back(name);
    }
  }
  return removed;
}

}  // namespace tacc::launch
