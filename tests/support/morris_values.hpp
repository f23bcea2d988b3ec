// A function's values over a Morris design, in the design's run order: what the Morris tests
// feed to morris_elementary_effects (test_sensitivity_design: a linear function's slopes;
// test_sensitivity_indices: a known ranking, a trajectory with a missing value).
#pragma once

#include <cstdint>
#include <vector>

#include "softpinch/studies/sensitivity_design.hpp"

namespace softpinch::test {

// F(u) at each run of the design of SEED, LEVELS levels, D inputs and R trajectories.
template <class F>
std::vector<double> morris_values(std::uint64_t seed, int levels, int d, std::int64_t r, F&& f) {
  std::vector<double> values, u(static_cast<size_t>(d));
  for (std::int64_t i = 0; i < studies::morris_run_count(r, d); ++i) {
    studies::morris_run_coordinates(seed, levels, i, d, u);
    values.push_back(f(u));
  }
  return values;
}

}  // namespace softpinch::test
