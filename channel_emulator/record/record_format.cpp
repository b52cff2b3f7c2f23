#include "channel_emulator/record/record_format.hpp"

#include <array>
#include <fstream>
#include <sstream>

#include "agent/common/log.hpp"

namespace tacc::channel {

namespace fs = std::filesystem;

namespace {

constexpr size_t kSealBytes = 9;  // the field's one-byte tag and 8 bytes of checksum

char seal_tag(int field) { return static_cast<char>((field << 3) | 1); }  // wire type fixed64

// The seal appended to an entry: the checksum field's tag and the checksum, little-endian.
std::array<char, kSealBytes> seal_of(uint64_t sum, int field) {
  std::array<char, kSealBytes> seal{};
  seal[0] = seal_tag(field);
  for (int i = 0; i < 8; ++i) seal[1 + i] = static_cast<char>((sum >> (8 * i)) & 0xff);
  return seal;
}

bool seal_holds(const std::string& bytes, int field) {
  if (bytes.size() < kSealBytes) return false;
  const size_t body = bytes.size() - kSealBytes;
  if (bytes[body] != seal_tag(field)) return false;
  uint64_t stored = 0;
  for (int i = 7; i >= 0; --i)
    stored = (stored << 8) | static_cast<unsigned char>(bytes[body + 1 + i]);
  return stored == fnv1a64(bytes.substr(0, body));
}

}  // namespace

uint64_t fnv1a64(const std::string& bytes) { return fnv1a64(std::string_view(bytes)); }

uint64_t fnv1a64(std::string_view bytes) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string sealed_bytes(const google::protobuf::MessageLite& m, int checksum_field) {
  std::string bytes = m.SerializeAsString();
  const auto seal = seal_of(fnv1a64(bytes), checksum_field);
  bytes.append(seal.data(), seal.size());
  return bytes;
}

namespace {

// One sealed, length-delimited entry of `body` (a message's serialized bytes).
bool write_sealed_body(std::ostream& out, std::string_view body, int checksum_field) {
  const uint64_t sum = fnv1a64(body);
  char head[10];
  size_t n = 0;
  for (uint64_t v = body.size() + kSealBytes;; v >>= 7) {
    if (v < 0x80) {
      head[n++] = static_cast<char>(v);
      break;
    }
    head[n++] = static_cast<char>((v & 0x7f) | 0x80);
  }
  out.write(head, static_cast<std::streamsize>(n));
  out.write(body.data(), static_cast<std::streamsize>(body.size()));
  const auto seal = seal_of(sum, checksum_field);
  out.write(seal.data(), static_cast<std::streamsize>(seal.size()));
  return static_cast<bool>(out);
}

constexpr size_t kBatchBytes = 256 << 10;  // handed to the thread when this full

}  // namespace

bool write_sealed(std::ostream& out, const google::protobuf::MessageLite& m, int checksum_field) {
  // The bytes of sealed_bytes(), written without building the entry: the buffer is kept from
  // one entry to the next (a run writes one per frame).
  thread_local std::string body;
  body.clear();
  if (!m.AppendToString(&body)) return false;
  return write_sealed_body(out, body, checksum_field);
}

SealedWriter::SealedWriter(std::ostream& out) : out_(out), thread_([this] { run(); }) {}

SealedWriter::~SealedWriter() { finish(); }

bool SealedWriter::add(const google::protobuf::MessageLite& m, int checksum_field) {
  if (finished_) return false;
  const size_t before = filling_.bodies.size();
  if (!m.AppendToString(&filling_.bodies)) {
    filling_.bodies.resize(before);
    return false;
  }
  filling_.entries.emplace_back(static_cast<uint32_t>(filling_.bodies.size() - before),
                                checksum_field);
  if (filling_.bodies.size() >= kBatchBytes) {
    std::unique_lock lock(mu_);
    cv_.wait(lock, [this] { return !has_work_; });  // the thread is done with writing_
    std::swap(filling_, writing_);
    has_work_ = true;
    cv_.notify_all();
    filling_.bodies.clear();
    filling_.entries.clear();
  }
  return !failed_.load(std::memory_order_relaxed);
}

bool SealedWriter::finish() {
  if (finished_) return !failed_;
  finished_ = true;
  {
    std::unique_lock lock(mu_);
    cv_.wait(lock, [this] { return !has_work_; });
    stop_ = true;
    cv_.notify_all();
  }
  thread_.join();
  write(filling_);  // the last, partial batch, on this thread now that it is alone
  filling_ = {};
  return !failed_;
}

void SealedWriter::run() {
  std::unique_lock lock(mu_);
  while (true) {
    cv_.wait(lock, [this] { return has_work_ || stop_; });
    if (has_work_) {
      lock.unlock();
      write(writing_);
      lock.lock();
      has_work_ = false;
      cv_.notify_all();
      continue;
    }
    return;  // stop_ and nothing left
  }
}

void SealedWriter::write(const Batch& b) {
  size_t at = 0;
  for (const auto& [size, field] : b.entries) {
    if (!write_sealed_body(out_, std::string_view(b.bodies).substr(at, size), field))
      failed_ = true;
    at += size;
  }
}

Error RecordReader::corrupt(const std::string& what) const {
  return Error::corruption(name_ + ": " + what);
}

Result<std::unique_ptr<RecordReader>> RecordReader::open(const fs::path& path) {
  std::unique_ptr<RecordReader> r(new RecordReader(path.string()));
  auto in = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*in) return Error::not_found(path.string() + ": cannot open");
  std::error_code ec;
  r->file_size_ = fs::file_size(path, ec);
  if (ec) return Error::not_found(path.string() + ": cannot open: " + ec.message());
  r->in_ = std::move(in);
  return start(std::move(r));
}

