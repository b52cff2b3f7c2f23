#include "channel_emulator/record/run_output.hpp"

#include "agent/common/json_output.hpp"
#include "channel_emulator/record/record_check.hpp"
#include "channel_emulator/record/record_format.hpp"

namespace tacc::channel {

namespace fs = std::filesystem;

Status write_text_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) return Error::io_error(path.string() + ": cannot write");
  return {};
}

RunOutput::RunOutput(fs::path dir, const agent::Scenario& scenario, const idl::RecordHeader& header)
    : dir_(std::move(dir)), accumulator_(scenario, header) {}

Result<std::unique_ptr<RunOutput>> RunOutput::open(const fs::path& dir,
                                                   const agent::Scenario& scenario,
                                                   const idl::RecordHeader& header,
                                                   FrameObserver* observer) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Error::io_error(dir.string() + ": cannot create: " + ec.message());
  if (auto st = write_text_file(dir / "scenario.json", to_json_file_text(header.scenario())); !st)
    return st.error();
  std::unique_ptr<RunOutput> out(new RunOutput(dir, scenario, header));
  constexpr size_t kBuffer = 1 << 20;
  out->record_buffer_ = std::make_unique<char[]>(kBuffer);
  out->csv_buffer_ = std::make_unique<char[]>(kBuffer);
  out->record_.rdbuf()->pubsetbuf(out->record_buffer_.get(), kBuffer);
  out->csv_.rdbuf()->pubsetbuf(out->csv_buffer_.get(), kBuffer);
  out->record_.open(dir / "record.pb", std::ios::binary | std::ios::trunc);
  out->csv_.open(dir / "frames.csv", std::ios::binary | std::ios::trunc);
  if (!out->record_ || !out->csv_)
    return Error::io_error(dir.string() + ": cannot open record.pb or frames.csv");
  idl::RecordHeader sealed = header;
  sealed.set_format(kRecordFormat);
  sealed.clear_checksum();
  if (!write_sealed(out->record_, sealed, kHeaderChecksumField))
    return Error::io_error((dir / "record.pb").string() + ": cannot write header");
  out->csv_ << RunAccumulator::csv_header();
  out->frames_ = std::make_unique<SealedWriter>(out->record_);
  out->observer_ = observer;
  if (observer) observer->on_header(sealed);
  return out;
}

Status RunOutput::write_frame(const idl::FrameRecord& frame) {
  if (!frames_->add(frame, kFrameChecksumField))
    return Error::io_error((dir_ / "record.pb").string() + ": write failed");
  const std::string row = accumulator_.add(frame);
  csv_ << row;
  if (observer_) observer_->on_frame(frame, row);
  if (!csv_) return Error::io_error((dir_ / "frames.csv").string() + ": write failed");
  return {};
}

Result<idl::RunSummary> RunOutput::finish(const idl::RunSummary& extra) {
  if (observer_) observer_->on_end();
  const bool written = frames_->finish();
  record_.flush();
  if (!written || !record_)
    return Error::io_error((dir_ / "record.pb").string() + ": write failed");
  csv_.flush();
  idl::RunSummary s = accumulator_.summary();
  s.set_wall_time_s(extra.wall_time_s());
  s.mutable_realtime()->set_scale(extra.realtime().scale());
  s.mutable_realtime()->set_wall_time_s(extra.realtime().wall_time_s());
  s.set_startup_s(extra.startup_s());
  if (extra.has_startup()) *s.mutable_startup() = extra.startup();
  if (extra.has_frame_protocol()) *s.mutable_frame_protocol() = extra.frame_protocol();
  if (auto st = write_text_file(dir_ / "summary.json", to_json_file_text(s)); !st)
    return st.error();
  return s;
}

Result<CheckedRecord> CheckedRecord::open(RecordReader& reader) {
  const idl::RecordHeader& header = reader.header();
  const std::string& name = reader.name();
  auto scenario = agent::resolve_scenario(header.scenario(), header.seed());
  if (!scenario)
    return Error::corruption(name + ": header scenario invalid: " + scenario.error().message);
  if (auto st = check_header(header, *scenario); !st) return st.error().with_context(name);
  CheckedRecord r(reader);
  r.scenario_ = std::move(*scenario);
  return r;
}

Result<bool> CheckedRecord::next(idl::FrameRecord* f) {
  auto got = reader_->next(f);
  if (!got || !*got) return got;
  const std::string& name = reader_->name();
  if (f->frame() != expected_)
    return Error::corruption(name + ": frame " + std::to_string(f->frame()) + " where " +
                             std::to_string(expected_) + " was expected");
  if (auto st = check_frame(*f, scenario_, reader_->header()); !st)
    return st.error().with_context(name);
  ++expected_;
  return true;
}

Result<Replayed> replay(RecordReader& reader, FrameObserver* observer) {
  auto record = CheckedRecord::open(reader);
  if (!record) return record.error();
  RunAccumulator acc(record->scenario(), reader.header());
  if (observer) observer->on_header(reader.header());
  Replayed out;
  out.csv = RunAccumulator::csv_header();
  idl::FrameRecord f;
  while (true) {
    auto got = record->next(&f);
    if (!got) return got.error();
    if (!*got) break;
    const std::string row = acc.add(f);
    out.csv += row;
    if (observer) observer->on_frame(f, row);
  }
  if (observer) observer->on_end();
  out.summary = acc.summary();
  return out;
}

Result<idl::RunSummary> replay_record(const fs::path& record, const fs::path& out_dir,
                                      FrameObserver* observer) {
  auto reader = RecordReader::open(record);
  if (!reader) return reader.error();
  auto replayed = replay(**reader, observer);
  if (!replayed) return replayed.error();
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return Error::io_error(out_dir.string() + ": cannot create: " + ec.message());
  if (auto st = write_text_file(out_dir / "frames.csv", replayed->csv); !st) return st.error();
  if (auto st = write_text_file(out_dir / "summary.json", to_json_file_text(replayed->summary));
      !st)
    return st.error();
  return replayed->summary;
}

}  // namespace tacc::channel
