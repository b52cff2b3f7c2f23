// record.pb as untrusted input (issue 11): every id and count a replay reads is checked before it
// indexes anything, and the seal finds a flipped bit. The records here are written the way a
// hostile or broken writer would: sealed correctly around bad values (so the checks, not the
// seal, must refuse them), or with the bytes themselves corrupted.
#include <google/protobuf/util/delimited_message_util.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "channel_emulator/record/record_format.hpp"
#include "channel_emulator/record/run_output.hpp"
#include "tests/fuzz/mutations.hpp"

#ifndef TACC_SOURCE_DIR
#error "TACC_SOURCE_DIR must point at the repository root"
#endif

namespace tacc::channel {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 20;

class RecordInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tacc_record_input_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    auto file = agent::load_scenario_file(std::string(TACC_SOURCE_DIR) +
                                          "/launch/scenarios/sar_10uav_20tasks.json");
    ASSERT_TRUE(file) << file.error().message;
    auto s = agent::resolve_scenario(*file, 1);
    ASSERT_TRUE(s) << s.error().message;
    scenario_ = *s;
    header_.set_format(kRecordFormat);
    *header_.mutable_scenario() = agent::to_proto(scenario_);
    header_.set_seed(1);
    header_.set_clock("virtual");
    header_.set_frames(kFrames);
    for (int a = 0; a < scenario_.num_agents(); ++a) {
      auto* ni = header_.add_nodes();
      ni->set_node(a);
      ni->set_kind("virtual");
    }
    // Node a holds task a from frame a + 1 on and sends in slot a every frame.
    for (int f = 1; f <= kFrames; ++f) {
      idl::FrameRecord& fr = frames_.emplace_back();
      fr.set_frame(f);
      for (int a = 0; a < scenario_.num_agents(); ++a) {
        auto* u = fr.add_uplinks();
        u->set_node(a);
        u->set_status(1);
        u->set_transmit(true);
        u->set_message("bid");
        if (f > a) {
          u->add_bundle(a);
          u->add_path(a);
        }
        auto* g = fr.add_grants();
        g->set_sender(a);
        g->set_first_slot(a);
        g->set_num_slots(1);
        g->set_bytes(100);
        auto* d = fr.add_deliveries();
        d->set_source(a);
        d->set_receiver((a + 1) % scenario_.num_agents());
        d->set_slot(a);
      }
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The bytes of a record of header and frames; `sealed` false: the format before the seal.
  static std::string bytes(const idl::RecordHeader& header,
                           const std::vector<idl::FrameRecord>& frames, bool sealed = true) {
    std::ostringstream out;
    if (sealed) {
      EXPECT_TRUE(write_sealed(out, header, kHeaderChecksumField));
      for (const auto& f : frames) EXPECT_TRUE(write_sealed(out, f, kFrameChecksumField));
    } else {
      idl::RecordHeader old = header;
      old.set_format(kRecordFormatUnsealed);
      EXPECT_TRUE(google::protobuf::util::SerializeDelimitedToOstream(old, &out));
      for (const auto& f : frames)
        EXPECT_TRUE(google::protobuf::util::SerializeDelimitedToOstream(f, &out));
    }
    return out.str();
  }
  // Writes them as record.pb.
  fs::path write(const idl::RecordHeader& header, const std::vector<idl::FrameRecord>& frames,
                 bool sealed = true) {
    const fs::path p = dir_ / "record.pb";
    std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes(header, frames, sealed);
    return p;
  }
  // The replay of a record's bytes, in memory.
  static Result<idl::RunSummary> replay_bytes(const std::string& b) {
    auto reader = RecordReader::from_bytes(b, "record.pb");
    if (!reader) return reader.error();
    auto r = replay(**reader);
    if (!r) return r.error();
    return r->summary;
  }
  fs::path write() { return write(header_, frames_); }

  static std::string read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  fs::path write_bytes(const std::string& bytes) {
    const fs::path p = dir_ / "bytes.pb";
    std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
    return p;
  }

  // The replay refuses the record as bad input (exit 2) and says `what`.
  void expect_refused(const fs::path& record, const std::string& what) {
    auto r = replay_record(record, dir_ / "out");
    ASSERT_FALSE(r) << "accepted; expected: " << what;
    EXPECT_EQ(r.error().code, Code::kCorruption) << r.error().message;
    EXPECT_EQ(exit_code(r.error()), 2);
    EXPECT_NE(r.error().message.find(what), std::string::npos) << r.error().message;
  }

  fs::path dir_;
  agent::Scenario scenario_;
  idl::RecordHeader header_;
  std::vector<idl::FrameRecord> frames_;
};

TEST_F(RecordInputTest, TheWellFormedRecordReplays) {
  auto r = replay_record(write(), dir_ / "out");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->steps_run(), kFrames);
  EXPECT_EQ(r->metrics().unassigned_tasks(), 10);  // 10 agents of capacity >= 1, 20 tasks
}

