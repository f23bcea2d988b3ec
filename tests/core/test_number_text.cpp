// The one number formatter (number_text.hpp): shortest round trip, printf's %.Ng and %.Nf to
// the character on a spread of values, non-finite numbers spelled the same everywhere, and
// counts.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "softpinch/number_text.hpp"

namespace softpinch {
namespace {

std::string printf_text(const char* format, double v) {
  char buf[512];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// Values over many decades, both signs, halfway cases and integers.
std::vector<double> spread() {
  std::vector<double> v = {0.0, -0.0, 1.0, 0.5, 2.5, 1e-300, 123456789.0, 0.1, 1.0 / 3, -2.0 / 3, 9.9999995, 1e22};
  std::uint64_t x = 0x9E3779B97F4A7C15ull;
  for (int i = 0; i < 2000; ++i) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    const double mantissa = static_cast<double>(x >> 11) * 0x1p-53;
    const int exponent = static_cast<int>(x % 61) - 30;
    v.push_back((x & 1 ? -1 : 1) * mantissa * std::pow(10.0, exponent));
  }
  return v;
}

TEST(NumberText, ShortestTextReadsBack) {
  for (double v : spread()) EXPECT_EQ(std::strtod(format_number(v).c_str(), nullptr), v) << format_number(v);
  EXPECT_EQ(format_number(0.1), "0.1");
  EXPECT_EQ(format_number(1e-4), "1e-04");  // the shorter of the two spellings
}

TEST(NumberText, DigitsAndFixedAreWhatPrintfWrites) {
  for (double v : spread()) {
    for (int digits : {1, 2, 3, 6, 10, 17}) {
      const std::string format = "%." + std::to_string(digits) + "g";
      ASSERT_EQ(format_digits(v, digits), printf_text(format.c_str(), v)) << v;
    }
    if (std::abs(v) < 1e15)
      for (int decimals : {0, 2, 6}) {
        const std::string format = "%." + std::to_string(decimals) + "f";
        ASSERT_EQ(format_fixed(v, decimals), printf_text(format.c_str(), v)) << v;
      }
  }
}

TEST(NumberText, NonFiniteNumbersAreSpelledOneWay) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (double v : {nan, -nan}) {
    EXPECT_EQ(format_number(v), "nan");
    EXPECT_EQ(format_digits(v, 6), "nan");
    EXPECT_EQ(format_fixed(v, 2), "nan");
  }
  EXPECT_EQ(format_number(inf), "inf");
  EXPECT_EQ(format_digits(-inf, 3), "-inf");
  std::string out = "x=";
  EXPECT_FALSE(append_digits(out, nan, 4));
  EXPECT_TRUE(append_digits(out, 2.0, 4));
  EXPECT_EQ(out, "x=nan2");
}

TEST(NumberText, CountsAreWholeBelowTenMillion) {
  EXPECT_EQ(count_text(1234567), "1234567");
  EXPECT_EQ(count_text(9999999.4), "9999999");
  EXPECT_EQ(count_text(2.5e9), "2.5e+09");
  EXPECT_EQ(count_text(1e7), "1e+07");
}

}  // namespace
}  // namespace softpinch
