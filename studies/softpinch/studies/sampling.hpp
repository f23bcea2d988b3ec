// Random and quasi-random designs whose every point is a pure function of (seed, index):
// a counter-based generator, not one sequential stream, so a study's sample i has the same
// inputs whatever the number of threads, the order of evaluation, or the subset run.
//
// - Monte Carlo: coordinate d of point r is uniform01(seed, r, d) (Philox4x32-10).
// - Latin hypercube: (π_d(r) + u) / N with π_d a keyed bijection of [0, N) (a Feistel
//   network with cycle walking) and u = uniform01(seed, r, d): one point per stratum of
//   every coordinate, without storing a permutation.
// - Scrambled Sobol: the Sobol point r (Joe–Kuo direction numbers, r computed directly, not
//   by Gray-code recursion) under a keyed nested-uniform (Owen) scramble of its bits; the
//   first 2^m points of every coordinate fall one in each interval [j/2^m, (j+1)/2^m).
#pragma once

#include <cstdint>
#include <string_view>

namespace softpinch::studies {

// The splitmix64 finaliser (Steele, Lea & Flood, OOPSLA'14): a bijection of 64-bit words
// with full avalanche; the Feistel network's round function.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// splitmix64's output for state x: the golden-ratio increment, then the finaliser. The one
// hash that derives a draw's key from a seed (grid points, the bootstrap, Morris' trajectories).
constexpr std::uint64_t splitmix64(std::uint64_t x) { return mix64(x + 0x9E3779B97F4A7C15ull); }

// Philox4x32-10 (Salmon et al., SC'11): 4 × 32 output bits from a 128-bit counter and a
// 64-bit key.
struct Philox4x32 {
  std::uint32_t out[4];
  Philox4x32(std::uint64_t key, std::uint64_t counter_hi, std::uint64_t counter_lo);
};

// In (0, 1), 53 random bits: never exactly 0 or 1.
double uniform01(std::uint64_t seed, std::uint64_t index, std::uint32_t dim);

// A bijection of [0, n) chosen by seed; n ≥ 1.
std::uint64_t permute_index(std::uint64_t i, std::uint64_t n, std::uint64_t seed);

enum class DesignMethod { monte_carlo, latin_hypercube, sobol };
std::string_view design_method_name(DesignMethod m);  // "monte-carlo", "latin-hypercube", "sobol"

inline constexpr int kMaxSobolDimensions = 21;  // coordinates the shipped direction numbers cover

// Coordinate d (0-based) of point r (0-based) of an n-point design, in (0, 1).
// For sobol, d < kMaxSobolDimensions.
double design_coordinate(DesignMethod method, std::uint64_t seed, std::uint64_t r, std::uint64_t n, int d);

// The raw (unscrambled) Sobol coordinate, in [0, 1); exposed for the tests.
double sobol_coordinate(std::uint64_t r, int d);

// Φ⁻¹(p) for p in (0, 1), to about 1e-15 relative (Acklam's rational start, refined).
double normal_quantile(double p);

bool is_power_of_two(std::uint64_t n);

}  // namespace softpinch::studies