// The reproductions: a task id in the last frame's uplink path of 1000000 (SIGSEGV),
// 4294967295 (double free), 20 (one past the end: an invalid heap write, exit 0).
TEST_F(RecordInputTest, ATaskIdOutOfRangeIsRefusedNamingFrameAndField) {
  for (uint32_t id : {1000000u, 4294967295u, 20u}) {
    auto frames = frames_;
    frames.back().mutable_uplinks(3)->set_path(0, id);
    expect_refused(write(header_, frames), "frame 20: uplinks[3].path[0]: task " +
                                               std::to_string(id) +
                                               " out of range, the scenario has 20 tasks");
    frames.back().mutable_uplinks(3)->set_bundle(0, id);
    expect_refused(write(header_, frames), "frame 20: uplinks[3].bundle[0]: task");
  }
}

// The header cut to 5 tasks (SIGABRT): the frames name tasks the header does not have.
TEST_F(RecordInputTest, AHeaderWithFewerTasksThanTheFramesUseIsRefused) {
  idl::RecordHeader cut = header_;
  cut.mutable_scenario()->mutable_tasks()->DeleteSubrange(5, 15);
  expect_refused(write(cut, frames_),
                 "frame 6: uplinks[5].bundle[0]: task 5 out of range, the scenario has 5 tasks");
}

TEST_F(RecordInputTest, NodeIdsSlotsAndCountsOutOfRangeAreRefused) {
  struct Case {
    std::function<void(idl::FrameRecord&)> edit;
    std::string what;
  };
  const std::vector<Case> cases = {
      {[](auto& f) { f.mutable_uplinks(2)->set_node(10); },
       "uplinks[2].node: node 10 out of range"},
      {[](auto& f) { f.mutable_uplinks(2)->set_node(4294967295u); }, "uplinks[2].node: node"},
      {[](auto& f) { f.mutable_uplinks(2)->set_node(1); }, "uplinks[2].node: node 1 answers twice"},
      {[](auto& f) { f.mutable_uplinks(2)->set_status(7); }, "uplinks[2].status: unknown status 7"},
      {[](auto& f) { f.mutable_uplinks(2)->add_path(3); }, "uplinks[2].path: not a permutation"},
      {[](auto& f) {
         f.mutable_uplinks(2)->add_bundle(2);
         f.mutable_uplinks(2)->add_path(2);
       },
       "uplinks[2].bundle: a task appears twice"},
      {[](auto& f) {
         for (int t = 0; t < 20; ++t) f.mutable_uplinks(2)->add_bundle(t);
       },
       "uplinks[2].bundle: 21 tasks, agent 2's capacity is"},
      {[](auto& f) { f.add_missing(1000000); }, "missing[0]: node 1000000 out of range"},
      {[](auto& f) { f.add_went_down(10); }, "went_down[0]: node 10 out of range"},
      {[](auto& f) { f.add_late(4294967295u); }, "late[0]: node 4294967295 out of range"},
      {[](auto& f) { f.mutable_grants(1)->set_sender(99); }, "grants[1].sender: node 99"},
      {[](auto& f) { f.mutable_grants(1)->set_first_slot(64); }, "grants[1]: slots 64+1 outside"},
      {[](auto& f) { f.mutable_grants(1)->set_num_slots(4294967295u); }, "grants[1]: slots 1+"},
      {[](auto& f) { f.mutable_grants(1)->set_bytes(126); }, "grants[1].bytes: 126 bytes do not"},
      {[](auto& f) { f.mutable_grants(1)->set_queue_delay_frames(1u << 31); },
       "grants[1].queue_delay_frames"},
      {[](auto& f) { f.mutable_deliveries(4)->set_receiver(10); }, "deliveries[4].receiver: node"},
      {[](auto& f) { f.mutable_deliveries(4)->set_source(65535); }, "deliveries[4].source: node"},
      {[](auto& f) { f.mutable_deliveries(4)->set_slot(64); }, "deliveries[4].slot: slot 64"},
      {[](auto& f) { f.add_rejected()->set_node(10); }, "rejected[0].node: node 10"},
      {[](auto& f) {
         auto* r = f.add_rejected();
         r->set_reason(std::string(5000, 'x'));
       },
       "rejected[0].reason: longer than 4096 bytes"},
      {[](auto& f) { f.set_lag_s(std::nan("")); }, "lag_s: must be finite"},
      {[](auto& f) { f.set_lag_s(-1); }, "lag_s: must be finite and >= 0"},
  };
  for (const Case& c : cases) {
    auto frames = frames_;
    c.edit(frames[6]);
    expect_refused(write(header_, frames), "frame 7: " + c.what);
  }
}

