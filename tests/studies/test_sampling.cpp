// The designs of the parameter studies: splitmix64 against its reference outputs, Philox4x32-10 against the published known answers,
// uniform01's range, moments and independence, permute_index as a bijection, Latin-hypercube
// strata, the Sobol sequence's net properties (raw and scrambled) and integration error, and
// the normal quantile against high-precision values.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/studies/sampling.hpp"

namespace softpinch::studies {
namespace {

// ---------------------------------------------------------------------------------------------
// splitmix64: the reference generator's first outputs from state 0 (Vigna's splitmix64.c),
// and its finaliser a bijection (it has an inverse: each step is invertible).

TEST(Splitmix64, ReferenceOutputsFromStateZero) {
  constexpr std::uint64_t golden = 0x9E3779B97F4A7C15ull;
  EXPECT_EQ(splitmix64(0), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(splitmix64(golden), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(splitmix64(2 * golden), 0x06C45D188009454Full);
  static_assert(splitmix64(0) == mix64(golden));
}

TEST(Splitmix64, FinaliserHasNoCollisionsOnASample) {
  std::vector<std::uint64_t> out;
  for (std::uint64_t x = 0; x < 1u << 16; ++x) out.push_back(mix64(x << 20));
  std::sort(out.begin(), out.end());
  EXPECT_EQ(std::adjacent_find(out.begin(), out.end()), out.end());
}

// ---------------------------------------------------------------------------------------------
// Philox4x32-10

struct PhiloxKat {
  std::uint32_t ctr[4];
  std::uint32_t key[2];
  std::uint32_t expected[4];
};

// The Random123 known-answer vectors for philox4x32 with 10 rounds (counter words, key
// words, output words, all in the reference's word order).
constexpr PhiloxKat kPhiloxKats[] = {
    {{0x00000000, 0x00000000, 0x00000000, 0x00000000},
     {0x00000000, 0x00000000},
     {0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}},
    {{0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff},
     {0xffffffff, 0xffffffff},
     {0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}},
    {{0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344},  // the digits of π
     {0xa4093822, 0x299f31d0},
     {0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}},
};

std::uint64_t join(std::uint32_t lo, std::uint32_t hi) { return (static_cast<std::uint64_t>(hi) << 32) | lo; }

TEST(Philox, KnownAnswerVectors) {
  for (const PhiloxKat& kat : kPhiloxKats) {
    const Philox4x32 g(join(kat.key[0], kat.key[1]), join(kat.ctr[2], kat.ctr[3]), join(kat.ctr[0], kat.ctr[1]));
    for (int w = 0; w < 4; ++w) EXPECT_EQ(g.out[w], kat.expected[w]) << "word " << w << " of ctr " << kat.ctr[0];
  }
}

// ---------------------------------------------------------------------------------------------
// uniform01

constexpr int kDraws = 100000;

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n;
  const double mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

std::vector<double> draws(std::uint64_t seed, std::uint64_t first_index, std::uint32_t dim, int n = kDraws) {
  std::vector<double> u(n);
  for (int i = 0; i < n; ++i) u[i] = uniform01(seed, first_index + static_cast<std::uint64_t>(i), dim);
  return u;
}

TEST(Uniform01, InsideTheOpenIntervalWith53Bits) {
  const std::vector<double> u = draws(7, 0, 0);
  int odd_last_bit = 0;
  for (const double x : u) {
    ASSERT_GT(x, 0.0);
    ASSERT_LT(x, 1.0);
    const double scaled = x * 0x1p53;  // an integer when x has 53 bits below the point
    ASSERT_EQ(scaled, std::floor(scaled));
    odd_last_bit += static_cast<int>(std::fmod(scaled, 2.0));
  }
  // The 53rd bit is random too, not always 0: about half the draws have it set.
  EXPECT_NEAR(odd_last_bit, kDraws / 2, 5 * std::sqrt(kDraws / 4.0));
}

TEST(Uniform01, MeanAndVarianceWithinStatisticalBounds) {
  for (const std::uint64_t seed : {0ull, 1ull, 0xDEADBEEFCAFEF00Dull}) {
    const std::vector<double> u = draws(seed, 1000, 3);
    const double mean = std::accumulate(u.begin(), u.end(), 0.0) / kDraws;
    double var = 0;
    for (const double x : u) var += (x - mean) * (x - mean);
    var /= kDraws - 1;
    // 5σ bounds: sd of the mean √(1/12/N); of the variance estimate √((1/80 − 1/144)/N).
    EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12.0 / kDraws)) << seed;
    EXPECT_NEAR(var, 1.0 / 12.0, 5 * std::sqrt((1.0 / 80.0 - 1.0 / 144.0) / kDraws)) << seed;
  }
}

TEST(Uniform01, DimsIndicesAndSeedsLookIndependent) {
  const double bound = 5.0 / std::sqrt(static_cast<double>(kDraws));  // 5σ of a null correlation
  const std::vector<double> base = draws(42, 0, 0);
  EXPECT_LT(std::abs(correlation(base, draws(42, 0, 1))), bound) << "adjacent dims";
  EXPECT_LT(std::abs(correlation(base, draws(42, 1, 0))), bound) << "adjacent indices";
  EXPECT_LT(std::abs(correlation(base, draws(43, 0, 0))), bound) << "adjacent seeds";
  EXPECT_LT(std::abs(correlation(base, draws(42ull | (1ull << 32), 0, 0))), bound) << "seeds differing in bit 32";

  // Joint uniformity of (dim 0, dim 1) at one index: χ² over a 16 × 16 grid, 255 degrees
  // of freedom (mean 255, sd 22.6); 400 is beyond 6σ.
  const std::vector<double> other = draws(42, 0, 1);
  std::vector<int> cells(256, 0);
  for (int i = 0; i < kDraws; ++i) ++cells[static_cast<int>(base[i] * 16) * 16 + static_cast<int>(other[i] * 16)];
  const double expected = kDraws / 256.0;
  double chi2 = 0;
  for (const int c : cells) chi2 += (c - expected) * (c - expected) / expected;
  EXPECT_LT(chi2, 400.0);
  EXPECT_GT(chi2, 130.0);  // too good a fit would be suspicious as well
}

TEST(Uniform01, StreamsDoNotOverlap) {
  // Every (seed, index, dim) names its own block: no stream is another one shifted (dim d
  // at index i equal to dim 0 at index i + d, say). 80 000 values of 53 bits collide by
  // chance with probability ~2e-7.
  std::vector<double> all;
  for (std::uint64_t seed = 0; seed < 4; ++seed)
    for (std::uint32_t d = 0; d < 20; ++d)
      for (std::uint64_t i = 0; i < 1000; ++i) all.push_back(uniform01(seed, i, d));
  std::sort(all.begin(), all.end());
  EXPECT_EQ(std::adjacent_find(all.begin(), all.end()), all.end());
}

TEST(Uniform01, PureFunctionOfItsArguments) {
  constexpr int n = 2000;
  std::vector<double> forward(n), backward(n);
  for (int i = 0; i < n; ++i) forward[i] = uniform01(9, static_cast<std::uint64_t>(i), static_cast<std::uint32_t>(i % 5));
  for (int i = n - 1; i >= 0; --i) {
    (void)uniform01(1234, static_cast<std::uint64_t>(i) * 7, 99);  // unrelated calls in between
    backward[i] = uniform01(9, static_cast<std::uint64_t>(i), static_cast<std::uint32_t>(i % 5));
  }
  EXPECT_EQ(forward, backward);
  EXPECT_NE(uniform01(9, 0, 0), uniform01(9, 0, 1));
  EXPECT_NE(uniform01(9, 0, 0), uniform01(10, 0, 0));
}

// ---------------------------------------------------------------------------------------------
// permute_index

TEST(PermuteIndex, BijectionForSeveralSizesAndSeeds) {
  for (const std::uint64_t n : {1ull, 2ull, 3ull, 7ull, 1000ull, 4097ull}) {
    for (const std::uint64_t seed : {0ull, 1ull, 2ull, 0x123456789ABCDEFull, ~0ull}) {
      std::vector<int> hits(n, 0);
      for (std::uint64_t i = 0; i < n; ++i) {
        const std::uint64_t j = permute_index(i, n, seed);
        ASSERT_LT(j, n) << "n " << n << " seed " << seed;
        ++hits[j];
      }
      EXPECT_TRUE(std::all_of(hits.begin(), hits.end(), [](int h) { return h == 1; })) << "n " << n << " seed " << seed;
    }
  }
}

TEST(PermuteIndex, DiffersAcrossSeedsAndIsNotTheIdentity) {
  constexpr std::uint64_t n = 1000;
  int same_as_other_seed = 0, fixed_points = 0;
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t a = permute_index(i, n, 1), b = permute_index(i, n, 2);
    same_as_other_seed += a == b;
    fixed_points += a == i;
  }
  // Two independent random permutations agree in about one place, as does one with the
  // identity (Poisson(1)); 10 is far out in the tail.
  EXPECT_LT(same_as_other_seed, 10);
  EXPECT_LT(fixed_points, 10);
}

TEST(PermuteIndex, SmallDomainImagesAreUniformOverSeeds) {
  // Over many seeds, i ↦ j for n = 7 should hit every j equally often, for every i: a weak
  // network (few rounds, narrow halves) would favour some images.
  constexpr int n = 7, seeds = 14000;
  for (int i = 0; i < n; ++i) {
    std::vector<int> hits(n, 0);
    for (int s = 0; s < seeds; ++s) ++hits[permute_index(i, n, static_cast<std::uint64_t>(s))];
    for (const int h : hits) EXPECT_NEAR(h, seeds / n, 6 * std::sqrt(seeds / n)) << "i " << i;
  }
}

TEST(PermuteIndex, LargeDomainsStayInRangeAndDistinct) {
  for (const std::uint64_t n : {std::uint64_t{(1ull << 40) + 3}, std::numeric_limits<std::uint64_t>::max()}) {
    std::vector<std::uint64_t> out;
    for (std::uint64_t i = 0; i < 500; ++i) {
      out.push_back(permute_index(i, n, 77));
      ASSERT_LT(out.back(), n);
    }
    std::sort(out.begin(), out.end());
    EXPECT_EQ(std::adjacent_find(out.begin(), out.end()), out.end());
  }
}

// ---------------------------------------------------------------------------------------------
// Latin hypercube

// Stratum of x among n: j with j ≤ x·n < j + 1, decided exactly (fma) rather than by a
// rounded product, so an x sitting on a boundary cannot be miscounted.
std::int64_t stratum(double x, std::uint64_t n) {
  const double dn = static_cast<double>(n);
  auto j = static_cast<std::int64_t>(std::floor(x * dn));
  if (std::fma(x, dn, -static_cast<double>(j)) < 0) --j;
  if (std::fma(x, dn, -static_cast<double>(j + 1)) >= 0) ++j;
  return j;
}

TEST(LatinHypercube, ExactlyOnePointPerStratumInEveryCoordinate) {
  for (const std::uint64_t n : {1ull, 3ull, 1000ull}) {
    for (const int d : {0, 1, 2, 7, 40}) {
      for (const std::uint64_t seed : {5ull, 6ull}) {
        std::vector<int> hits(n, 0);
        for (std::uint64_t r = 0; r < n; ++r) {
          const double x = design_coordinate(DesignMethod::latin_hypercube, seed, r, n, d);
          ASSERT_GT(x, 0.0);
          ASSERT_LT(x, 1.0);
          const std::int64_t j = stratum(x, n);
          ASSERT_GE(j, 0);
          ASSERT_LT(j, static_cast<std::int64_t>(n));
          ++hits[j];
        }
        EXPECT_TRUE(std::all_of(hits.begin(), hits.end(), [](int h) { return h == 1; }))
            << "n " << n << " d " << d << " seed " << seed;
      }
    }
  }
}

TEST(LatinHypercube, CoordinatesAndSeedsArePermutedIndependently) {
  constexpr std::uint64_t n = 1000;
  std::vector<double> x0(n), x1(n), y0(n);
  for (std::uint64_t r = 0; r < n; ++r) {
    x0[r] = design_coordinate(DesignMethod::latin_hypercube, 11, r, n, 0);
    x1[r] = design_coordinate(DesignMethod::latin_hypercube, 11, r, n, 1);
    y0[r] = design_coordinate(DesignMethod::latin_hypercube, 12, r, n, 0);
  }
  const double bound = 5.0 / std::sqrt(static_cast<double>(n));
  EXPECT_LT(std::abs(correlation(x0, x1)), bound);
  EXPECT_LT(std::abs(correlation(x0, y0)), bound);
  // The point index is not the stratum: r and its stratum are uncorrelated.
  std::vector<double> index(n);
  std::iota(index.begin(), index.end(), 0.0);
  EXPECT_LT(std::abs(correlation(x0, index)), bound);
}

// ---------------------------------------------------------------------------------------------
// Sobol

// Degrees of the primitive polynomials behind the 21 coordinates (x for the first, then
// x + 1, x² + x + 1, …): the t-value of the pair (i, j) is at most deg_i + deg_j − 2.
constexpr int kSobolDegree[kMaxSobolDimensions] = {1, 1, 2, 3, 3, 4, 4, 5, 5, 5, 5,
                                                   5, 5, 6, 6, 6, 6, 6, 6, 7, 7};

TEST(Sobol, FirstPointsOfTheLowCoordinates) {
  // Dimension 1 is the van der Corput sequence in natural order (radical inverse of r).
  const double vdc[] = {0, 0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875, 0.0625, 0.5625};
  for (int r = 0; r < 10; ++r) EXPECT_EQ(sobol_coordinate(r, 0), vdc[r]) << r;
  // The classic 3-D Sobol points in Gray-code order (point i is r = i ⊕ i/2).
  const double gray[8][3] = {{0, 0, 0},           {0.5, 0.5, 0.5},     {0.75, 0.25, 0.25},
                             {0.25, 0.75, 0.75},  {0.375, 0.375, 0.625}, {0.875, 0.875, 0.125},
                             {0.625, 0.125, 0.875}, {0.125, 0.625, 0.375}};
  for (int i = 0; i < 8; ++i)
    for (int d = 0; d < 3; ++d) EXPECT_EQ(sobol_coordinate(i ^ (i >> 1), d), gray[i][d]) << i << ", " << d;
}

using Coordinate = double (*)(std::uint64_t r, int d, std::uint64_t seed);
double raw(std::uint64_t r, int d, std::uint64_t) { return sobol_coordinate(r, d); }
double scrambled(std::uint64_t r, int d, std::uint64_t seed) {
  return design_coordinate(DesignMethod::sobol, seed, r, 1u << 12, d);
}

// Whether the first 2^m points of coordinate d fall one in each [j/2^m, (j+1)/2^m).
bool is_01_net(Coordinate f, int d, int m, std::uint64_t seed) {
  std::vector<int> hits(1u << m, 0);
  for (std::uint64_t r = 0; r < (1u << m); ++r) {
    const double x = f(r, d, seed);
    if (!(x >= 0 && x < 1)) return false;
    ++hits[static_cast<std::size_t>(std::ldexp(x, m))];
  }
  return std::all_of(hits.begin(), hits.end(), [](int h) { return h == 1; });
}

// Whether the first 2^m points of (coordinates d1, d2) are a (t, m, 2)-net: every
// elementary box [a/2^k1, (a+1)/2^k1) × [b/2^k2, (b+1)/2^k2) with k1 + k2 = m − t holds
// exactly 2^t of them. Dyadic points are binned exactly by ldexp.
bool is_t_net(Coordinate f, int d1, int d2, int m, int t, std::uint64_t seed) {
  if (t >= m) return true;
  const std::uint64_t n = 1u << m;
  std::vector<double> x(n), y(n);
  for (std::uint64_t r = 0; r < n; ++r) {
    x[r] = f(r, d1, seed);
    y[r] = f(r, d2, seed);
  }
  const int k = m - t;
  for (int k1 = 0; k1 <= k; ++k1) {
    const int k2 = k - k1;
    std::vector<int> hits(std::size_t{1} << k, 0);
    for (std::uint64_t r = 0; r < n; ++r) {
      const auto a = static_cast<std::size_t>(std::ldexp(x[r], k1));
      const auto b = static_cast<std::size_t>(std::ldexp(y[r], k2));
      ++hits[(a << k2) | b];
    }
    if (!std::all_of(hits.begin(), hits.end(), [t](int h) { return h == (1 << t); })) return false;
  }
  return true;
}

TEST(Sobol, EveryCoordinateIsA01NetForEveryM) {
  for (int d = 0; d < kMaxSobolDimensions; ++d)
    for (int m = 1; m <= 12; ++m) EXPECT_TRUE(is_01_net(raw, d, m, 0)) << "d " << d << " m " << m;
}

TEST(Sobol, FirstTwoCoordinatesHaveTValueZero) {
  for (int m = 1; m <= 12; ++m) EXPECT_TRUE(is_t_net(raw, 0, 1, m, 0, 0)) << "m " << m;
  // The check itself can fail: a coordinate against itself is no (0, m, 2)-net for m ≥ 2,
  // and neither are the first and third coordinates (t = 1 for them).
  EXPECT_FALSE(is_t_net(raw, 0, 0, 4, 0, 0));
  bool some_m_fails = false;
  for (int m = 2; m <= 12; ++m) some_m_fails |= !is_t_net(raw, 0, 2, m, 0, 0);
  EXPECT_TRUE(some_m_fails);
}

TEST(Sobol, EveryPairMeetsSobolsTValueBound) {
  // A wrong direction number (even, or from another polynomial's recurrence) typically
  // breaks this for some pair: t ≤ deg_i + deg_j − 2 for every m.
  for (int i = 0; i < kMaxSobolDimensions; ++i)
    for (int j = i + 1; j < kMaxSobolDimensions; ++j) {
      const int t = kSobolDegree[i] + kSobolDegree[j] - 2;
      for (int m = 1; m <= 12; ++m) EXPECT_TRUE(is_t_net(raw, i, j, m, t, 0)) << "pair " << i << "," << j << " m " << m;
    }
}

TEST(Sobol, RejectsCoordinatesBeyondTheTable) {
  EXPECT_THROW((void)sobol_coordinate(0, kMaxSobolDimensions), std::out_of_range);
  EXPECT_THROW((void)design_coordinate(DesignMethod::sobol, 1, 0, 8, -1), std::out_of_range);
  EXPECT_THROW((void)design_coordinate(DesignMethod::sobol, 1, 1ull << 32, 8, 0), std::out_of_range);
}

TEST(ScrambledSobol, KeepsStratificationAndStaysInside) {
  for (const std::uint64_t seed : {1ull, 2ull, 0xFEEDull}) {
    for (int d = 0; d < kMaxSobolDimensions; ++d) {
      for (int m = 1; m <= 12; ++m) EXPECT_TRUE(is_01_net(scrambled, d, m, seed)) << "d " << d << " m " << m;
      for (std::uint64_t r = 0; r < (1u << 12); ++r) {
        const double x = scrambled(r, d, seed);
        ASSERT_GT(x, 0.0);
        ASSERT_LT(x, 1.0);
      }
    }
    // A nested scramble keeps the t-value of the first two coordinates.
    for (int m = 1; m <= 12; ++m) EXPECT_TRUE(is_t_net(scrambled, 0, 1, m, 0, seed)) << "m " << m;
  }
  // Point 0 is the origin before scrambling; after it, not near 0 every time.
  EXPECT_GT(scrambled(0, 0, 1) + scrambled(0, 0, 2) + scrambled(0, 0, 3), 1e-3);
}

TEST(ScrambledSobol, DependsOnSeedAndCoordinate) {
  int same_seed_diff = 0, same_coord_diff = 0;
  for (std::uint64_t r = 0; r < 256; ++r) {
    same_seed_diff += scrambled(r, 0, 1) == scrambled(r, 0, 2);
    same_coord_diff += scrambled(r, 0, 1) == scrambled(r, 1, 1);
  }
  EXPECT_EQ(same_seed_diff, 0);
  EXPECT_EQ(same_coord_diff, 0);
  // Every coordinate has its own scramble: point 0, the origin before scrambling, would
  // otherwise have the same 32 scrambled digits in all of them.
  std::vector<double> origin;
  for (int d = 0; d < kMaxSobolDimensions; ++d) origin.push_back(std::floor(std::ldexp(scrambled(0, d, 1), 32)));
  std::sort(origin.begin(), origin.end());
  EXPECT_EQ(std::adjacent_find(origin.begin(), origin.end()), origin.end());
  // Pure: the same inputs give the same value whatever came before.
  const double first = scrambled(100, 5, 9);
  for (std::uint64_t r = 0; r < 50; ++r) (void)scrambled(r, 3, 8);
  EXPECT_EQ(scrambled(100, 5, 9), first);
}

TEST(ScrambledSobol, PositionInsideTheFinestCellIsRandom) {
  // Below the 32 scrambled digits the value is uniform in its cell of width 2^-32 (what a
  // nested scramble does to the digits past the 32nd), not pinned to a fixed offset.
  constexpr int n = 1 << 12;
  double sum = 0, sum_sq = 0;
  for (std::uint64_t r = 0; r < n; ++r) {
    const double scaled = std::ldexp(scrambled(r, 2, 5), 32);
    const double frac = scaled - std::floor(scaled);
    sum += frac;
    sum_sq += frac * frac;
  }
  const double mean = sum / n, var = sum_sq / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 5 * std::sqrt(1.0 / 12.0 / n));
  EXPECT_NEAR(var, 1.0 / 12.0, 0.01);
}

