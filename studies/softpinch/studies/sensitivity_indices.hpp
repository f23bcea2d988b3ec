// The estimators of a global sensitivity analysis and their bootstrap intervals, on plain
// arrays of output values (docs/sensitivity.md states the formulas; sensitivity_design.hpp
// says where each value's run sits in the unit cube).
//
// Sobol', per output over the base rows j it uses (those whose f_A,j, f_B,j and every
// f_ABi,j are finite), with the output centred by c, the mean of f_A and f_B over those rows
// (the first-order estimator is not shift-invariant; centring drops a pure-noise term):
//   V    = mean over the 2n values of f_A, f_B of (f − c)² − (mean of (f − c))²
//   S_i  = mean_j((f_B,j − c)(f_ABi,j − f_A,j)) / V          (Saltelli et al. 2010)
//   S_Ti = mean_j((f_A,j − f_ABi,j)²) / (2V)                 (Jansen 1999)
// Morris, per output over the trajectories it uses (every elementary effect finite):
//   μ_i = mean EE_i,   μ*_i = mean |EE_i|,   σ_i = standard deviation of EE_i (divisor r − 1).
//
// Intervals are bootstrap percentile intervals over the base rows (trajectories). Sobol':
// the Poisson bootstrap, resample b weighting row j by w_bj ~ Poisson(1); Morris: r draws
// with replacement. Every draw is counter-based, a function of (seed, b, j) alone, so the
// intervals are the same for any thread count and any order of evaluation.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace softpinch::studies {

inline constexpr double kNoIndex = std::numeric_limits<double>::quiet_NaN();

struct BootstrapOptions {
  std::int64_t resamples = 1000;  // B; 0: no intervals
  double confidence = 0.95;       // in (0, 1)
  std::uint64_t seed = 0;
  int threads = 1;                // results do not depend on it
};

struct Interval {
  double low = kNoIndex, high = kNoIndex;
};

// The percentile interval of VALUES at CONFIDENCE (non-finite values left out; linear
// interpolation between order statistics). NaNs when no value is finite.
Interval percentile_interval(std::vector<double> values, double confidence);

// ---- Sobol' ----------------------------------------------------------------------------

// One output's values over N base rows and d inputs (NaN where missing).
struct SobolOutputValues {
  std::vector<double> f_A, f_B;  // N
  std::vector<double> f_AB;      // d × N: f_AB[i N + j] is row j of AB_i
};

struct SobolInputIndices {
  double S1 = kNoIndex, ST = kNoIndex;  // NaN when V = 0 or no row is used
  Interval S1_ci, ST_ci;
};

struct SobolOutputIndices {
  std::int64_t n_used = 0;
  double variance = kNoIndex;
  std::vector<SobolInputIndices> inputs;  // d
};

// The indices of every output, one bootstrap for all (the same resamples of the base rows).
// Throws std::invalid_argument when the arrays' sizes do not match N and d.
std::vector<SobolOutputIndices> sobol_indices(std::span<const SobolOutputValues> outputs, int inputs,
                                              const BootstrapOptions& bootstrap);

// ---- Morris ----------------------------------------------------------------------------

struct MorrisInputIndices {
  double mu = kNoIndex, mu_star = kNoIndex, sigma = kNoIndex;
  Interval mu_star_ci;
};

struct MorrisOutputIndices {
  std::int64_t n_used = 0;  // trajectories
  std::vector<MorrisInputIndices> inputs;
};

// EFFECTS: one output's r × d elementary effects (morris_elementary_effects), NaN where missing.
MorrisOutputIndices morris_indices(std::span<const double> effects, int inputs, const BootstrapOptions& bootstrap);

}  // namespace softpinch::studies
