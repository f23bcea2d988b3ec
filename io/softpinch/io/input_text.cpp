#include "softpinch/io/input_text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace softpinch::io {

std::optional<double> parse_number(std::string_view text) {
  // from_chars reads no leading '+'; TOML and habit write one.
  if (text.size() > 1 && text[0] == '+' && text[1] != '-' && text[1] != '+') text.remove_prefix(1);
  if (text.empty()) return std::nullopt;
  double v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v, std::chars_format::general);
  // Out of range (1e400) is ERANGE: not a number a double can hold.
  if (ec != std::errc() || ptr != end) return std::nullopt;
  return v;
}

std::optional<long long> parse_count(std::string_view text) {
  const std::optional<double> v = parse_number(text);
  if (!v || !std::isfinite(*v) || *v != std::floor(*v) || std::abs(*v) > 9.0e18) return std::nullopt;
  return static_cast<long long>(*v);
}

std::string shown(std::string_view text, std::size_t max) {
  std::string out;
  std::size_t kept = 0;
  for (char c : text) {
    if (kept == max) break;
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\x%02x", u);
      out += c == '\n' ? "\\n" : c == '\t' ? "\\t" : esc;
    } else {
      out += c;
    }
    ++kept;
  }
  if (text.size() > max) {
    // Not half a UTF-8 character: drop a cut sequence's bytes.
    while (!out.empty() && (static_cast<unsigned char>(out.back()) & 0xC0) == 0x80) out.pop_back();
    if (!out.empty() && static_cast<unsigned char>(out.back()) >= 0xC0) out.pop_back();
    out += "... (" + std::to_string(text.size()) + " characters)";
  }
  return out;
}

namespace {
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}
}  // namespace

std::string closest(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = 0;
  for (const std::string& c : candidates) {
    const std::size_t d = word.size() >= 3 && c.starts_with(word) ? 1 : edit_distance(word, c);
    if (best.empty() || d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  // A third of the word may be wrong, at least one letter and at most three.
  const std::size_t allowed = std::clamp<std::size_t>(word.size() / 3, 1, 3);
  return best_distance <= allowed ? best : std::string();
}

}  // namespace softpinch::io
