// The design's numbers (study_design.cpp): sample i's inputs a pure function of (study, i),
// the grid's order, the distributions of the random inputs, and the sample's scenario.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "study_files.hpp"

#include "softpinch/studies/study_design.hpp"

namespace {

using namespace softpinch::studies;
using softpinch::io::Scenario;
using softpinch::test::kSmallStudy;
using softpinch::test::write_study;

TEST(StudyDesign, RandomInputsArePureFunctionsOfTheIndex) {
  const StudyDesign d = load_study(write_study("small", kSmallStudy).string());
  EXPECT_EQ(d.sample_count(), 12);
  SampleInputs a, b;
  for (std::int64_t i : {11, 0, 5, 11, 3}) {
    sample_inputs(d, i, a);
    sample_inputs(d, i, b);
    EXPECT_EQ(a.values, b.values);
    EXPECT_GT(a.values[2], -6e-3);
    EXPECT_LT(a.values[2], -4e-3);
  }
  // Latin hypercube within one grid point: one draw in each third of (low, high).
  std::vector<int> strata;
  for (std::int64_t r = 0; r < 3; ++r) {
    sample_inputs(d, 3 + r, a);
    strata.push_back(static_cast<int>((a.values[2] + 6e-3) / (2e-3 / 3)));
  }
  std::sort(strata.begin(), strata.end());
  EXPECT_EQ(strata, (std::vector<int>{0, 1, 2}));
  // Another seed, other draws; the design hash says so.
  std::string other = kSmallStudy;
  other.replace(other.find("seed = 7"), 8, "seed = 8");
  const StudyDesign d2 = load_study(write_study("small_seed8", other).string());
  sample_inputs(d2, 3, b);
  sample_inputs(d, 3, a);
  EXPECT_NE(a.values[2], b.values[2]);
  EXPECT_NE(design_hash(d), design_hash(d2));
  EXPECT_EQ(design_hash(d), design_hash(load_study(write_study("small_copy", kSmallStudy).string())));
}

// The last axis varies fastest: grid point g = ((i0 · n1) + i1) · n2 + i2.
TEST(StudyDesign, GridPointsVaryTheLastAxisFastest) {
  const StudyDesign d = load_study(write_study("grid3", R"(
[[axis]]
name = "c_phi"
values = [1e-4, 2e-4]
[[axis]]
name = "spin_rate0"
values = [0.0, 1.0, 2.0]
[[axis]]
name = "k1"
tied = ["k2"]
values = [1e5, 2e5]
)").string());
  ASSERT_EQ(d.grid_points(), 12);
  for (std::int64_t g = 0; g < 12; ++g) {
    const std::vector<double> v = grid_values(d, g);
    EXPECT_EQ(v[0], d.axes[0].values[static_cast<size_t>(g / 6)]);
    EXPECT_EQ(v[1], d.axes[1].values[static_cast<size_t>(g / 2 % 3)]);
    EXPECT_EQ(v[2], d.axes[2].values[static_cast<size_t>(g % 2)]);
  }
}

TEST(StudyDesign, RandomInputDistributionsMapTheUnitInterval) {
  RandomInput u{"x", {}, Distribution::uniform, 2, 6};
  EXPECT_DOUBLE_EQ(u.value(0.25), 3);
  RandomInput lu{"x", {}, Distribution::log_uniform, 1e-4, 1e-2};
  EXPECT_NEAR(lu.value(0.5), 1e-3, 1e-15);  // the geometric mid-point
  EXPECT_NEAR(lu.value(0.25), std::pow(10.0, -3.5), 1e-16);
  RandomInput n{"x", {}, Distribution::normal, 5, 2};
  EXPECT_DOUBLE_EQ(n.value(0.5), 5);  // the median is the mean
  EXPECT_NEAR(n.value(0.8413447460685429), 7, 1e-9);  // Φ(1): one sd above
}

// The sample's scenario takes every input, and every tie the same value.
TEST(StudyDesign, SampleScenarioAppliesInputsAndTies) {
  const StudyDesign d = load_study(write_study("ties", R"(
[[axis]]
name = "c_phi"
values = [3e-4]
[random]
samples = 2
seed = 3
[[random.input]]
name = "k1"
tied = ["k2"]
low = 1e5
high = 2e5
)").string());
  for (std::int64_t i = 0; i < d.sample_count(); ++i) {
    SampleInputs in;
    sample_inputs(d, i, in);
    ASSERT_EQ(in.values.size(), 2u);
    const Scenario s = sample_scenario(d, in);
    EXPECT_EQ(s.params.c_phi, 3e-4);
    EXPECT_EQ(s.params.k1, in.values[1]);
    EXPECT_EQ(s.params.k2, in.values[1]);
    EXPECT_GT(s.params.k1, 1e5);
    EXPECT_LT(s.params.k1, 2e5);
  }
}

}  // namespace
