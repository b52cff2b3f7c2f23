// The files an emulation run leaves in its directory: scenario.json (resolved), record.pb (the
// header and every frame, length-delimited), frames.csv (one row per frame) and summary.json.
#pragma once

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "agent/common/status.hpp"
#include "channel_emulator/metrics/run_accumulator.hpp"
#include "channel_emulator/record/frame_observer.hpp"
#include "channel_emulator/record/record_format.hpp"

namespace tacc::channel {

class RunOutput {
 public:
  // Creates the directory and writes scenario.json and the record header. `observer` (may be
  // null; it must outlive the output) is told the header and then every frame written.
  static Result<std::unique_ptr<RunOutput>> open(const std::filesystem::path& dir,
                                                 const agent::Scenario& scenario,
                                                 const idl::RecordHeader& header,
                                                 FrameObserver* observer = nullptr);
  Status write_frame(const idl::FrameRecord& frame);
  // Writes summary.json from the accumulated frames plus `extra` (wall time, realtime figures,
  // start-up).
  Result<idl::RunSummary> finish(const idl::RunSummary& extra);
  const RunAccumulator& accumulator() const { return accumulator_; }

 private:
  RunOutput(std::filesystem::path dir, const agent::Scenario& scenario,
            const idl::RecordHeader& header);
  std::filesystem::path dir_;
  RunAccumulator accumulator_;
  // The files' buffers (1 MiB each: one write per many frames), declared before the streams
  // that use them.
  std::unique_ptr<char[]> record_buffer_, csv_buffer_;
  std::ofstream record_, csv_;
  // The frames' entries of record.pb, sealed and written by a thread of its own (destroyed, and
  // so finished, before the stream it writes).
  std::unique_ptr<SealedWriter> frames_;
  FrameObserver* observer_ = nullptr;
};

class RecordReader;

// The frames of an open record, checked as a replay checks them: the header's scenario resolved
// and check_header()ed, then every frame in order (1, 2, ...) and check_frame()ed. Errors:
// corruption naming the record, the frame and the field. Used by replay() and the Python reader.
class CheckedRecord {
 public:
  static Result<CheckedRecord> open(RecordReader& reader);
  const agent::Scenario& scenario() const { return scenario_; }
  // The next frame: true, false at the clean end of the record.
  Result<bool> next(idl::FrameRecord* frame);

 private:
  explicit CheckedRecord(RecordReader& reader) : reader_(&reader) {}
  RecordReader* reader_;
  agent::Scenario scenario_;
  uint32_t expected_ = 1;
};

// What a replay recomputes from a record: frames.csv's text and the summary.
struct Replayed {
  std::string csv;
  idl::RunSummary summary;
};
// Replays an open record: every frame read, checked (record_check.hpp) and accumulated; each
// checked frame is also given to `observer` (may be null) with its row. Errors: corruption naming
// the record, the frame and the field.
Result<Replayed> replay(RecordReader& reader, FrameObserver* observer = nullptr);

// Re-reads DIR/record.pb; writes frames.csv and summary.json into out_dir, recomputed from the
// record alone. Errors name the file and what is wrong (a corrupt record loses nothing written).
Result<idl::RunSummary> replay_record(const std::filesystem::path& record,
                                      const std::filesystem::path& out_dir,
                                      FrameObserver* observer = nullptr);

Status write_text_file(const std::filesystem::path& path, const std::string& text);

}  // namespace tacc::channel
