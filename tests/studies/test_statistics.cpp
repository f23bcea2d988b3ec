// Basin-stability proportions: the fraction, its standard error and the Wilson score
// interval against values computed independently in 40-digit arithmetic, and the edges
// (no trials, no successes, all successes), where the interval must stay within [0, 1]
// and still contain S.
#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "softpinch/studies/statistics.hpp"

namespace softpinch::studies {
namespace {

struct WilsonCase {
  long k, n;
  double low, high;
};

// (S + z²/2N ± z √(S(1−S)/N + z²/4N²)) / (1 + z²/N) with z = 1.959963984540054, to 20
// digits from arbitrary-precision arithmetic.
constexpr WilsonCase kWilson[] = {
    {8, 10, 0.49016247153664174005, 0.94331784854562473724},
    {0, 10, 0.0, 0.27753279986288920453},
    {10, 10, 0.72246720013711079547, 1.0},
    {1, 1, 0.20654931437723742736, 1.0},
    {0, 1, 0.0, 0.79345068562276257264},
    {50, 100, 0.40383153036599563821, 0.59616846963400436179},
    {937, 1000, 0.92020507629535391079, 0.95045033678827091152},
    {1, 3, 0.061491944720396241873, 0.79234039919795224705},
};

TEST(Proportion, WilsonIntervalMatchesReferenceValues) {
  for (const WilsonCase& c : kWilson) {
    const Proportion p = proportion(c.k, c.n);
    EXPECT_EQ(p.successes, c.k);
    EXPECT_EQ(p.trials, c.n);
    EXPECT_NEAR(p.wilson_low, c.low, 1e-15) << c.k << "/" << c.n;
    EXPECT_NEAR(p.wilson_high, c.high, 1e-15) << c.k << "/" << c.n;
  }
}

TEST(Proportion, FractionAndStandardError) {
  const Proportion p = proportion(8, 10);
  EXPECT_DOUBLE_EQ(p.fraction, 0.8);
  EXPECT_NEAR(p.standard_error, std::sqrt(0.8 * 0.2 / 10), 1e-16);  // 0.12649110640673517
  const Proportion half = proportion(500, 1000);
  EXPECT_DOUBLE_EQ(half.standard_error, std::sqrt(0.25 / 1000));
  // Symmetric about 1/2: k and N − k mirror each other.
  const Proportion mirror = proportion(2, 10);
  EXPECT_NEAR(mirror.wilson_low, 1 - p.wilson_high, 1e-15);
  EXPECT_NEAR(mirror.wilson_high, 1 - p.wilson_low, 1e-15);
}

TEST(Proportion, NoTrialsGivesTheWholeInterval) {
  const Proportion p = proportion(0, 0);
  EXPECT_EQ(p.fraction, 0.0);
  EXPECT_EQ(p.standard_error, 0.0);
  EXPECT_EQ(p.wilson_low, 0.0);
  EXPECT_EQ(p.wilson_high, 1.0);
}

TEST(Proportion, EdgesStayInsideTheUnitIntervalAndContainS) {
  for (const long n : {1L, 2L, 7L, 100L, 1000000L}) {
    for (const long k : {0L, 1L, n / 2, n - 1, n}) {
      if (k < 0 || k > n) continue;
      const Proportion p = proportion(k, n);
      EXPECT_GE(p.wilson_low, 0.0) << k << "/" << n;
      EXPECT_LE(p.wilson_high, 1.0) << k << "/" << n;
      EXPECT_LE(p.wilson_low, p.fraction) << k << "/" << n;
      EXPECT_GE(p.wilson_high, p.fraction) << k << "/" << n;
      EXPECT_LT(p.wilson_low, p.wilson_high) << k << "/" << n;
    }
    EXPECT_EQ(proportion(0, n).wilson_low, 0.0);
    EXPECT_EQ(proportion(0, n).standard_error, 0.0);
    EXPECT_EQ(proportion(n, n).wilson_high, 1.0);
    EXPECT_EQ(proportion(n, n).fraction, 1.0);
  }
  // With k = 0 the upper bound is z²/(N + z²): not 0, the interval does not collapse.
  EXPECT_NEAR(proportion(0, 10).wilson_high, kZ95 * kZ95 / (10 + kZ95 * kZ95), 1e-16);
}

TEST(Proportion, WiderAtHigherConfidenceAndNarrowerWithMoreTrials) {
  const Proportion p95 = proportion(30, 100);
  const Proportion p99 = proportion(30, 100, 2.5758293035489004);
  EXPECT_LT(p99.wilson_low, p95.wilson_low);
  EXPECT_GT(p99.wilson_high, p95.wilson_high);
  const Proportion more = proportion(300, 1000);
  EXPECT_LT(more.wilson_high - more.wilson_low, p95.wilson_high - p95.wilson_low);
  // z = 0 collapses the interval onto S.
  const Proportion none = proportion(3, 10, 0.0);
  EXPECT_DOUBLE_EQ(none.wilson_low, 0.3);
  EXPECT_DOUBLE_EQ(none.wilson_high, 0.3);
}

TEST(Proportion, RejectsImpossibleCounts) {
  EXPECT_THROW((void)proportion(-1, 10), std::invalid_argument);
  EXPECT_THROW((void)proportion(11, 10), std::invalid_argument);
  EXPECT_THROW((void)proportion(0, -1), std::invalid_argument);
}

}  // namespace
}  // namespace softpinch::studies
