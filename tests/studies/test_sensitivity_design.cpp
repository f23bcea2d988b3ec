// The sample matrices of sensitivity_design.hpp: Saltelli's A, B and AB_i from scrambled
// Sobol' points, and Morris trajectories on a p-level grid.
#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/studies/sampling.hpp"
#include "softpinch/studies/sensitivity_design.hpp"

#include "morris_values.hpp"

namespace softpinch::studies {
namespace {

std::vector<double> coordinates(std::uint64_t seed, std::int64_t sample, int d) {
  std::vector<double> u(static_cast<size_t>(d));
  sobol_run_coordinates(seed, sample, d, u);
  return u;
}

TEST(SobolDesign, EachBaseRowHoldsABAndEveryABiInThatOrder) {
  const int d = 4;
  EXPECT_EQ(sobol_run_count(16, d), 16 * 6);
  for (std::int64_t j = 0; j < 16; ++j) {
    const auto a = coordinates(3, j * (d + 2) + kSobolBlockA, d);
    const auto b = coordinates(3, j * (d + 2) + kSobolBlockB, d);
    EXPECT_EQ(sobol_run(j * (d + 2), d).base, j);
    for (int k = 0; k < d; ++k) {
      // A and B are two halves of one 2d-dimensional scrambled Sobol' point.
      EXPECT_EQ(a[static_cast<size_t>(k)], design_coordinate(DesignMethod::sobol, 3, static_cast<std::uint64_t>(j), 16, k));
      EXPECT_EQ(b[static_cast<size_t>(k)],
                design_coordinate(DesignMethod::sobol, 3, static_cast<std::uint64_t>(j), 16, d + k));
    }
    for (int i = 0; i < d; ++i) {
      const SobolRun run = sobol_run(j * (d + 2) + 2 + i, d);
      EXPECT_EQ(run.base, j);
      EXPECT_EQ(run.block, 2 + i);
      const auto ab = coordinates(3, j * (d + 2) + 2 + i, d);
      for (int k = 0; k < d; ++k) EXPECT_EQ(ab[static_cast<size_t>(k)], (k == i ? b : a)[static_cast<size_t>(k)]);
    }
  }
}

TEST(SobolDesign, TheBaseRowsOfEachColumnAreStratified) {
  // 2^m base rows: one in each interval [k/2^m, (k+1)/2^m) of every column of A and of B.
  const int d = 3;
  const std::int64_t N = 64;
  for (int block : {kSobolBlockA, kSobolBlockB})
    for (int k = 0; k < d; ++k) {
      std::set<int> cells;
      for (std::int64_t j = 0; j < N; ++j)
        cells.insert(static_cast<int>(coordinates(7, j * (d + 2) + block, d)[static_cast<size_t>(k)] * N));
      EXPECT_EQ(cells.size(), static_cast<size_t>(N));
    }
}

TEST(MorrisDesign, EveryStepMovesOneInputByDeltaAndEveryInputMovesOnce) {
  const int d = 5, levels = 4;
  const double delta = morris_delta(levels);
  EXPECT_DOUBLE_EQ(delta, 4.0 / 6.0);
  std::vector<int> level_count(levels);
  for (std::int64_t t = 0; t < 50; ++t) {
    std::vector<double> prev(d), u(d);
    std::set<int> moved;
    for (int s = 0; s <= d; ++s) {
      const std::int64_t sample = t * (d + 1) + s;
      morris_run_coordinates(5, levels, sample, d, u);
      const MorrisRun run = morris_run(5, levels, sample, d);
      EXPECT_EQ(run.trajectory, t);
      EXPECT_EQ(run.step, s);
      for (double x : u) {  // on the grid, inside [0, 1]
        const double l = x * (levels - 1);
        EXPECT_NEAR(l, std::round(l), 1e-12);
        EXPECT_GE(x, 0.0);
        EXPECT_LE(x, 1.0);
      }
      if (s == 0) {
        EXPECT_EQ(run.input, -1);
        for (double x : u) ++level_count[static_cast<size_t>(std::lround(x * (levels - 1)))];
      } else {
        int changed = 0;
        for (int i = 0; i < d; ++i)
          if (u[static_cast<size_t>(i)] != prev[static_cast<size_t>(i)]) {
            ++changed;
            EXPECT_EQ(i, run.input);
            EXPECT_NEAR(std::abs(u[static_cast<size_t>(i)] - prev[static_cast<size_t>(i)]), delta, 1e-15);
          }
        EXPECT_EQ(changed, 1);
        moved.insert(run.input);
      }
      prev = u;
    }
    EXPECT_EQ(moved.size(), static_cast<size_t>(d));
  }
  // 250 base coordinates over 4 levels: each level about a quarter of them.
  for (int c : level_count) EXPECT_NEAR(c, 250 / 4.0, 25);
}

TEST(MorrisDesign, ElementaryEffectsOfALinearFunctionAreItsSlopes) {
  const int d = 3, levels = 6;
  const std::int64_t r = 7;
  const auto linear = [](const std::vector<double>& u) { return 3 * u[0] - 4 * u[1] + 0.5 * u[2]; };
  const std::vector<double> f = test::morris_values(1, levels, d, r, linear);
  const auto ee = morris_elementary_effects(1, levels, d, r, f);
  ASSERT_EQ(ee.size(), static_cast<size_t>(r * d));
  for (std::int64_t t = 0; t < r; ++t) {
    EXPECT_NEAR(ee[static_cast<size_t>(t * d + 0)], 3, 1e-12);
    EXPECT_NEAR(ee[static_cast<size_t>(t * d + 1)], -4, 1e-12);
    EXPECT_NEAR(ee[static_cast<size_t>(t * d + 2)], 0.5, 1e-12);
  }
}

}  // namespace
}  // namespace softpinch::studies