double product_integrand_mean(DesignMethod method, std::uint64_t seed, int dims, std::uint64_t n) {
  double sum = 0;
  for (std::uint64_t r = 0; r < n; ++r) {
    double f = 1;
    for (int d = 0; d < dims; ++d) f *= 1 + (design_coordinate(method, seed, r, n, d) - 0.5);
    sum += f;
  }
  return sum / static_cast<double>(n);
}

TEST(ScrambledSobol, IntegratesASmoothProductFarBetterThanMonteCarlo) {
  // ∫ ∏ (1 + (x_d − 1/2)) dx = 1 over [0,1]^D. Monte Carlo's rms error with 2^12 points is
  // √(((13/12)^D − 1)/2^12): 0.006 for D = 2, 0.016 for D = 8. Scrambled Sobol's is about
  // 3e-6, 2e-5 and 4e-4 for D = 2, 4, 8 (an exact prefix-hash Owen scramble gives the same):
  // the higher coordinates' projections are coarsely stratified at 2^12 points, so the 1e-4
  // bound on every single error is asked for D ≤ 4 only, the ratio to Monte Carlo for all.
  constexpr std::uint64_t n = 1u << 12;
  for (const int dims : {2, 4, 8}) {
    double sobol_sq = 0, mc_sq = 0;
    constexpr int seeds = 8;
    for (int s = 1; s <= seeds; ++s) {
      const double e_sobol = product_integrand_mean(DesignMethod::sobol, s, dims, n) - 1;
      const double e_mc = product_integrand_mean(DesignMethod::monte_carlo, s, dims, n) - 1;
      if (dims <= 4) {
        EXPECT_LT(std::abs(e_sobol), 1e-4) << "D " << dims << " seed " << s;
      }
      sobol_sq += e_sobol * e_sobol;
      mc_sq += e_mc * e_mc;
    }
    EXPECT_LT(std::sqrt(sobol_sq), 0.1 * std::sqrt(mc_sq)) << "D " << dims;
  }
}

