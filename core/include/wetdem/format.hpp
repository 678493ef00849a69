// wetdem/format.hpp — the one way numbers become text in wetdem's outputs.
#pragma once
#include <charconv>
#include <string>

namespace wetdem {

/// Shortest decimal text that parses back to exactly `x` (std::to_chars):
/// tables, state files and messages round-trip bit for bit.
inline std::string shortest(double x) {
  char buf[32];  // the longest shortest form, "-2.2250738585072014e-308", has 24 chars
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

}  // namespace wetdem
