// The sample matrices of a global sensitivity analysis, as pure functions of (seed, sample):
// where each run of a Sobol' or Morris design sits in the unit cube of its d inputs, and the
// elementary effects of Morris trajectories (docs/sensitivity.md has the method).
//
// Sobol' (Saltelli's scheme). N base rows; row j of A is coordinates 0 … d−1 and row j of B
// coordinates d … 2d−1 of point j of the 2d-dimensional scrambled Sobol' design of the seed
// (sampling.hpp); AB_i is A with column i taken from B. Base row j owns d + 2 consecutive
// samples, j(d + 2) + b: b = 0 is A_j, b = 1 is B_j, b = 2 + i is AB_i,j.
//
// Morris. r trajectories of d + 1 points on the grid of p levels {0, 1/(p−1), …, 1} (p
// even), Δ = p / (2(p − 1)). Trajectory t owns samples t(d + 1) + s, s = 0 … d: point 0 is
// its base, each coordinate at a level drawn uniformly; step s moves input order_t(s − 1)
// by +Δ if its level is in the lower half, by −Δ otherwise, so every point stays on the
// grid and every input moves exactly once. The levels and the order (a keyed permutation)
// are counter-based draws of (seed, t).
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace softpinch::studies {

enum class SensitivityMethod { none, sobol, morris };
std::string_view sensitivity_method_name(SensitivityMethod m);  // "none", "sobol", "morris"

// 2d ≤ kMaxSobolDimensions (the shipped direction numbers).
inline constexpr int kMaxSobolSensitivityInputs = 10;

// ---- Sobol' ----------------------------------------------------------------------------

inline constexpr int kSobolBlockA = 0, kSobolBlockB = 1;  // then 2 + i for AB_i

struct SobolRun {
  std::int64_t base = 0;  // j
  int block = 0;          // kSobolBlockA, kSobolBlockB, or 2 + i for AB_i
};
std::int64_t sobol_run_count(std::int64_t base_rows, int inputs);  // N (d + 2)
SobolRun sobol_run(std::int64_t sample, int inputs);

// The unit-cube coordinates u (d of them, each in (0, 1)) of a sample.
void sobol_run_coordinates(std::uint64_t seed, std::int64_t sample, int inputs, std::span<double> u);

// ---- Morris ----------------------------------------------------------------------------

struct MorrisRun {
  std::int64_t trajectory = 0;
  int step = 0;   // 0 … d
  int input = -1; // the input step moved (−1 at step 0)
};
std::int64_t morris_run_count(std::int64_t trajectories, int inputs);  // r (d + 1)
double morris_delta(int levels);                                        // p / (2(p − 1))

// One trajectory: its base levels and the order in which its inputs move.
struct MorrisTrajectory {
  std::vector<int> base_level;  // d: levels in 0 … p−1
  std::vector<int> order;       // d: order[s − 1] moves at step s
};
MorrisTrajectory morris_trajectory(std::uint64_t seed, int levels, int inputs, std::int64_t t);
MorrisRun morris_run(std::uint64_t seed, int levels, std::int64_t sample, int inputs);

// The unit-cube coordinates u (d of them, each in [0, 1]) of a sample.
void morris_run_coordinates(std::uint64_t seed, int levels, std::int64_t sample, int inputs, std::span<double> u);

// The elementary effects EE_t,i = (f(x_s) − f(x_{s−1})) / (u_s,i − u_{s−1},i), i the input step
// s moves, in unit-cube units, of the r trajectories whose r(d + 1) values are F (in sample
// order; NaN where missing). Returns r × d, EE[t d + i]; NaN where either value is missing.
std::vector<double> morris_elementary_effects(std::uint64_t seed, int levels, int inputs, std::int64_t trajectories,
                                              std::span<const double> f);

}  // namespace softpinch::studies
