// Deterministic hostile variants of a valid input, for the in-process reader tests (the libFuzzer
// targets next to this file search further, unseeded). Binary mutations: bit flips, truncations,
// bytes set to 0x00 / 0xFF, a chunk duplicated, random bytes inserted, a varint made huge. Text
// mutations (JSON) add: a number replaced by a huge, negative, fractional or non-number value,
// a value replaced by another type, a key renamed or given twice.
#pragma once

#include <sys/resource.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace tacc::testing {

inline std::string mutate_bytes(const std::string& in, std::mt19937_64& rng) {
  std::string s = in;
  if (s.empty()) return s;
  auto pick = [&](size_t n) { return static_cast<size_t>(rng() % n); };
  switch (rng() % 7) {
    case 0:  // one bit
      s[pick(s.size())] ^= static_cast<char>(1u << (rng() % 8));
      break;
    case 1:  // truncation
      s.resize(pick(s.size()));
      break;
    case 2:  // a run of 0xFF (huge varints, NaN doubles)
      for (size_t i = pick(s.size()), k = 0; i < s.size() && k < 1 + rng() % 9; ++i, ++k)
        s[i] = '\xff';
      break;
    case 3:  // a run of zeros
      for (size_t i = pick(s.size()), k = 0; i < s.size() && k < 1 + rng() % 9; ++i, ++k)
        s[i] = '\0';
      break;
    case 4: {  // a chunk repeated (repeated fields, duplicated messages)
      const size_t at = pick(s.size()), len = 1 + pick(std::min<size_t>(64, s.size() - at));
      s.insert(at, s.substr(at, len));
      break;
    }
    case 5: {  // random bytes inserted
      std::string junk(1 + rng() % 16, '\0');
      for (char& c : junk) c = static_cast<char>(rng());
      s.insert(pick(s.size() + 1), junk);
      break;
    }
    default:  // several bit flips
      for (int k = 0; k < 8; ++k) s[pick(s.size())] ^= static_cast<char>(1u << (rng() % 8));
      break;
  }
  return s;
}

inline std::string mutate_json(const std::string& in, std::mt19937_64& rng) {
  static const char* const kValues[] = {"1e308",
                                        "-1e308",
                                        "1e999",
                                        "-1",
                                        "4294967295",
                                        "4294967296",
                                        "18446744073709551616",
                                        "0.5",
                                        "0",
                                        "-0",
                                        "NaN",
                                        "\"Infinity\"",
                                        "\"x\"",
                                        "null",
                                        "true",
                                        "[]",
                                        "{}",
                                        "[1,2]",
                                        "{\"a\":1}",
                                        "\"\"",
                                        "9999999999999999999999999"};
  std::string s = in;
  auto pick = [&](size_t n) { return static_cast<size_t>(rng() % n); };
  switch (rng() % 4) {
    case 0: {  // a value (what follows a ':') replaced
      std::vector<size_t> colons;
      for (size_t i = 0; i < s.size(); ++i)
        if (s[i] == ':') colons.push_back(i);
      if (colons.empty()) break;
      const size_t at = colons[pick(colons.size())] + 1;
      size_t end = at;
      int depth = 0;
      bool str = false;
      while (end < s.size()) {
        const char c = s[end];
        if (str) {
          if (c == '\\')
            ++end;
          else if (c == '"')
            str = false;
        } else if (c == '"') {
          str = true;
        } else if (c == '{' || c == '[') {
          ++depth;
        } else if (c == '}' || c == ']') {
          if (depth == 0) break;
          --depth;
        } else if (c == ',' && depth == 0) {
          break;
        }
        ++end;
      }
      s.replace(at, end - at, std::string(" ") + kValues[pick(std::size(kValues))]);
      break;
    }
    case 1: {  // a member given twice
      const size_t at = s.find('"', pick(s.size()));
      if (at == std::string::npos) break;
      const size_t close = s.find('"', at + 1);
      const size_t colon = close == std::string::npos ? close : s.find(':', close);
      if (colon == std::string::npos || colon != close + 1) break;
      const std::string key = s.substr(at, close - at + 1);
      s.insert(at, key + ": 1, ");
      break;
    }
    case 2: {  // a key renamed
      const size_t at = s.find('"', pick(s.size()));
      if (at != std::string::npos && at + 1 < s.size())
        s[at + 1] = static_cast<char>('a' + rng() % 26);
      break;
    }
    default: s = mutate_bytes(s, rng); break;
  }
  return s;
}

// Peak resident memory of this process so far, MiB.
inline long peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024;
}

}  // namespace tacc::testing
