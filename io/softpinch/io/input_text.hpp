// What the user typed, read and shown back: the one number grammar of every option and
// --set value, and values quoted in messages (shortened, on one line).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "softpinch/io/number_format.hpp"  // format_number, for the values messages show

namespace softpinch::io {

// A decimal number as written in C++ or TOML: an optional sign, digits with an optional
// point, an optional exponent (`3e5`, `-0.5`, `+1.5e-3`, `.5`). No spaces, no hexadecimal,
// no digit separators. `inf` and `nan` are read too, so the caller can say "not finite".
// Empty on anything else.
std::optional<double> parse_number(std::string_view text);

// A whole number in the same grammar (`25`, `1e6`), within what a 64-bit integer holds.
std::optional<long long> parse_count(std::string_view text);

// TEXT for a message: control characters escaped (the message stays on one line) and,
// past MAX characters, cut with "... (N characters)".
std::string shown(std::string_view text, std::size_t max = 60);

// The candidate nearest to WORD (edit distance, or WORD a prefix of it), for "did you
// mean"; empty when none is near enough to be what was meant.
std::string closest(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace softpinch::io
