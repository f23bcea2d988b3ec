// The number formatter (io/number_format.hpp): format_digits is printf's %.Ng to the last
// character, for every kind of double, and non-finite numbers have one spelling.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "softpinch/io/number_format.hpp"

namespace {

using softpinch::io::format_digits;
using softpinch::io::format_number;

std::string printf_g(double v, int digits) {
  char buf[64];
  const int n = std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return std::string(buf, static_cast<size_t>(n));
}

TEST(NumberFormat, DigitsAreExactlyPrintfG) {
  std::mt19937_64 rng(7);
  long compared = 0;
  for (int i = 0; i < 200000; ++i) {
    const uint64_t bits = rng();
    double any;
    std::memcpy(&any, &bits, sizeof any);  // every exponent, subnormals included
    const double ordinary = std::ldexp(static_cast<double>(rng() >> 11), -static_cast<int>(rng() % 80));
    const double short_decimal = std::round(ordinary * 1e6) / 1e6;  // ties at the last digit
    for (double v : {any, ordinary, -ordinary, short_decimal}) {
      if (!std::isfinite(v)) continue;
      for (int digits : {6, 9, 12, 17}) {
        ASSERT_EQ(format_digits(v, digits), printf_g(v, digits)) << "digits " << digits;
        ++compared;
      }
    }
  }
  for (double v : {0.0, -0.0, 1.0, 0.5, 1e-5, 1e-4, 123456789012.0, 1234567890123.0, 0.1, 5e-324,
                   std::numeric_limits<double>::max(), std::numeric_limits<double>::min()})
    for (int digits : {9, 12}) EXPECT_EQ(format_digits(v, digits), printf_g(v, digits)) << v;
  EXPECT_GT(compared, 2000000);
}

TEST(NumberFormat, NonFiniteNumbersHaveOneSpelling) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int digits : {0, 12}) {
    const auto f = [digits](double v) { return digits > 0 ? format_digits(v, digits) : format_number(v); };
    EXPECT_EQ(f(inf), "inf");
    EXPECT_EQ(f(-inf), "-inf");
    EXPECT_EQ(f(nan), "nan");
    EXPECT_EQ(f(-nan), "nan");
  }
}

}  // namespace
