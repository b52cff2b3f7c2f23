// record.pb's framing (idl/run_record.proto): a RecordHeader, then one FrameRecord per frame, each
// written as a varint length and the message's bytes. Since format "tacc-record-2" every entry is
// sealed: its last field is a fixed64 checksum, the FNV-1a 64 of the entry's bytes before that
// field (RecordHeader.checksum, FrameRecord.checksum), so a flipped bit anywhere in an entry is
// found and named by the entry it is in. The file stays a plain sequence of length-delimited
// messages (any Protobuf reader can read it, the checksum being one more field).
//
// RecordReader trusts nothing it reads: an entry longer than kMaxRecordEntryBytes, a length that
// runs past the end of the file, a broken seal or bytes that do not parse are refused, naming the
// entry and its byte offset. A "tacc-record-1" file (written before the seal existed) is read
// with a warning on stderr: its corruption cannot be detected, only its out-of-range values
// (record_check.hpp).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <memory>
#include <mutex>
#include <ostream>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "agent/common/status.hpp"
#include "idl/run_record.pb.h"

namespace tacc::channel {

inline constexpr const char* kRecordFormat = "tacc-record-2";
inline constexpr const char* kRecordFormatUnsealed = "tacc-record-1";
// Largest header or frame entry, bytes. A frame of the largest scenario the validation admits
// (kMaxAgents agents, each with a full bid message and bundle) stays below 8 MiB.
inline constexpr uint32_t kMaxRecordEntryBytes = 64u << 20;
inline constexpr int kHeaderChecksumField = 11;  // RecordHeader.checksum
inline constexpr int kFrameChecksumField = 14;   // FrameRecord.checksum

// FNV-1a 64 of `bytes`.
uint64_t fnv1a64(const std::string& bytes);
uint64_t fnv1a64(std::string_view bytes);

// The message's bytes with its seal appended (its checksum field must be unset).
std::string sealed_bytes(const google::protobuf::MessageLite& m, int checksum_field);
// Writes one sealed, length-delimited entry. False if the stream fails.
bool write_sealed(std::ostream& out, const google::protobuf::MessageLite& m, int checksum_field);

// write_sealed() of many entries, the sealing and writing done by a thread of its own: add()
// serializes the message (the caller may then reuse it) into a batch; full batches go to the
// thread, which seals every entry and writes it. The stream then holds exactly the bytes
// write_sealed() would have written, in order. A failed write is reported by a later add() and
// by finish(). The stream must not be used by anyone else until finish() returns.
class SealedWriter {
 public:
  explicit SealedWriter(std::ostream& out);
  ~SealedWriter();  // finish()es
  SealedWriter(const SealedWriter&) = delete;
  SealedWriter& operator=(const SealedWriter&) = delete;
  // False once a write has failed, and after finish().
  bool add(const google::protobuf::MessageLite& m, int checksum_field);
  // Writes what is left and stops the thread; false if any write failed.
  bool finish();

 private:
  struct Batch {
    std::string bodies;  // the entries' serialized bytes, one after the other
    std::vector<std::pair<uint32_t, int>> entries;  // (body size, checksum field)
  };
  void run();
  void write(const Batch& b);

  std::ostream& out_;
  Batch filling_, writing_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool has_work_ = false, stop_ = false, finished_ = false;
  std::atomic<bool> failed_{false};
  std::thread thread_;
};

class RecordReader {
 public:
  // Opens `path` and reads its header. Errors (all naming the file): not found; corruption: no
  // header, a header that is not a tacc record or fails its seal.
  static Result<std::unique_ptr<RecordReader>> open(const std::filesystem::path& path);
  // The same over a record's bytes in memory; errors name the record `name`.
  static Result<std::unique_ptr<RecordReader>> from_bytes(std::string bytes,
                                                          const std::string& name);

  const idl::RecordHeader& header() const { return header_; }
  // False for a "tacc-record-1" record (no checksums).
  bool sealed() const { return sealed_; }
  const std::string& name() const { return name_; }
  // Reads the next frame entry into `frame`: true, or false at the clean end of the file.
  // Corruption naming the entry ("frame 7 (byte 1234)") otherwise. The frame's values are not
  // checked here (check_frame, record_check.hpp).
  Result<bool> next(idl::FrameRecord* frame);

 private:
  explicit RecordReader(std::string name) : name_(std::move(name)) {}
  static Result<std::unique_ptr<RecordReader>> start(std::unique_ptr<RecordReader> r);
  // The next entry's bytes: true, false at a clean end; `what` names the entry in errors.
  Result<bool> read_entry(std::string* bytes, const std::string& what);
  Error corrupt(const std::string& what) const;

  std::string name_;  // the file, in errors
  std::unique_ptr<std::istream> in_;
  uint64_t offset_ = 0;     // of the next entry
  uint64_t file_size_ = 0;  // bytes
  uint32_t frames_read_ = 0;
  idl::RecordHeader header_;
  bool sealed_ = true;
};

}  // namespace tacc::channel
