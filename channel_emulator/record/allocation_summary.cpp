#include "channel_emulator/record/allocation_summary.hpp"

#include <sstream>
#include <system_error>

#include "agent/common/json_output.hpp"
#include "channel_emulator/record/run_output.hpp"

namespace tacc::channel {

namespace {

// The path as an ostream prints it: quoted (what tacc_allocate has always said).
std::string quoted(const std::filesystem::path& p) {
  std::ostringstream out;
  out << p;
  return out.str();
}

}  // namespace

Status write_allocation_summary(const std::filesystem::path& dir, const agent::Scenario& scenario,
                                const idl::RunSummary& summary) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error::io_error("cannot create " + quoted(dir) + ": " + ec.message());
  if (!write_text_file(dir / "scenario.json", agent::to_json(agent::to_proto(scenario))) ||
      !write_text_file(dir / "summary.json", to_json_file_text(summary)))
    return Error::io_error("cannot write into " + quoted(dir));
  return {};
}

}  // namespace tacc::channel
