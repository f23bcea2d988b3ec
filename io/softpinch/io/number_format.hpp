// The writers of numbers in output files, on core's one formatter (number_text.hpp), which
// this header also brings into io (io::format_number, ...).
#pragma once

#include <string>

#include "softpinch/number_text.hpp"

namespace softpinch::io {

using softpinch::append_digits;
using softpinch::count_text;
using softpinch::format_digits;
using softpinch::format_number;

// The numbers of one output file: shortest round-trip text (digits = 0) or DIGITS
// significant digits, with the non-finite ones counted so the command can flag them.
class NumberWriter {
 public:
  explicit NumberWriter(int digits = 0) : digits_(digits) {}
  std::string operator()(double v);
  long non_finite() const { return non_finite_; }

 private:
  int digits_;
  long non_finite_ = 0;
};

// A CSV field where a missing or non-finite value is an empty field: shortest text, or "".
std::string format_or_empty(double v);

}  // namespace softpinch::io