TEST_F(RecordInputTest, HeaderValuesOutOfRangeAreRefused) {
  struct Case {
    std::function<void(idl::RecordHeader&)> edit;
    std::string what;
  };
  const std::vector<Case> cases = {
      {[](auto& h) { h.add_nodes()->set_node(10); }, "header.nodes: 11 nodes, the scenario has 10"},
      {[](auto& h) { h.mutable_nodes(3)->set_node(4); }, "header.nodes[3].node: must be 3, got 4"},
      {[](auto& h) { h.mutable_nodes(3)->set_kind("x"); }, "header.nodes[3].kind"},
      {[](auto& h) { h.add_never_connected(4294967295u); }, "header.never_connected[0]: node"},
      {[](auto& h) { h.set_frames(4294967295u); }, "header.frames: must be at most"},
      {[](auto& h) { h.set_clock("sundial"); }, "header.clock: must be virtual or realtime"},
      {[](auto& h) { h.mutable_verdict_bounds()->set_max_lag_s(-1); },
       "header.verdict_bounds.max_lag_s"},
      {[](auto& h) { h.mutable_scenario()->clear_agents(); }, "header scenario invalid: agents"},
  };
  for (const Case& c : cases) {
    idl::RecordHeader h = header_;
    c.edit(h);
    expect_refused(write(h, frames_), c.what);
  }
}

TEST_F(RecordInputTest, FramesBeyondTheHeadersCountOrOutOfOrderAreRefused) {
  auto frames = frames_;
  frames.push_back(frames.back());
  frames.back().set_frame(kFrames + 1);
  expect_refused(write(header_, frames), "frame 21: frame: beyond the header's 20 frames");
  frames = frames_;
  frames[4].set_frame(9);
  expect_refused(write(header_, frames), "frame 9 where 5 was expected");
}

// The issue: 152 of 200 bit flips replayed as if nothing happened. With the seal every flipped
// bit is refused (seeded sample of 1000 positions over the whole file), naming where.
TEST_F(RecordInputTest, EveryFlippedBitIsRefusedNamingTheEntry) {
  const std::string good = read(write());
  std::mt19937_64 rng(11);
  int refused = 0;
  for (int i = 0; i < 1000; ++i) {
    std::string bad = good;
    const size_t at = rng() % bad.size();
    bad[at] ^= static_cast<char>(1u << (rng() % 8));
    auto r = replay_bytes(bad);
    ASSERT_FALSE(r) << "bit flip at byte " << at << " replayed";
    EXPECT_EQ(exit_code(r.error()), 2);
    const std::string& m = r.error().message;
    EXPECT_TRUE(m.find("frame ") != std::string::npos || m.find("header") != std::string::npos)
        << m;
    ++refused;
  }
  EXPECT_EQ(refused, 1000);
  // The issue's own reproduction: a task id rewritten in the last frame's uplink path, bytes only.
  idl::FrameRecord last = frames_.back();
  const std::string before = sealed_bytes(last, kFrameChecksumField);
  last.mutable_uplinks(9)->set_path(0, 8);  // task 9 -> 8: same length
  const std::string after = sealed_bytes(last, kFrameChecksumField);
  std::string bad = good;
  const size_t where = bad.rfind(before);
  ASSERT_NE(where, std::string::npos);
  bad.replace(where, after.size() - 9, after.substr(0, after.size() - 9));  // old seal kept
  expect_refused(write_bytes(bad), "frame 20 (byte " + std::to_string(where - 2) +
                                       "): corrupt frame record: checksum mismatch");
}

TEST_F(RecordInputTest, AnOldRecordWithoutChecksumsIsReadWithItsValuesChecked) {
  auto sealed = replay_record(write(), dir_ / "out");
  ASSERT_TRUE(sealed) << sealed.error().message;
  auto old = replay_record(write(header_, frames_, /*sealed=*/false), dir_ / "out_old");
  ASSERT_TRUE(old) << old.error().message;
  EXPECT_EQ(old->SerializeAsString(), sealed->SerializeAsString());
  auto frames = frames_;
  frames.back().mutable_uplinks(3)->set_path(0, 1000000);
  expect_refused(write(header_, frames, false), "frame 20: uplinks[3].path[0]: task 1000000");
}

