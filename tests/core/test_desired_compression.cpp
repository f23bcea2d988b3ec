// Desired compressions Δx_di of MODEL.md §11 (Eq. 35): the reference numbers of the
// default scenario, found here by bisection on Eq. 35 as the paper writes it, and the
// residual of Eq. 35 at random parameters.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "softpinch/desired_compression.hpp"

namespace softpinch {
namespace {

// Eq. 35 in its original form, as a function of Δx_d1 alone (k1 Δx_d1² = k2 Δx_d2² fixes
// Δx_d2 = Δx_d1 √(k1/k2)): g(Δx_d1) = k1 Δx_d1² − f_d (1 + (l1 + l2 − Δx_d1 − Δx_d2)/(r1 + r2)).
double eq35(const Parameters& p, double dx1) {
  const double dx2 = dx1 * std::sqrt(p.k1 / p.k2);
  return p.k1 * dx1 * dx1 - p.f_d * (1 + (p.l1 + p.l2 - dx1 - dx2) / (p.r1 + p.r2));
}

// g is increasing on (0, ∞), negative at 0: bisect to the last bit.
double bisect_dx1(const Parameters& p) {
  double a = 0, b = 1;
  EXPECT_LT(eq35(p, a), 0);
  EXPECT_GT(eq35(p, b), 0);
  for (int i = 0; i < 200 && b - a > 0; ++i) {
    const double c = 0.5 * (a + b);
    if (c == a || c == b) break;
    (eq35(p, c) < 0 ? a : b) = c;
  }
  return 0.5 * (a + b);
}

TEST(DesiredCompression, DefaultReferenceNumbers) {
  const Parameters p;
  const double dx1 = bisect_dx1(p);
  const double F = p.k1 * dx1 * dx1;
  // The stated digits (MODEL.md §11 gives 5, the project 8): half a unit of the last digit.
  constexpr double kFDigitTol = 0.5e-7, kDxDigitTol = 0.5e-10;
  EXPECT_NEAR(F, 2.2275108, kFDigitTol);
  EXPECT_NEAR(dx1, 2.7248919e-3, kDxDigitTol);
  const DesiredCompression d = desired_compression(p);
  // The library's closed form against the bisection: both to rounding (~1e-16 relative).
  constexpr double kRelTol = 1e-14;
  EXPECT_NEAR(d.F, F, kRelTol * F);
  EXPECT_NEAR(d.dx1, dx1, kRelTol * dx1);
  EXPECT_NEAR(d.dx2, dx1, kRelTol * dx1) << "k1 = k2: equal compressions";
}

TEST(DesiredCompression, SatisfiesEquation35ForUnequalTips) {
  std::mt19937_64 rng(61);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // |k_i Δx_di² − F(Δx_d1, Δx_d2)| relative to F: the project's bound.
  constexpr double kResidualRelTol = 1e-12;
  for (int n = 0; n < 200; ++n) {
    Parameters p;
    p.k1 = std::pow(10.0, 4 + 2 * u(rng));
    p.k2 = std::pow(10.0, 4 + 2 * u(rng));
    p.f_d = std::pow(10.0, -1 + 2 * u(rng));
    p.r1 = 0.005 + 0.015 * u(rng);
    p.r2 = 0.005 + 0.015 * u(rng);
    p.l1 = 0.005 + 0.02 * u(rng);
    p.l2 = 0.005 + 0.02 * u(rng);
    const DesiredCompression d = desired_compression(p);
    ASSERT_GT(d.dx1, 0);
    ASSERT_GT(d.dx2, 0);
    const double F = p.f_d * (1 + (p.l1 + p.l2 - d.dx1 - d.dx2) / (p.r1 + p.r2));
    EXPECT_LT(std::abs(p.k1 * d.dx1 * d.dx1 - F), kResidualRelTol * F);
    EXPECT_LT(std::abs(p.k2 * d.dx2 * d.dx2 - F), kResidualRelTol * F);
    EXPECT_LT(std::abs(d.F - F), kResidualRelTol * F);
    EXPECT_LT(std::abs(eq35(p, d.dx1)), kResidualRelTol * F);
  }
}

}  // namespace
}  // namespace softpinch
