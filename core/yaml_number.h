// Doubles in config files as a person writes them: the shortest text that reads back to the same
// double (3e-4 prints as 3.0e-4, not 0.00029999999999999997), via std::to_chars (C++17, GCC 11+).
#pragma once

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <system_error>

namespace lidarad {

/// The shortest decimal text that parses back to exactly `v`; ".inf", "-.inf" and ".nan" (YAML's
/// spellings) for non-finite values.
inline std::string shortest_double(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  if (r.ec != std::errc()) return std::to_string(v);
  std::string s(buf, r.ptr);
  // YAML 1.1 readers (PyYAML) take a number as a float only with a '.' in the mantissa, so
  // "3e-04" becomes "3.0e-4" and "1" becomes "1.0"
  const auto e = s.find('e');
  std::string mantissa = s.substr(0, e);
  if (mantissa.find('.') == std::string::npos) mantissa += ".0";
  if (e == std::string::npos) return mantissa;
  std::string exponent = s.substr(e + 1);
  std::string sign;
  if (!exponent.empty() && (exponent[0] == '-' || exponent[0] == '+')) {
    if (exponent[0] == '-') sign = "-";
    exponent.erase(0, 1);
  }
  exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
  return mantissa + "e" + sign + exponent;
}

}  // namespace lidarad
