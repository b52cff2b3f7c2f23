// Fast DDS's files in /dev/shm. With the shared-memory transport (agent/dds/shared_memory.hpp)
// every participant keeps there a segment (fastrtps_<16 hex digits>), its listening ports
// (fastrtps_port<N>) with their semaphores (sem.fastrtps_port<N>_mutex), and lock files (_el)
// that the owner holds while it lives. A process that exits removes its own; one killed (kill -9)
// leaves them. Measured with the shipped profile, a channel and 3 agents, one agent killed: its
// segment went (a peer removed it), 4 of the 8 port files stayed, without their lock files, with
// their semaphores; a later run removes none of them (its ports are other numbers: the kernel
// picks them). A supervisor (tacc_launch, tacc_trainer's DDS mode) therefore removes, once its
// children are gone, the files its run left (remove_dead_dds_files).
#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace tacc::launch {

// The names of Fast DDS's files in `dir` (fastrtps_*, sem.fastrtps_*, fast_datasharing_*).
std::set<std::string> dds_shm_files(const std::filesystem::path& dir = "/dev/shm");

// The Fast DDS files of `dir` that no live process uses: a segment or port (with its lock file and
// semaphore) that belongs to this user, whose lock file is gone or held by no one (the test of
// Fast DDS's `fastdds shm clean`), and that no process maps (/proc/*/maps). A group whose lock
// file is there but free has a dead owner: this process's own mappings of it (its transport's
// leftovers of a peer that died) do not count, other processes' do.
std::set<std::string> dead_dds_files(const std::filesystem::path& dir = "/dev/shm");

// Removes the files of `dir` that Fast DDS processes left there since `before` was taken
// (dds_shm_files) and no live process uses, and returns their names. A segment or port goes with
// its lock file and semaphore, and only if: none of them was there before, all belong to this
// user, its lock file is gone or held by no one (the test of Fast DDS's `fastdds shm clean`), and
// no process maps any of them (/proc/*/maps; this one's mappings of a group with a free lock file
// aside, as for dead_dds_files). So files of another run started meanwhile (locked and mapped
// while it runs) and other users' files stay.
std::vector<std::string> remove_dead_dds_files(const std::set<std::string>& before,
                                               const std::filesystem::path& dir = "/dev/shm");

}  // namespace tacc::launch
