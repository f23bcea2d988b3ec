// Numbers as text: the one formatter behind every CSV and JSON file and every message that
// shows a value. Non-finite numbers are written nan, inf and -inf everywhere (what CSV
// readers read back; printf alone may write -nan).
#pragma once

#include <string>

namespace softpinch::io {

// The shortest text that reads back as V (std::to_chars).
std::string format_number(double v);

// V with DIGITS significant digits (printf's %.DIGITSg).
std::string format_digits(double v, int digits);

// format_digits(V, DIGITS) appended to OUT, for writers of many numbers (no temporary).
// Returns whether V is finite.
bool append_digits(std::string& out, double v, int digits);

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
