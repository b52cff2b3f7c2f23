#include "trainer/training/run_files.hpp"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>

namespace tacc::trainer {
namespace {

namespace fs = std::filesystem;

constexpr const char* kRunFiles[] = {"training.csv",       "checkpoint.pb", "checkpoint.pb.tmp",
                                     "policy.pb",          "policy.pb.tmp", "best_policy.pb",
                                     "best_policy.pb.tmp", "selection.csv", "selection.csv.tmp",
                                     "training.csv.tmp",   "logs",
                                     "swarms.csv",         "swarms.csv.tmp",
                                     "selection_thresholds.csv", "selection_thresholds.csv.tmp",
                                     "selection_reference.csv", "candidates",
                                     "restarts.csv",       "restarts.csv.tmp"};

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

std::optional<int> restart_folder_index(const std::string& name) {
  if (name.rfind("restart_", 0) != 0) return std::nullopt;
  const std::string digits = name.substr(8);
  if (digits.empty() || digits.size() > 2 || digits[0] == '0' ||
      digits.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  return std::stoi(digits);
}

std::vector<std::string> run_files_in(const fs::path& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const char* name : kRunFiles)
    if (fs::exists(dir / name, ec)) found.push_back(name);
  // --restarts' folders, restart_1 ... (trainer/training/restarts.hpp), in name order.
  std::vector<std::string> restarts;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (restart_folder_index(name)) restarts.push_back(name);
  }
  std::sort(restarts.begin(), restarts.end());
  found.insert(found.end(), restarts.begin(), restarts.end());
  return found;
}

Status claim_run_folder(const fs::path& dir, bool force) {
  const auto found = run_files_in(dir);
  if (found.empty()) return {};
  if (!force)
    return Error::invalid_argument(dir.string() + " holds a run (" + joined(found) +
                                   "): --resume continues it, --force replaces it");
  for (const auto& name : found) {
    std::error_code ec;
    fs::remove_all(dir / name, ec);
    if (ec) return Error::io_error((dir / name).string() + ": cannot remove: " + ec.message());
  }
  return {};
}

Result<std::vector<int>> cut_rows_after(const fs::path& path, int iteration, bool repeated) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error::not_found(path.string() + ": missing or unreadable");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  std::string kept;
  std::vector<int> rows;
  bool header = false;
  size_t at = 0;
  for (size_t line_no = 1; at < text.size(); ++line_no) {
    const size_t end = text.find('\n', at);
    if (end == std::string::npos) break;  // a row cut short by a crash
    const std::string_view line(text.data() + at, end - at);
    at = end + 1;
    if (line.empty() || line.front() == '#' || !header) {
      header = header || (!line.empty() && line.front() != '#');
      kept.append(line).push_back('\n');
      continue;
    }
    int it = 0;
    const auto comma = line.find(',');
    const auto first = line.substr(0, comma);
    const auto [end_of_number, ec] = std::from_chars(first.data(), first.data() + first.size(), it);
    if (ec != std::errc() || end_of_number != first.data() + first.size() || it < 1)
      return Error::corruption(path.string() + ": line " + std::to_string(line_no) +
                               " does not start with an iteration");
    if (repeated && !rows.empty() && it == rows.back()) {
      kept.append(line).push_back('\n');
      continue;
    }
    if (!rows.empty() && it <= rows.back())
      return Error::corruption(path.string() + ": line " + std::to_string(line_no) +
                               ": iteration " + std::to_string(it) + " after " +
                               std::to_string(rows.back()));
    if (it > iteration) break;  // and every row after it
    rows.push_back(it);
    kept.append(line).push_back('\n');
  }
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << kept;
    if (!out) return Error::io_error(tmp.string() + ": cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return Error::io_error(path.string() + ": cannot replace: " + ec.message());
  return rows;
}

}  // namespace tacc::trainer
