#include "softpinch/io/number_format.hpp"

#include <charconv>
#include <cmath>

namespace softpinch::io {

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

std::string NumberWriter::operator()(double v) {
  if (!std::isfinite(v)) ++non_finite_;
  return digits_ > 0 ? format_digits(v, digits_) : format_number(v);
}

std::string format_or_empty(double v) { return std::isfinite(v) ? format_number(v) : std::string(); }

}  // namespace softpinch::io