// ---------------------------------------------------------------------------------------------
// Other pieces

TEST(DesignMethod, NamesAndPowersOfTwo) {
  EXPECT_EQ(design_method_name(DesignMethod::monte_carlo), "monte-carlo");
  EXPECT_EQ(design_method_name(DesignMethod::latin_hypercube), "latin-hypercube");
  EXPECT_EQ(design_method_name(DesignMethod::sobol), "sobol");
  EXPECT_FALSE(is_power_of_two(0));
  EXPECT_TRUE(is_power_of_two(1));
  EXPECT_TRUE(is_power_of_two(1024));
  EXPECT_FALSE(is_power_of_two(1000));
  EXPECT_TRUE(is_power_of_two(1ull << 63));
  EXPECT_FALSE(is_power_of_two((1ull << 63) + 1));
}

TEST(MonteCarlo, IsUniform01) {
  for (std::uint64_t r = 0; r < 100; ++r)
    EXPECT_EQ(design_coordinate(DesignMethod::monte_carlo, 3, r, 100, 4), uniform01(3, r, 4));
}

// Φ(x) from erfc, accurate in relative terms on both sides.
double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }
double normal_upper(double x) { return 0.5 * std::erfc(x / std::sqrt(2.0)); }

TEST(NormalQuantile, KnownValues) {
  struct Known {
    double p, x;
  };
  // Reference values to 20 digits from an arbitrary-precision evaluation of Φ⁻¹.
  const Known known[] = {
      {0.975, 1.9599639845400542355},   {0.5, 0.0},
      {1e-10, -6.3613409024040562047},  {1e-5, -4.2648907939228246285},
      {0.02425, -1.9729610513118848503}, {0.3, -0.52440051270804078404},
      {0.999, 3.0902323061678135415},   {1.0 - 0x1p-30, 6.0093535655307438932},
      {1e-20, -9.262340089798407573717}, {1e-100, -21.27345356096532429512},
      {1e-300, -37.04709629936119923722},
  };
  for (const Known& k : known) EXPECT_NEAR(normal_quantile(k.p), k.x, 2e-15 * std::abs(k.x)) << k.p;
  EXPECT_EQ(normal_quantile(0.5), 0.0);
}

