#include "launch/process/dds_shm.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

namespace tacc::launch {
namespace {

namespace fs = std::filesystem;

// A directory laid out as Fast DDS lays out /dev/shm.
class DdsShm : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tacc_dds_shm_test_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    for (int fd : fds_) close(fd);
    fs::remove_all(dir_);
  }
  void touch(const std::string& name) { std::ofstream(dir_ / name) << std::string(64, 'x'); }
  // A live owner: holds the lock file as Fast DDS does (flock, exclusive).
  void hold_lock(const std::string& name) {
    touch(name);
    const int fd = open((dir_ / name).c_str(), O_RDONLY);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(flock(fd, LOCK_EX), 0);
    fds_.push_back(fd);
  }
  // A live user: maps the file.
  void map(const std::string& name) {
    const int fd = open((dir_ / name).c_str(), O_RDWR);
    ASSERT_GE(fd, 0);
    void* p = mmap(nullptr, 64, PROT_READ, MAP_SHARED, fd, 0);
    ASSERT_NE(p, MAP_FAILED);
    fds_.push_back(fd);  // the mapping stays until the process exits
  }
  bool exists(const std::string& name) const { return fs::exists(dir_ / name); }
  fs::path dir_;
  std::vector<int> fds_;
};

TEST_F(DdsShm, ListsOnlyFastDdsFiles) {
  touch("fastrtps_port7411");
  touch("sem.fastrtps_port7411_mutex");
  touch("fast_datasharing_01.0f");
  touch("someone_elses_segment");
  const auto files = dds_shm_files(dir_);
  EXPECT_EQ(files, (std::set<std::string>{"fast_datasharing_01.0f", "fastrtps_port7411",
                                          "sem.fastrtps_port7411_mutex"}));
}

TEST_F(DdsShm, RemovesWhatAKilledProcessLeftAndNothingInUse) {
  const auto before_run = [&] {
    touch("fastrtps_port40000");  // left before the run: not the run's
    touch("sem.fastrtps_port40000_mutex");
    touch("not_fast_dds");
    return dds_shm_files(dir_);
  }();
  // Left by a killed agent: a port without its lock file, with its semaphore; a segment whose
  // lock file nobody holds.
  touch("fastrtps_port41234");
  touch("sem.fastrtps_port41234_mutex");
  touch("fastrtps_0123456789abcdef");
  touch("fastrtps_0123456789abcdef_el");
  // A live participant's (another run's): its segment locked, its port mapped by a peer.
  touch("fastrtps_fedcba9876543210");
  hold_lock("fastrtps_fedcba9876543210_el");
  touch("fastrtps_port45678");
  map("fastrtps_port45678");
  touch("sem.fastrtps_port45678_mutex");

  const auto dead = dead_dds_files(dir_);
  EXPECT_TRUE(dead.count("fastrtps_port41234"));
  EXPECT_TRUE(dead.count("fastrtps_0123456789abcdef_el"));
  EXPECT_FALSE(dead.count("fastrtps_fedcba9876543210"));
  EXPECT_FALSE(dead.count("sem.fastrtps_port45678_mutex"));  // its port is mapped

  auto removed = remove_dead_dds_files(before_run, dir_);
  std::sort(removed.begin(), removed.end());
  EXPECT_EQ(removed, (std::vector<std::string>{
                         "fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el",
                         "fastrtps_port41234", "sem.fastrtps_port41234_mutex"}));
  for (const char* kept :
       {"fastrtps_port40000", "sem.fastrtps_port40000_mutex", "not_fast_dds",
        "fastrtps_fedcba9876543210", "fastrtps_fedcba9876543210_el", "fastrtps_port45678",
        "sem.fastrtps_port45678_mutex"})
    EXPECT_TRUE(exists(kept)) << kept;
  EXPECT_TRUE(remove_dead_dds_files(before_run, dir_).empty());
}

TEST_F(DdsShm, ASegmentOfADeadOwnerThatOnlyThisProcessStillMapsIsDead) {
  const auto before_run = dds_shm_files(dir_);
  // A killed peer's segment that this process's transport still maps: its lock file is free.
  touch("fastrtps_00000000000000aa");
  touch("fastrtps_00000000000000aa_el");
  map("fastrtps_00000000000000aa");
  // A live owner's segment that this process also maps: its lock file is held.
  touch("fastrtps_00000000000000bb");
  hold_lock("fastrtps_00000000000000bb_el");
  map("fastrtps_00000000000000bb");
  // A port (no lock file) that this process maps: the mapping is all there is to tell, so it is
  // in use.
  touch("fastrtps_port47000");
  map("fastrtps_port47000");

  const auto dead = dead_dds_files(dir_);
  EXPECT_EQ(dead, (std::set<std::string>{"fastrtps_00000000000000aa",
                                         "fastrtps_00000000000000aa_el"}));
  auto removed = remove_dead_dds_files(before_run, dir_);
  std::sort(removed.begin(), removed.end());
  EXPECT_EQ(removed, (std::vector<std::string>{"fastrtps_00000000000000aa",
                                               "fastrtps_00000000000000aa_el"}));
  for (const char* kept : {"fastrtps_00000000000000bb", "fastrtps_00000000000000bb_el",
                           "fastrtps_port47000"})
    EXPECT_TRUE(exists(kept)) << kept;
}

}  // namespace
}  // namespace tacc::launch
