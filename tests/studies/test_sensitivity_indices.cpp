// The sensitivity estimators (sensitivity_indices.hpp) on functions whose indices are known
// in closed form, through the design's own sample matrices (sensitivity_design.hpp): the
// Ishigami function, Sobol's g-function, the intervals' coverage over many seeds, a Morris
// ranking, rows with missing values, and the same bits for any thread count.
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/studies/sampling.hpp"
#include "softpinch/studies/sensitivity_design.hpp"
#include "softpinch/studies/sensitivity_indices.hpp"

#include "morris_values.hpp"

namespace softpinch::studies {
namespace {

using Function = double (*)(const std::vector<double>& x);

// ---- Ishigami: f = sin x1 + a sin² x2 + b x3⁴ sin x1, x ~ U(−π, π)³ ----------------------
constexpr double kA = 7, kB = 0.1;
constexpr double kPi = std::numbers::pi;

double ishigami(const std::vector<double>& u) {
  const double x1 = -kPi + 2 * kPi * u[0], x2 = -kPi + 2 * kPi * u[1], x3 = -kPi + 2 * kPi * u[2];
  return std::sin(x1) + kA * std::sin(x2) * std::sin(x2) + kB * std::pow(x3, 4) * std::sin(x1);
}

// The closed form (Ishigami & Homma 1990; Sobol' & Levitan 1999).
struct KnownIndices {
  std::vector<double> S1, ST;
};
KnownIndices ishigami_indices() {
  const double pi4 = std::pow(kPi, 4), pi8 = std::pow(kPi, 8);
  const double v1 = 0.5 * std::pow(1 + kB * pi4 / 5, 2);
  const double v2 = kA * kA / 8;
  const double v13 = kB * kB * pi8 * (1.0 / 18 - 1.0 / 50);
  const double v = v1 + v2 + v13;
  return {{v1 / v, v2 / v, 0}, {(v1 + v13) / v, v2 / v, v13 / v}};
}

// ---- Sobol's g-function: Π (|4u_i − 2| + a_i) / (1 + a_i) ---------------------------------
const std::vector<double> kG = {0, 1, 4.5, 9, 99, 99, 99, 99};

double g_function(const std::vector<double>& u) {
  double f = 1;
  for (size_t i = 0; i < kG.size(); ++i) f *= (std::abs(4 * u[i] - 2) + kG[i]) / (1 + kG[i]);
  return f;
}

KnownIndices g_indices() {
  std::vector<double> vi;
  double prod = 1;
  for (double a : kG) {
    vi.push_back(1 / (3 * (1 + a) * (1 + a)));
    prod *= 1 + vi.back();
  }
  const double v = prod - 1;
  KnownIndices k;
  for (double x : vi) {
    k.S1.push_back(x / v);
    k.ST.push_back(x * prod / (1 + x) / v);
  }
  return k;
}

// The function's values at every run of an N-row Sobol' design, as the estimator takes them.
SobolOutputValues sobol_values(Function f, int d, std::int64_t N, std::uint64_t seed) {
  SobolOutputValues v;
  v.f_A.resize(static_cast<size_t>(N));
  v.f_B.resize(static_cast<size_t>(N));
  v.f_AB.resize(static_cast<size_t>(N * d));
  std::vector<double> u(static_cast<size_t>(d));
  for (std::int64_t i = 0; i < sobol_run_count(N, d); ++i) {
    sobol_run_coordinates(seed, i, d, u);
    const SobolRun run = sobol_run(i, d);
    const double y = f(u);
    if (run.block == kSobolBlockA) v.f_A[static_cast<size_t>(run.base)] = y;
    else if (run.block == kSobolBlockB) v.f_B[static_cast<size_t>(run.base)] = y;
    else v.f_AB[static_cast<size_t>((run.block - 2) * N + run.base)] = y;
  }
  return v;
}

// The same from plain Monte Carlo rows (Philox), for which the bootstrap's resampling of
// independent rows is what the percentile interval assumes.
SobolOutputValues monte_carlo_values(Function f, int d, std::int64_t N, std::uint64_t seed) {
  SobolOutputValues v;
  std::vector<double> a(static_cast<size_t>(d)), b(static_cast<size_t>(d));
  v.f_AB.resize(static_cast<size_t>(N * d));
  for (std::int64_t j = 0; j < N; ++j) {
    for (int i = 0; i < d; ++i) {
      a[static_cast<size_t>(i)] = uniform01(seed, static_cast<std::uint64_t>(j), static_cast<std::uint32_t>(i));
      b[static_cast<size_t>(i)] = uniform01(seed, static_cast<std::uint64_t>(j), static_cast<std::uint32_t>(d + i));
    }
    v.f_A.push_back(f(a));
    v.f_B.push_back(f(b));
    for (int i = 0; i < d; ++i) {
      std::vector<double> ab = a;
      ab[static_cast<size_t>(i)] = b[static_cast<size_t>(i)];
      v.f_AB[static_cast<size_t>(i * N + j)] = f(ab);
    }
  }
  return v;
}

void expect_inside(const Interval& ci, double truth, const char* what, int i) {
  EXPECT_LE(ci.low, truth) << what << " of input " << i + 1;
  EXPECT_GE(ci.high, truth) << what << " of input " << i + 1;
}

TEST(SobolIndices, TheIshigamiClosedFormIsTheOneQuoted) {
  const KnownIndices k = ishigami_indices();
  const std::vector<double> s1 = {0.3139, 0.4424, 0}, st = {0.5576, 0.4424, 0.2437};
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(k.S1[i], s1[i], 5e-5);
    EXPECT_NEAR(k.ST[i], st[i], 5e-5);
  }
}

TEST(SobolIndices, IshigamiAtTwoToTheTwelveLiesInsideItsIntervals) {
  const KnownIndices k = ishigami_indices();
  const SobolOutputValues v = sobol_values(ishigami, 3, 4096, 11);
  const auto r = sobol_indices(std::span(&v, 1), 3, {1000, 0.95, 11, 2});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].n_used, 4096);
  for (int i = 0; i < 3; ++i) {
    const SobolInputIndices& s = r[0].inputs[static_cast<size_t>(i)];
    expect_inside(s.S1_ci, k.S1[static_cast<size_t>(i)], "S1", i);
    expect_inside(s.ST_ci, k.ST[static_cast<size_t>(i)], "ST", i);
    // The point estimates are good to the intervals' width, and the intervals are narrow.
    EXPECT_NEAR(s.S1, k.S1[static_cast<size_t>(i)], 0.03) << i;
    EXPECT_NEAR(s.ST, k.ST[static_cast<size_t>(i)], 0.03) << i;
    EXPECT_LT(s.S1_ci.high - s.S1_ci.low, 0.1) << i;
    EXPECT_LT(s.ST_ci.high - s.ST_ci.low, 0.1) << i;
  }
}

