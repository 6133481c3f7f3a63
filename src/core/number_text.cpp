#include "anpc/core/number_text.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace anpc {

std::string number_text(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char text[32];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(text, sizeof text, "%.*g", precision, v);
    if (std::strtod(text, nullptr) == v) break;
  }
  std::string s(text);
  const auto e = s.find('e');
  if (e == std::string::npos) return s;
  const bool negative = s[e + 1] == '-';
  // %g writes a number as short as 10 with an exponent when one digit is exact; up to six
  // characters, a whole number reads better written out.
  char whole[32];
  const int whole_size = std::snprintf(whole, sizeof whole, "%.0f", v);
  if (!negative && whole_size <= 6 && std::strtod(whole, nullptr) == v) return whole;
  const auto digits = s.find_first_not_of('0', e + 2);
  return s.substr(0, e) + (negative ? "e-" : "e") + s.substr(digits);
}

}  // namespace anpc
