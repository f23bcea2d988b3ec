#include "softpinch/io/number_format.hpp"

#include <cmath>

namespace softpinch::io {

std::string NumberWriter::operator()(double v) {
  if (!std::isfinite(v)) ++non_finite_;
  return digits_ > 0 ? format_digits(v, digits_) : format_number(v);
}

std::string format_or_empty(double v) { return std::isfinite(v) ? format_number(v) : std::string(); }

}  // namespace softpinch::io