TEST(SobolIndices, TheGFunctionAtTwoToTheTwelveLiesInsideItsIntervals) {
  const KnownIndices k = g_indices();
  const int d = static_cast<int>(kG.size());
  const SobolOutputValues v = sobol_values(g_function, d, 4096, 5);
  const auto r = sobol_indices(std::span(&v, 1), d, {1000, 0.95, 5, 2});
  for (int i = 0; i < d; ++i) {
    const SobolInputIndices& s = r[0].inputs[static_cast<size_t>(i)];
    expect_inside(s.S1_ci, k.S1[static_cast<size_t>(i)], "S1", i);
    expect_inside(s.ST_ci, k.ST[static_cast<size_t>(i)], "ST", i);
  }
  // The ranking the a_i give: x1 most important, the four with a = 99 negligible.
  EXPECT_GT(r[0].inputs[0].ST, r[0].inputs[1].ST);
  EXPECT_GT(r[0].inputs[1].ST, r[0].inputs[2].ST);
  EXPECT_GT(r[0].inputs[2].ST, r[0].inputs[3].ST);
  for (int i = 4; i < d; ++i) EXPECT_LT(r[0].inputs[static_cast<size_t>(i)].ST, 0.01);
}

// On independent rows, as the bootstrap assumes. (On the design's scrambled Sobol' rows the
// estimates are closer to the truth than independent rows would make them, so the same
// intervals are wider than they need be and hold the truth nearly always.)
TEST(SobolIndices, NinetyFivePercentIntervalsHoldTheTruthAboutNinetyFiveTimesInAHundred) {
  const KnownIndices k = ishigami_indices();
  constexpr int kSeeds = 100;
  std::vector<int> s1_hits(3), st_hits(3);
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const SobolOutputValues v = monte_carlo_values(ishigami, 3, 512, static_cast<std::uint64_t>(seed));
    const auto r = sobol_indices(std::span(&v, 1), 3, {500, 0.95, static_cast<std::uint64_t>(1000 + seed), 2});
    for (size_t i = 0; i < 3; ++i) {
      const SobolInputIndices& s = r[0].inputs[i];
      s1_hits[i] += s.S1_ci.low <= k.S1[i] && k.S1[i] <= s.S1_ci.high;
      st_hits[i] += s.ST_ci.low <= k.ST[i] && k.ST[i] <= s.ST_ci.high;
    }
  }
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_GE(s1_hits[i], 88) << "S1 of input " << i + 1;
    EXPECT_LE(s1_hits[i], 99) << "S1 of input " << i + 1;
    EXPECT_GE(st_hits[i], 88) << "ST of input " << i + 1;
    EXPECT_LE(st_hits[i], 99) << "ST of input " << i + 1;
  }
}