TEST(NormalQuantile, InvertsTheCdf) {
  // Φ(Φ⁻¹(p)) = p to 1e-14 relative (lower half, and 1 − p on the upper half), down to
  // p = 1e-10; the bound grows like x² in the far tail, where one rounding of x alone moves
  // Φ by x² · 2^-53 relative.
  for (double lg = -10; lg <= std::log10(0.5) + 1e-12; lg += 0.01) {
    const double p = std::pow(10.0, lg);
    const double x = normal_quantile(p);
    EXPECT_NEAR(normal_cdf(x) / p, 1.0, 1e-14) << p;
    const double xu = normal_quantile(1.0 - p);  // 1 − p is rounded: compare with it
    EXPECT_NEAR(normal_cdf(xu) / (1.0 - p), 1.0, 1e-14) << 1.0 - p;
    EXPECT_NEAR(normal_upper(xu) / (1.0 - (1.0 - p)), 1.0, 1e-14) << 1.0 - p;
  }
  for (double lg = -300; lg <= -10; lg += 1.0) {
    const double p = std::pow(10.0, lg);
    const double x = normal_quantile(p);
    EXPECT_NEAR(normal_cdf(x) / p, 1.0, 1e-14 + 8 * x * x * 0x1p-53) << p;
  }
}

TEST(NormalQuantile, EndsAndOutsideTheDomain) {
  EXPECT_EQ(normal_quantile(0.0), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(normal_quantile(1.0), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(normal_quantile(-0.1)));
  EXPECT_TRUE(std::isnan(normal_quantile(1.5)));
  EXPECT_TRUE(std::isnan(normal_quantile(std::numeric_limits<double>::quiet_NaN())));
  const double tiny = normal_quantile(std::numeric_limits<double>::denorm_min());
  EXPECT_TRUE(std::isfinite(tiny));
  EXPECT_LT(tiny, -38.0);
  // Exact symmetry where 1 − p is exact (dyadic p): both halves share one evaluation.
  for (const double p : {0x1p-40, 0x1p-10, 0.125, 0.25, 0.375, 0.4375})
    EXPECT_EQ(normal_quantile(1.0 - p), -normal_quantile(p)) << p;
}

}  // namespace
}  // namespace softpinch::studies
