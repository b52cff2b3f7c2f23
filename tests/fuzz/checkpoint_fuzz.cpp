// libFuzzer target for the trainer's checkpoint reader (tacc_trainer --resume): any bytes are
// loaded as DIR/checkpoint.pb (Checkpoint::load reads a file, so each input is written to one)
// and, when they load, restored into a learner; nothing may crash. Half of the inputs are
// re-sealed with a valid checksum so that restore()'s checks are reached. Seeded with a checkpoint
// of a one-iteration training run by tests/fuzz/run_fuzzer.sh.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "trainer/training/checkpoint.hpp"

namespace {

void load_and_restore(const std::filesystem::path& file, const std::string& bytes) {
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << bytes;
  }
  auto c = tacc::trainer::Checkpoint::load(file);
  if (!c) return;
  (void)c->iteration();
  (void)c->cost_limit_kb();
  tacc::trainer::Mocpo mocpo{tacc::trainer::MocpoOptions{}};
  (void)c->restore(mocpo);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      ("tacc_checkpoint_fuzz_" + std::to_string(::getpid()) + ".pb");
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  load_and_restore(file, bytes);
  tacc::idl::TrainerCheckpoint c;
  if (size > 0 && (data[size - 1] & 1) && c.ParseFromString(bytes)) {
    c.set_checksum(tacc::trainer::checkpoint_checksum(c));
    load_and_restore(file, c.SerializeAsString());
  }
  std::error_code ec;
  std::filesystem::remove(file, ec);  // nothing left in the temp directory when the run ends
  return 0;
}