Result<std::unique_ptr<RecordReader>> RecordReader::from_bytes(std::string bytes,
                                                               const std::string& name) {
  std::unique_ptr<RecordReader> r(new RecordReader(name));
  r->file_size_ = bytes.size();
  r->in_ = std::make_unique<std::istringstream>(std::move(bytes));
  return start(std::move(r));
}

Result<std::unique_ptr<RecordReader>> RecordReader::start(std::unique_ptr<RecordReader> r) {
  std::string bytes;
  auto got = r->read_entry(&bytes, "header");
  if (!got) return got.error();
  if (!*got) return r->corrupt("not a tacc record (bad or missing header)");
  const bool sealed = seal_holds(bytes, kHeaderChecksumField);
  if (!r->header_.ParseFromString(bytes))
    return r->corrupt(sealed ? "header: not a RecordHeader"
                             : "not a tacc record (bad or missing header)");
  const std::string& format = r->header_.format();
  if (sealed) {
    if (format != kRecordFormat)
      return r->corrupt("header: format '" + format.substr(0, 64) + "', this build reads " +
                        kRecordFormat + " and " + kRecordFormatUnsealed);
  } else if (format == kRecordFormatUnsealed) {
    r->sealed_ = false;
    log::warning("record", "%s: a %s record has no checksums: corruption cannot be detected",
                 r->name_.c_str(), kRecordFormatUnsealed);
  } else if (format == kRecordFormat) {
    return r->corrupt("header (byte 0): corrupt header: checksum mismatch");
  } else {
    return r->corrupt("not a tacc record (bad or missing header)");
  }
  return r;
}

Result<bool> RecordReader::read_entry(std::string* bytes, const std::string& what) {
  const uint64_t at = offset_;
  const std::string where = what + " (byte " + std::to_string(at) + "): corrupt " +
                            (frames_read_ == 0 && what == "header" ? "header" : "frame record");
  uint64_t size = 0;
  int shift = 0, used = 0;
  while (true) {
    const int c = in_->get();
    if (c == std::char_traits<char>::eof()) {
      if (used == 0) return false;
      return corrupt(where + ": truncated length");
    }
    ++used;
    size |= static_cast<uint64_t>(c & 0x7f) << shift;
    if (!(c & 0x80)) break;
    shift += 7;
    if (used == 5) return corrupt(where + ": bad length");
  }
  if (size > kMaxRecordEntryBytes)
    return corrupt(where + ": " + std::to_string(size) + " bytes, more than the limit of " +
                   std::to_string(kMaxRecordEntryBytes));
  if (at + used + size > file_size_)
    return corrupt(where + ": truncated (" + std::to_string(size) + " bytes announced, " +
                   std::to_string(file_size_ - at - used) + " left in the file)");
  bytes->resize(size);
  in_->read(bytes->data(), static_cast<std::streamsize>(size));
  if (static_cast<uint64_t>(in_->gcount()) != size) return corrupt(where + ": truncated");
  offset_ = at + used + size;
  return true;
}

Result<bool> RecordReader::next(idl::FrameRecord* frame) {
  const std::string what = "frame " + std::to_string(frames_read_ + 1);
  const uint64_t at = offset_;
  std::string bytes;
  auto got = read_entry(&bytes, what);
  if (!got || !*got) return got;
  const std::string where = what + " (byte " + std::to_string(at) + "): corrupt frame record";
  if (sealed_ && !seal_holds(bytes, kFrameChecksumField))
    return corrupt(where + ": checksum mismatch");
  if (!frame->ParseFromString(bytes)) return corrupt(where + ": does not parse");
  ++frames_read_;
  return true;
}

}  // namespace tacc::channel
