#include "agent/common/cli_flags.hpp"

#include <CLI/CLI.hpp>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>

namespace tacc {

namespace {

constexpr size_t kUsageColumns = 100;
constexpr size_t kFlagColumn = 34;                 // where --help's descriptions start
constexpr const char* kUsageIndent = "         ";  // under the program name after "usage: "

std::string usage_item(const FlagSpec& f) {
  std::string item = "--" + f.name;
  if (!f.value.empty()) item += " " + f.value;
  return f.required ? item : "[" + item + "]";
}

// The usage line first, then what the tool does, the flags and the footer.
class ToolFormatter : public CLI::Formatter {
 public:
  explicit ToolFormatter(const ToolFlags* tool) : tool_(tool) {}
  std::string make_help(const CLI::App* app, std::string, CLI::AppFormatMode mode) const override {
    std::ostringstream out;
    out << tool_->usage();
    if (!tool_->about.empty()) out << "\n" << tool_->about << "\n";
    out << make_groups(app, mode);
    if (!tool_->footer.empty()) out << "\n" << tool_->footer << "\n";
    return out.str();
  }

 private:
  const ToolFlags* tool_;
};

// `text` with its words wrapped into lines of at most `width` characters (a longer word alone).
std::string wrap(const std::string& text, size_t width) {
  std::istringstream words(text);
  std::string out, line;
  for (std::string word; words >> word;) {
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      out += line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  return out + line;
}

std::string option_help(const FlagSpec& f) {
  std::string help = f.help;
  if (f.required) help += " (required)";
  if (!f.default_text.empty()) help += " (default: " + f.default_text + ")";
  return wrap(help, kUsageColumns - kFlagColumn);
}

// The CLI11 application of a tool: every flag an option (a value) or a flag (a switch), values
// collected as strings (checked by the tool), unknown arguments left for parse() to name.
std::unique_ptr<CLI::App> make_app(const ToolFlags& tool) {
  auto app = std::make_unique<CLI::App>(tool.about, tool.program);
  app->set_help_flag();  // -h/--help is ours: it must not stop the parse before its checks
  app->allow_extras();
  app->formatter(std::make_shared<ToolFormatter>(&tool));
  app->get_formatter()->column_width(kFlagColumn);
  for (const FlagSpec& f : tool.flags) {
    if (f.value.empty())
      app->add_flag("--" + f.name)->description(option_help(f));
    else
      app->add_option("--" + f.name)
          ->description(option_help(f))
          ->type_name(f.value)
          ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  }
  if (!tool.find(Flags::kHelpFlag))
    app->add_flag("-h,--help")
        ->description("print this help (the flags and their defaults) and exit");
  if (!tool.find(Flags::kVersionFlag))
    app->add_flag("--version")->description("print the tool's version and exit");
  return app;
}

}  // namespace

std::string ToolFlags::usage() const {
  std::vector<std::string> items;
  for (const FlagSpec& f : flags)
    if (f.required) items.push_back(usage_item(f));
  for (const FlagSpec& f : flags)
    if (!f.required) items.push_back(usage_item(f));
  if (!find(Flags::kHelpFlag)) items.push_back("[-h|--help]");
  if (!find(Flags::kVersionFlag)) items.push_back("[--version]");
  const size_t indent = std::char_traits<char>::length(kUsageIndent);
  std::string out = "usage: " + program;
  size_t column = out.size();
  for (const std::string& item : items) {
    if (column > indent && column + 1 + item.size() > kUsageColumns) {
      out += std::string("\n") + kUsageIndent + item;  // the next line, under the program
      column = indent + item.size();
    } else {
      out += " " + item;
      column += 1 + item.size();
    }
  }
  return out + "\n";
}

std::string ToolFlags::help() const { return make_app(*this)->help(); }

std::vector<std::string> ToolFlags::names() const {
  std::vector<std::string> out;
  for (const FlagSpec& f : flags) out.push_back(f.name);
  if (!find(Flags::kHelpFlag)) out.push_back(Flags::kHelpFlag);
  if (!find(Flags::kVersionFlag)) out.push_back(Flags::kVersionFlag);
  return out;
}

const FlagSpec* ToolFlags::find(const std::string& name) const {
  for (const FlagSpec& f : flags)
    if (f.name == name) return &f;
  return nullptr;
}

Error usage_error(const ToolFlags& tool, const std::string& what) {
  std::string usage = tool.usage();
  usage.pop_back();  // the program ends the message's line
  return Error::invalid_argument(what + "\n" + usage);
}

Result<Flags> Flags::parse(int argc, char** argv, const ToolFlags& tool) {
  auto app = make_app(tool);
  try {
    // CLI11's parse(vector) takes the arguments last first, without the program.
    std::vector<std::string> args;
    for (int i = argc - 1; i >= 1; --i) args.emplace_back(argv[i]);
    app->parse(args);
  } catch (const CLI::ArgumentMismatch& e) {
    // "--out: 1 required DIR missing": the only mismatch our options can have (they take all).
    const std::string what = e.what();
    return Error::invalid_argument(what.substr(0, what.find(':')) + " needs a value");
  } catch (const CLI::ParseError& e) {
    return Error::invalid_argument(e.what());
  }
  if (const auto extras = app->remaining(); !extras.empty()) {
    const std::string& first = extras.front();
    if (first.size() > 1 && first[0] == '-' && !std::isdigit(static_cast<unsigned char>(first[1])))
      return Error::invalid_argument("unknown flag " + first.substr(0, first.find('=')));
    return Error::invalid_argument("unexpected argument '" + first + "'");
  }
  Flags f;
  for (const CLI::Option* opt : app->get_options()) {
    if (opt->count() == 0) continue;
    const std::string flag = opt->get_lnames().front();
    const auto& results = opt->results();
    if (results.size() > 1) return Error::invalid_argument("--" + flag + " given twice");
    const FlagSpec* spec = tool.find(flag);
    const bool is_switch = !spec || spec->value.empty();  // help and version are switches
    if (is_switch && results.front() != "true")           // a switch given "=value"
      return Error::invalid_argument("--" + flag + " takes no value");
    f.values_[flag] = is_switch ? "1" : results.front();
  }
  return f;
}

Result<Flags> Flags::parse(int argc, char** argv, const std::set<std::string>& known,
                           const std::set<std::string>& switches) {
  ToolFlags tool;
  tool.program = argc > 0 ? std::filesystem::path(argv[0]).filename().string() : "tool";
  for (const std::string& name : known) tool.flags.push_back(flag_value(name, "VALUE", ""));
  for (const std::string& name : switches) tool.flags.push_back(flag_switch(name, ""));
  auto flags = parse(argc, argv, tool);
  if (flags && flags->help_requested()) {
    std::fputs(tool.help().c_str(), stdout);
    std::exit(0);
  }
  return flags;
}

std::optional<std::string> Flags::get(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string Flags::get_or(const std::string& name, const std::string& fallback) const {
  return get(name).value_or(fallback);
}

Result<int64_t> Flags::get_int(const std::string& name, int64_t fallback, int64_t min,
                               int64_t max) const {
  auto v = get(name);
  if (!v) return fallback;
  int64_t out = 0;
  auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
  if (ec != std::errc() || p != v->data() + v->size())
    return Error::invalid_argument("--" + name + ": not an integer: '" + *v + "'");
  if (out < min || out > max)
    return Error::invalid_argument("--" + name + ": must be in [" + std::to_string(min) + ", " +
                                   std::to_string(max) + "], got " + *v);
  return out;
}

Result<uint64_t> Flags::get_uint64(const std::string& name, uint64_t fallback) const {
  auto v = get(name);
  if (!v) return fallback;
  uint64_t out = 0;
  auto [p, ec] = std::from_chars(v->data(), v->data() + v->size(), out);
  if (ec != std::errc() || p != v->data() + v->size())
    return Error::invalid_argument("--" + name + ": not a non-negative integer: '" + *v + "'");
  return out;
}

Result<double> Flags::get_double(const std::string& name, double fallback, double min,
                                 double max) const {
  auto v = get(name);
  if (!v) return fallback;
  char* end = nullptr;
  const double out = std::strtod(v->c_str(), &end);
  if (v->empty() || end != v->c_str() + v->size() || !std::isfinite(out))
    return Error::invalid_argument("--" + name + ": not a number: '" + *v + "'");
  if (out < min || out > max)
    return Error::invalid_argument("--" + name + ": must be in [" + std::to_string(min) + ", " +
                                   std::to_string(max) + "], got " + *v);
  return out;
}

Result<std::pair<uint64_t, uint64_t>> Flags::get_seed_range(const std::string& name,
                                                            const std::string& fallback,
                                                            uint64_t max_count) const {
  const std::string text = get_or(name, fallback);
  const auto bad = [&] {
    return Error::invalid_argument("--" + name + ": must be A-B with A <= B (at most " +
                                   std::to_string(max_count) + " seeds), got '" + text + "'");
  };
  const auto dash = text.find('-');
  if (dash == std::string::npos || dash == 0 || dash + 1 == text.size()) return bad();
  for (size_t i = 0; i < text.size(); ++i)
    if (i != dash && !std::isdigit(static_cast<unsigned char>(text[i]))) return bad();
  try {
    const uint64_t a = std::stoull(text.substr(0, dash));
    const uint64_t b = std::stoull(text.substr(dash + 1));
    if (b < a || b - a >= max_count) return bad();
    return std::pair<uint64_t, uint64_t>{a, b};
  } catch (...) {
    return bad();
  }
}

std::vector<std::string> split_list(const std::string& text, char separator) {
  std::vector<std::string> items;
  if (text.empty()) return items;
  for (size_t from = 0;;) {
    const size_t at = text.find(separator, from);
    items.push_back(text.substr(from, at == std::string::npos ? std::string::npos : at - from));
    if (at == std::string::npos) return items;
    from = at + 1;
  }
}

}  // namespace tacc