TEST(SobolIndices, TheSameBitsForAnyThreadCount) {
  const SobolOutputValues v[2] = {sobol_values(ishigami, 3, 512, 3), monte_carlo_values(ishigami, 3, 512, 4)};
  const auto one = sobol_indices(v, 3, {300, 0.9, 7, 1});
  for (int threads : {2, 3, 8}) {
    const auto many = sobol_indices(v, 3, {300, 0.9, 7, threads});
    for (size_t o = 0; o < 2; ++o)
      for (size_t i = 0; i < 3; ++i) {
        const SobolInputIndices &a = one[o].inputs[i], &b = many[o].inputs[i];
        EXPECT_EQ(a.S1, b.S1);
        EXPECT_EQ(a.S1_ci.low, b.S1_ci.low);
        EXPECT_EQ(a.S1_ci.high, b.S1_ci.high);
        EXPECT_EQ(a.ST_ci.low, b.ST_ci.low);
        EXPECT_EQ(a.ST_ci.high, b.ST_ci.high);
      }
  }
}

TEST(SobolIndices, ARowWithAMissingValueIsLeftOutOfThatOutputOnly) {
  const std::int64_t N = 256;
  SobolOutputValues full = sobol_values(ishigami, 3, N, 9);
  SobolOutputValues gaps = full;
  // Rows 3 (in A), 10 (in B) and 77 (in AB_2) lose a value.
  gaps.f_A[3] = NAN;
  gaps.f_B[10] = NAN;
  gaps.f_AB[static_cast<size_t>(1 * N + 77)] = NAN;
  SobolOutputValues kept;  // the rows left, by hand
  for (std::int64_t j = 0; j < N; ++j) {
    if (j == 3 || j == 10 || j == 77) continue;
    kept.f_A.push_back(full.f_A[static_cast<size_t>(j)]);
    kept.f_B.push_back(full.f_B[static_cast<size_t>(j)]);
  }
  for (int i = 0; i < 3; ++i)
    for (std::int64_t j = 0; j < N; ++j)
      if (j != 3 && j != 10 && j != 77) kept.f_AB.push_back(full.f_AB[static_cast<size_t>(i * N + j)]);
  const SobolOutputValues both[2] = {gaps, full};
  const auto r = sobol_indices(both, 3, {0, 0.95, 1, 1});
  const auto by_hand = sobol_indices(std::span(&kept, 1), 3, {0, 0.95, 1, 1});
  EXPECT_EQ(r[0].n_used, N - 3);
  EXPECT_EQ(r[1].n_used, N);  // the other output keeps every row
  EXPECT_DOUBLE_EQ(r[0].variance, by_hand[0].variance);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(r[0].inputs[i].S1, by_hand[0].inputs[i].S1);
    EXPECT_DOUBLE_EQ(r[0].inputs[i].ST, by_hand[0].inputs[i].ST);
    EXPECT_NE(r[0].inputs[i].S1, r[1].inputs[i].S1);
  }
}

