// The one bracketed root finder (bracketed_root.hpp): Brent's method on functions with known
// roots, its tolerance, its statuses, and root_past's side of the crossing.
#include <cmath>
#include <numbers>
#include <optional>

#include <gtest/gtest.h>

#include "softpinch/bracketed_root.hpp"

namespace softpinch {
namespace {

template <class F>
BrentOutcome<RootSample> solve(F f, double a, double b, RootTolerance tol, int max_evaluations = 100) {
  return brent_root(RootSample{a, f(a)}, RootSample{b, f(b)}, tol, max_evaluations,
                    [&](double s) { return std::optional<RootSample>({s, f(s)}); });
}

TEST(BrentRoot, FindsKnownRootsToTheAbsoluteTolerance) {
  const auto cubic = [](double x) { return (x - 1.0 / 3) * (x * x + 1); };
  const auto cosine = [](double x) { return std::cos(x); };
  for (double tol : {1e-4, 1e-8, 1e-12}) {
    const BrentOutcome<RootSample> r1 = solve(cubic, -2, 5, {tol, 0});
    ASSERT_TRUE(r1.converged());
    EXPECT_LE(std::abs(r1.best.s - 1.0 / 3), tol + 1e-15);
    EXPECT_LT(r1.best.g * r1.other.g, 1e-300);  // the last bracket still brackets
    const BrentOutcome<RootSample> r2 = solve(cosine, 0, 3, {tol, 0});
    ASSERT_TRUE(r2.converged());
    EXPECT_LE(std::abs(r2.best.s - std::numbers::pi / 2), tol + 1e-15);
  }
}

// Superlinear on a smooth simple root: far fewer evaluations than bisection's ~40.
TEST(BrentRoot, ConvergesSuperlinearly) {
  const BrentOutcome<RootSample> r = solve([](double x) { return std::exp(x) - 2; }, 0, 4, {1e-12, 0});
  ASSERT_TRUE(r.converged());
  EXPECT_NEAR(r.best.s, std::log(2.0), 1e-12);
  EXPECT_LE(r.evaluations, 12);
}

TEST(BrentRoot, RelativeToleranceScalesWithTheRoot) {
  const double root = 3.7e6;
  const BrentOutcome<RootSample> r = solve([&](double x) { return x - root + 1e-3 * (x - root) * (x - root) / root; },
                                           1e6, 1e7, {0, 1e-9});
  ASSERT_TRUE(r.converged());
  EXPECT_LE(std::abs(r.best.s - root), 1e-9 * root);
}

// A discontinuous sign change: still inside the bracket, and the bracket shrinks to the jump.
TEST(BrentRoot, BracketsAJump) {
  const BrentOutcome<RootSample> r = solve([](double x) { return x < 0.3 ? 1.0 : -1.0; }, 0, 1, {1e-10, 0});
  ASSERT_TRUE(r.converged());
  EXPECT_NEAR(r.best.s, 0.3, 1e-10);
  EXPECT_NEAR(r.other.s, 0.3, 1e-10);
}

TEST(BrentRoot, ReportsRunningOutOfEvaluations) {
  const BrentOutcome<RootSample> r = solve([](double x) { return x < 0.3 ? 1.0 : -1.0; }, 0, 1, {1e-14, 0}, 5);
  EXPECT_EQ(r.status, RootStatus::out_of_evaluations);
  EXPECT_EQ(r.evaluations, 5);
  EXPECT_LE(std::min(r.best.s, r.other.s), 0.3);
  EXPECT_GE(std::max(r.best.s, r.other.s), 0.3);
}

// A failed evaluation returns the best sample before it and the bracket it had.
TEST(BrentRoot, ReportsAFailedEvaluationWithTheLastBracket) {
  int calls = 0;
  const auto f = [](double x) { return x * x * x - 0.2; };
  const BrentOutcome<RootSample> r =
      brent_root(RootSample{0, f(0)}, RootSample{1, f(1)}, RootTolerance{1e-12, 0}, 50,
                 [&](double s) -> std::optional<RootSample> {
                   if (++calls == 2) return std::nullopt;
                   return RootSample{s, f(s)};
                 });
  EXPECT_EQ(r.status, RootStatus::evaluation_failed);
  EXPECT_EQ(r.evaluations, 2);
  EXPECT_LT(r.best.g * r.other.g, 0);
}

TEST(BrentRoot, AnExactZeroEndsAtOnce) {
  const BrentOutcome<RootSample> r = solve([](double x) { return 0.5 - x; }, 0, 1, {1e-12, 0});
  ASSERT_TRUE(r.converged());
  EXPECT_EQ(r.best.s, 0.5);  // the first secant lands on it
  EXPECT_EQ(r.best.g, 0);
  EXPECT_EQ(r.evaluations, 1);
}

// root_past returns a point where the event has happened (g ≤ 0), within the tolerance.
TEST(RootPast, ReturnsThePointPastTheCrossing) {
  for (double root : {0.1, 0.5, 0.77, 0.999}) {
    const auto g = [&](double t) { return std::sin(root - t); };
    const double t = root_past(g, 0, 1, g(0), g(1), 1e-12);
    EXPECT_LE(g(t), 0) << root;
    EXPECT_GE(t, root) << root;
    EXPECT_LE(t - root, 2e-12) << root;
  }
}

// Far from t = 0 the tolerance is below the spacing of doubles: still ends, one ulp-ish away.
TEST(RootPast, EndsWhereTheToleranceIsBelowRounding) {
  const double root = 1e6 + 0.123;
  const auto g = [&](double t) { return root - t; };
  const double t = root_past(g, 1e6, 1e6 + 1, g(1e6), g(1e6 + 1), 1e-12);
  EXPECT_LE(g(t), 0);
  EXPECT_LE(t - root, 1e-9);
}

}  // namespace
}  // namespace softpinch
