#include "channel_emulator/record/run_output.hpp"

#include <google/protobuf/io/zero_copy_stream_impl.h>
#include <google/protobuf/util/delimited_message_util.h>

#include "agent/common/json_output.hpp"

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
                                                   const idl::RecordHeader& header) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Error::io_error(dir.string() + ": cannot create: " + ec.message());
  if (auto st = write_text_file(dir / "scenario.json", to_json_file_text(header.scenario())); !st)
    return st.error();
  std::unique_ptr<RunOutput> out(new RunOutput(dir, scenario, header));
  out->record_.open(dir / "record.pb", std::ios::binary | std::ios::trunc);
  out->csv_.open(dir / "frames.csv", std::ios::binary | std::ios::trunc);
  if (!out->record_ || !out->csv_)
    return Error::io_error(dir.string() + ": cannot open record.pb or frames.csv");
  if (!google::protobuf::util::SerializeDelimitedToOstream(header, &out->record_))
    return Error::io_error((dir / "record.pb").string() + ": cannot write header");
  out->csv_ << RunAccumulator::csv_header();
  return out;
}

Status RunOutput::write_frame(const idl::FrameRecord& frame) {
  if (!google::protobuf::util::SerializeDelimitedToOstream(frame, &record_))
    return Error::io_error((dir_ / "record.pb").string() + ": write failed");
  csv_ << accumulator_.add(frame);
  if (!csv_) return Error::io_error((dir_ / "frames.csv").string() + ": write failed");
  return {};
}

Result<idl::RunSummary> RunOutput::finish(const idl::RunSummary& extra) {
  record_.flush();
  csv_.flush();
  idl::RunSummary s = accumulator_.summary();
  s.set_wall_time_s(extra.wall_time_s());
  s.mutable_realtime()->set_scale(extra.realtime().scale());
  s.mutable_realtime()->set_wall_time_s(extra.realtime().wall_time_s());
  s.set_startup_s(extra.startup_s());
  if (extra.has_startup()) *s.mutable_startup() = extra.startup();
  if (auto st = write_text_file(dir_ / "summary.json", to_json_file_text(s)); !st)
    return st.error();
  return s;
}

Result<idl::RunSummary> replay_record(const fs::path& record, const fs::path& out_dir) {
  std::ifstream in(record, std::ios::binary);
  if (!in) return Error::not_found(record.string() + ": cannot open");
  google::protobuf::io::IstreamInputStream raw(&in);
  idl::RecordHeader header;
  bool clean_eof = false;
  if (!google::protobuf::util::ParseDelimitedFromZeroCopyStream(&header, &raw, &clean_eof) ||
      header.format() != "tacc-record-1")
    return Error::corruption(record.string() + ": not a tacc record (bad or missing header)");
  auto scenario = agent::resolve_scenario(header.scenario(), header.seed());
  if (!scenario)
    return Error::corruption(record.string() +
                             ": header scenario invalid: " + scenario.error().message);
  RunAccumulator acc(*scenario, header);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return Error::io_error(out_dir.string() + ": cannot create: " + ec.message());
  std::string csv = RunAccumulator::csv_header();
  uint32_t expected = 1;
  while (true) {
    idl::FrameRecord f;
    if (!google::protobuf::util::ParseDelimitedFromZeroCopyStream(&f, &raw, &clean_eof)) {
      if (clean_eof) break;
      return Error::corruption(record.string() + ": corrupt frame record after frame " +
                               std::to_string(expected - 1));
    }
    if (f.frame() != expected)
      return Error::corruption(record.string() + ": frame " + std::to_string(f.frame()) +
                               " where " + std::to_string(expected) + " was expected");
    ++expected;
    csv += acc.add(f);
  }
  if (auto st = write_text_file(out_dir / "frames.csv", csv); !st) return st.error();
  idl::RunSummary s = acc.summary();
  if (auto st = write_text_file(out_dir / "summary.json", to_json_file_text(s)); !st)
    return st.error();
  return s;
}

}  // namespace tacc::channel
