// libFuzzer target for the record reader (tacc_replay): any bytes are read as a record.pb,
// header and frames, each frame checked and accumulated, the summary computed; nothing may crash
// or read out of bounds. Every input is tried twice: as it is (the seal refuses nearly all of
// it), and with every entry re-sealed, so that the value checks behind the seal are what is
// fuzzed. Seeded with records of the shipped scenario by tests/fuzz/run_fuzzer.sh.
#include <cstdint>
#include <sstream>
#include <string>

#include "channel_emulator/record/record_format.hpp"
#include "channel_emulator/record/run_output.hpp"

namespace {

void replay_bytes(std::string bytes) {
  auto reader = tacc::channel::RecordReader::from_bytes(std::move(bytes), "record.pb");
  if (!reader) return;
  (void)tacc::channel::replay(**reader);
}

// The entries of `bytes` (length-delimited, parsed as they come) written again with fresh seals.
std::string resealed(const std::string& bytes) {
  std::ostringstream out;
  size_t at = 0;
  bool header = true;
  while (at < bytes.size()) {
    uint64_t len = 0;
    int shift = 0;
    while (at < bytes.size() && shift < 35) {
      const auto c = static_cast<unsigned char>(bytes[at++]);
      len |= static_cast<uint64_t>(c & 0x7f) << shift;
      shift += 7;
      if (!(c & 0x80)) break;
    }
    if (len > bytes.size() - at) break;
    const std::string entry = bytes.substr(at, len);
    at += len;
    if (header) {
      tacc::idl::RecordHeader h;
      if (!h.ParseFromString(entry)) break;
      h.clear_checksum();
      h.set_format(tacc::channel::kRecordFormat);
      tacc::channel::write_sealed(out, h, tacc::channel::kHeaderChecksumField);
      header = false;
    } else {
      tacc::idl::FrameRecord f;
      if (!f.ParseFromString(entry)) break;
      f.clear_checksum();
      tacc::channel::write_sealed(out, f, tacc::channel::kFrameChecksumField);
    }
  }
  return out.str();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  replay_bytes(bytes);
  replay_bytes(resealed(bytes));
  return 0;
}
