// Numbers as text: the one formatter behind every CSV and JSON file and every message that
// shows a value, in core so that every layer uses it (io/number_format.hpp adds the writers
// of output files). Non-finite numbers are written nan, inf and -inf everywhere (what CSV
// readers read back; printf alone may write -nan).
#pragma once

#include <string>

namespace softpinch {

// The shortest text that reads back as V (std::to_chars).
std::string format_number(double v);

// V with DIGITS significant digits (printf's %.DIGITSg).
std::string format_digits(double v, int digits);

// format_digits(V, DIGITS) appended to OUT, for writers of many numbers (no temporary).
// Returns whether V is finite.
bool append_digits(std::string& out, double v, int digits);

// V with DECIMALS digits after the point (printf's %.DECIMALSf).
std::string format_fixed(double v, int decimals);

// A count in a message: whole below 1e7 ("1234567"), else 3 significant digits ("2.5e+09").
std::string count_text(double n);

}  // namespace softpinch
