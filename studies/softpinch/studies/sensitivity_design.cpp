#include "softpinch/studies/sensitivity_design.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "softpinch/enum_names.hpp"
#include "softpinch/studies/sampling.hpp"

namespace softpinch::studies {

namespace {

constexpr Named<SensitivityMethod> kSensitivityMethodNames[] = {
    {SensitivityMethod::none, "none"}, {SensitivityMethod::sobol, "sobol"}, {SensitivityMethod::morris, "morris"}};

// The keys of trajectory t's draws: its levels (uniform01 under the first, dims 0 … d−1)
// and its order (a permutation under the second); distinct from the seed's other uses.
std::uint64_t morris_level_key(std::uint64_t seed) { return splitmix64(seed ^ 0x4D6F727269734C76ull); }
std::uint64_t morris_order_key(std::uint64_t seed, std::int64_t t) {
  return splitmix64(splitmix64(seed ^ 0x4D6F727269734F72ull) + static_cast<std::uint64_t>(t));
}

void check_inputs(int inputs) {
  if (inputs < 1) throw std::invalid_argument("sensitivity design: at least one input");
}

}  // namespace

std::string_view sensitivity_method_name(SensitivityMethod m) { return name_in(kSensitivityMethodNames, m); }

std::int64_t sobol_run_count(std::int64_t base_rows, int inputs) { return base_rows * (inputs + 2); }

SobolRun sobol_run(std::int64_t sample, int inputs) {
  check_inputs(inputs);
  return {sample / (inputs + 2), static_cast<int>(sample % (inputs + 2))};
}

void sobol_run_coordinates(std::uint64_t seed, std::int64_t sample, int inputs, std::span<double> u) {
  if (inputs > kMaxSobolSensitivityInputs || static_cast<int>(u.size()) != inputs)
    throw std::invalid_argument("sobol_run_coordinates: d inputs, at most kMaxSobolSensitivityInputs");
  const SobolRun run = sobol_run(sample, inputs);
  const auto j = static_cast<std::uint64_t>(run.base);
  // The design's size matters to the Latin hypercube only; a Sobol' point is one of a sequence.
  auto coordinate = [&](int dim) { return design_coordinate(DesignMethod::sobol, seed, j, j + 1, dim); };
  for (int i = 0; i < inputs; ++i) {
    const bool from_b = run.block == kSobolBlockB || run.block == 2 + i;
    u[static_cast<size_t>(i)] = coordinate(from_b ? inputs + i : i);
  }
}

std::int64_t morris_run_count(std::int64_t trajectories, int inputs) { return trajectories * (inputs + 1); }

double morris_delta(int levels) { return levels / (2.0 * (levels - 1)); }

MorrisTrajectory morris_trajectory(std::uint64_t seed, int levels, int inputs, std::int64_t t) {
  check_inputs(inputs);
  if (levels < 2 || levels % 2 != 0) throw std::invalid_argument("morris: an even number of levels >= 2");
  MorrisTrajectory tr;
  tr.base_level.resize(static_cast<size_t>(inputs));
  tr.order.resize(static_cast<size_t>(inputs));
  const std::uint64_t level_key = morris_level_key(seed), order_key = morris_order_key(seed, t);
  for (int i = 0; i < inputs; ++i) {
    // floor(u p) with u in (0, 1): each level with probability 1/p (to 2^-53).
    const double u = uniform01(level_key, static_cast<std::uint64_t>(t), static_cast<std::uint32_t>(i));
    tr.base_level[static_cast<size_t>(i)] = std::min(levels - 1, static_cast<int>(u * levels));
    tr.order[static_cast<size_t>(i)] = static_cast<int>(
        permute_index(static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(inputs), order_key));
  }
  return tr;
}

MorrisRun morris_run(std::uint64_t seed, int levels, std::int64_t sample, int inputs) {
  check_inputs(inputs);
  MorrisRun run;
  run.trajectory = sample / (inputs + 1);
  run.step = static_cast<int>(sample % (inputs + 1));
  if (run.step > 0) run.input = morris_trajectory(seed, levels, inputs, run.trajectory).order[run.step - 1];
  return run;
}

void morris_run_coordinates(std::uint64_t seed, int levels, std::int64_t sample, int inputs, std::span<double> u) {
  if (static_cast<int>(u.size()) != inputs) throw std::invalid_argument("morris_run_coordinates: d coordinates");
  const std::int64_t t = sample / (inputs + 1);
  const int step = static_cast<int>(sample % (inputs + 1));
  const MorrisTrajectory tr = morris_trajectory(seed, levels, inputs, t);
  std::vector<int> level = tr.base_level;
  const int half = levels / 2;  // Δ in levels
  for (int s = 0; s < step; ++s) {
    int& l = level[static_cast<size_t>(tr.order[static_cast<size_t>(s)])];
    l += l < half ? half : -half;
  }
  for (int i = 0; i < inputs; ++i) u[static_cast<size_t>(i)] = level[static_cast<size_t>(i)] / double(levels - 1);
}

std::vector<double> morris_elementary_effects(std::uint64_t seed, int levels, int inputs, std::int64_t trajectories,
                                              std::span<const double> f) {
  if (static_cast<std::int64_t>(f.size()) != morris_run_count(trajectories, inputs))
    throw std::invalid_argument("morris_elementary_effects: r (d + 1) values");
  const auto d = static_cast<size_t>(inputs);
  const double delta = morris_delta(levels);
  const int half = levels / 2;
  std::vector<double> ee(static_cast<size_t>(trajectories) * d, std::numeric_limits<double>::quiet_NaN());
  for (std::int64_t t = 0; t < trajectories; ++t) {
    const MorrisTrajectory tr = morris_trajectory(seed, levels, inputs, t);
    const double* ft = f.data() + t * (inputs + 1);
    for (size_t s = 0; s < d; ++s) {
      const int i = tr.order[s];
      // The input moves up from the lower half of the levels, down from the upper.
      const double step = tr.base_level[static_cast<size_t>(i)] < half ? delta : -delta;
      ee[static_cast<size_t>(t) * d + static_cast<size_t>(i)] = (ft[s + 1] - ft[s]) / step;
    }
  }
  return ee;
}

}  // namespace softpinch::studies