TEST_F(RecordInputTest, AnEntryLongerThanTheLimitOrTheFileIsRefusedWithoutReadingIt) {
  // A header announcing 1 GiB, then nothing.
  expect_refused(
      write_bytes(std::string("\x80\x80\x80\x80\x04", 5)),
      "header (byte 0): corrupt header: 1073741824 bytes, more than the limit of 67108864");
  std::string good = read(write());
  expect_refused(write_bytes(good.substr(0, good.size() - 3)), "frame 20 (byte");
  expect_refused(write_bytes(good + "\x05" + "ab"), "frame 21 (byte");
  expect_refused(write_bytes(""), "not a tacc record");
}

// 600 seeded mutations of the record (bit flips, truncations, 0xFF runs, duplicated chunks,
// inserted bytes), and 600 of its frames re-sealed around the mutated bytes (so they reach the
// value checks): each replays or is refused as corrupt; nothing crashes; memory stays bounded.
TEST_F(RecordInputTest, MutatedRecordsReplayOrAreRefused) {
  const long rss_before = tacc::testing::peak_rss_mib();
  const std::string good = read(write());
  std::mt19937_64 rng(12);
  int refused = 0, replayed = 0;
  for (int i = 0; i < 600; ++i) {
    auto r = replay_bytes(tacc::testing::mutate_bytes(good, rng));
    if (r) {
      ++replayed;
    } else {
      ++refused;
      EXPECT_EQ(r.error().code, Code::kCorruption) << r.error().message;
    }
  }
  for (int i = 0; i < 600; ++i) {
    auto frames = frames_;
    const size_t k = rng() % frames.size();
    idl::FrameRecord f;
    if (!f.ParseFromString(tacc::testing::mutate_bytes(frames[k].SerializeAsString(), rng)))
      continue;
    frames[k] = f;
    auto r = replay_bytes(bytes(header_, frames));
    if (r) {
      ++replayed;
    } else {
      ++refused;
      EXPECT_EQ(r.error().code, Code::kCorruption) << r.error().message;
    }
  }
  EXPECT_GT(refused, 500);
  EXPECT_LT(tacc::testing::peak_rss_mib() - rss_before, 256);
  std::cout << "mutated records: " << refused << " refused, " << replayed << " replayed\n";
}

}  // namespace
}  // namespace tacc::channel

namespace tacc::channel {
namespace {

// The threaded writer writes exactly write_sealed's bytes, in order: entries of many sizes
// (empty, small, larger than a batch) across many batch hand-overs, headers and frames mixed.
TEST(SealedWriter, WritesTheBytesOfWriteSealedInOrder) {
  std::ostringstream direct, threaded;
  std::mt19937 rng(3);
  std::vector<idl::FrameRecord> frames;
  for (int f = 1; f <= 600; ++f) {
    idl::FrameRecord r;
    r.set_frame(f);
    const int uplinks = static_cast<int>(rng() % 40);
    for (int u = 0; u < uplinks; ++u) {
      auto* up = r.add_uplinks();
      up->set_node(u);
      up->set_message(std::string(rng() % (f % 97 == 0 ? 300000 : 800), static_cast<char>(f)));
    }
    frames.push_back(std::move(r));
  }
  idl::RecordHeader header;
  header.set_format(kRecordFormat);
  header.set_frames(600);
  {
    SealedWriter w(threaded);
    for (size_t i = 0; i < frames.size(); ++i) {
      ASSERT_TRUE(write_sealed(direct, frames[i], kFrameChecksumField));
      ASSERT_TRUE(w.add(frames[i], kFrameChecksumField));
      if (i % 100 == 0) {
        ASSERT_TRUE(write_sealed(direct, header, kHeaderChecksumField));
        ASSERT_TRUE(w.add(header, kHeaderChecksumField));
      }
    }
    ASSERT_TRUE(w.finish());
  }
  EXPECT_GT(direct.str().size(), 4u << 20);
  EXPECT_EQ(threaded.str(), direct.str());
}

// A stream that fails is reported by a later add() or by finish().
TEST(SealedWriter, AFailedWriteIsReported) {
  std::ostringstream out;
  out.setstate(std::ios::badbit);
  SealedWriter w(out);
  idl::FrameRecord r;
  r.set_frame(1);
  r.add_uplinks()->set_message(std::string(4096, 'x'));
  // Whether a given add() already sees it depends on when the thread got to the batch;
  // finish() always does.
  for (int i = 0; i < 200; ++i) (void)w.add(r, kFrameChecksumField);
  EXPECT_FALSE(w.finish());
  EXPECT_FALSE(w.add(r, kFrameChecksumField));
}

}  // namespace
}  // namespace tacc::channel