TEST(SobolIndices, AConstantOutputHasNoIndices) {
  SobolOutputValues v;
  v.f_A.assign(64, 1.0);
  v.f_B.assign(64, 1.0);
  v.f_AB.assign(128, 1.0);
  const auto r = sobol_indices(std::span(&v, 1), 2, {100, 0.95, 1, 1});
  EXPECT_EQ(r[0].n_used, 64);
  EXPECT_EQ(r[0].variance, 0.0);
  EXPECT_TRUE(std::isnan(r[0].inputs[0].S1));
  EXPECT_TRUE(std::isnan(r[0].inputs[0].S1_ci.low));
}

TEST(PercentileInterval, InterpolatesBetweenOrderStatisticsAndSkipsNaN) {
  std::vector<double> v;
  for (int k = 100; k >= 0; --k) v.push_back(k);  // 0 … 100, reversed
  v.push_back(NAN);
  const Interval ci = percentile_interval(v, 0.9);
  EXPECT_DOUBLE_EQ(ci.low, 5.0);
  EXPECT_DOUBLE_EQ(ci.high, 95.0);
  EXPECT_TRUE(std::isnan(percentile_interval({NAN}, 0.9).low));
}

// ---- Morris ------------------------------------------------------------------------------

// 10 u1 + 5 u2² − 2 u3 + 0 u4 (u4 a dummy): μ*_1 = 10, μ*_3 = 2 exactly; u2's effects are
// 5 (2 u2 ± Δ) with mean μ*_2 = 5 between them; u4 has none.
double ranked(const std::vector<double>& u) { return 10 * u[0] + 5 * u[1] * u[1] - 2 * u[2]; }

TEST(MorrisIndices, RankTheInputsOfAFunctionWhoseRankingIsKnown) {
  const int d = 4, levels = 4;
  const std::int64_t r = 40;
  const std::vector<double> f = test::morris_values(2, levels, d, r, ranked);
  const std::vector<double> ee = morris_elementary_effects(2, levels, d, r, f);
  const MorrisOutputIndices m = morris_indices(ee, d, {500, 0.95, 2, 1});
  EXPECT_EQ(m.n_used, r);
  EXPECT_NEAR(m.inputs[0].mu, 10, 1e-12);
  EXPECT_NEAR(m.inputs[0].mu_star, 10, 1e-12);
  EXPECT_NEAR(m.inputs[0].sigma, 0, 1e-12);
  EXPECT_NEAR(m.inputs[2].mu, -2, 1e-12);
  EXPECT_NEAR(m.inputs[2].mu_star, 2, 1e-12);
  EXPECT_EQ(m.inputs[3].mu_star, 0.0);
  EXPECT_GT(m.inputs[1].sigma, 1.0);  // the quadratic's effect depends on where it is taken
  EXPECT_GT(m.inputs[0].mu_star, m.inputs[1].mu_star);
  EXPECT_GT(m.inputs[1].mu_star, m.inputs[2].mu_star);
  EXPECT_GT(m.inputs[2].mu_star, m.inputs[3].mu_star);
  EXPECT_LE(m.inputs[1].mu_star_ci.low, m.inputs[1].mu_star);
  EXPECT_GE(m.inputs[1].mu_star_ci.high, m.inputs[1].mu_star);
  EXPECT_LT(m.inputs[1].mu_star_ci.low, m.inputs[1].mu_star_ci.high);
  EXPECT_NEAR(m.inputs[0].mu_star_ci.low, 10, 1e-12);  // every effect 10: no spread
}

TEST(MorrisIndices, ATrajectoryWithAMissingValueIsLeftOut) {
  const int d = 3, levels = 6;
  const std::int64_t r = 12;
  const std::vector<double> f = test::morris_values(8, levels, d, r, ranked);
  std::vector<double> gaps = f;
  gaps[5 * (d + 1) + 2] = NAN;  // trajectory 5, step 2
  const std::vector<double> ee = morris_elementary_effects(8, levels, d, r, gaps);
  const MorrisOutputIndices m = morris_indices(ee, d, {0, 0.95, 8, 1});
  EXPECT_EQ(m.n_used, r - 1);
  const std::vector<double> all = morris_elementary_effects(8, levels, d, r, f);
  double sum = 0;
  for (std::int64_t t = 0; t < r; ++t)
    if (t != 5) sum += std::abs(all[static_cast<size_t>(t * d + 1)]);
  EXPECT_NEAR(m.inputs[1].mu_star, sum / static_cast<double>(r - 1), 1e-13);
}

}  // namespace
}  // namespace softpinch::studies
