#include "agent/common/cli_flags.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>

namespace tacc {

Result<Flags> Flags::parse(int argc, char** argv, const std::set<std::string>& known,
                           const std::set<std::string>& switches) {
  Flags f;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0)
      return Error::invalid_argument("unexpected argument '" + arg + "'");
    std::string name = arg.substr(2), value;
    const auto eq = name.find('=');
    const bool inline_value = eq != std::string::npos;
    if (inline_value) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const bool is_switch = switches.count(name) || (name == kVersionFlag && !known.count(name));
    if (!known.count(name) && !is_switch) return Error::invalid_argument("unknown flag --" + name);
    if (is_switch) {
      if (inline_value) return Error::invalid_argument("--" + name + " takes no value");
      value = "1";
    } else if (!inline_value) {
      if (i + 1 >= argc) return Error::invalid_argument("--" + name + " needs a value");
      value = argv[++i];
    }
    if (f.values_.count(name)) return Error::invalid_argument("--" + name + " given twice");
    f.values_[name] = value;
  }
  return f;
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

}  // namespace tacc
