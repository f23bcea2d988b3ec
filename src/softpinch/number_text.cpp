#include "softpinch/number_text.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

namespace softpinch {

namespace {
const char* non_finite_text(double v) { return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf"); }
}  // namespace

std::string format_number(double v) {
  if (!std::isfinite(v)) return non_finite_text(v);
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string format_digits(double v, int digits) {
  std::string out;
  append_digits(out, v, digits);
  return out;
}

bool append_digits(std::string& out, double v, int digits) {
  if (!std::isfinite(v)) {
    out += non_finite_text(v);
    return false;
  }
  // to_chars with a precision writes what printf's %.*g writes (C++17 [charconv.to.chars]),
  // at half its cost: the trajectory's 47 columns are most of a simulate run's time.
  char buf[40];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits);
  out.append(buf, res.ptr);
  return true;
}

std::string format_fixed(double v, int decimals) {
  if (!std::isfinite(v)) return non_finite_text(v);
  char buf[400];  // up to 1e308 before the point
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  return res.ec == std::errc() ? std::string(buf, res.ptr) : format_digits(v, 17);
}

std::string count_text(double n) {
  return n < 1e7 ? format_fixed(n, 0) : format_digits(n, 3);
}

}  // namespace softpinch
