#include "softpinch/studies/sampling.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "softpinch/enum_names.hpp"

namespace softpinch::studies {

namespace {

// ---------------------------------------------------------------------------------------------
// Philox4x32-10 constants (Salmon et al. 2011): the two round multipliers and the Weyl
// increments of the key schedule (golden ratio and √3 − 1, as 32-bit fractions).
constexpr std::uint32_t kPhiloxM0 = 0xD2511F53u;
constexpr std::uint32_t kPhiloxM1 = 0xCD9E8D57u;
constexpr std::uint32_t kPhiloxW0 = 0x9E3779B9u;
constexpr std::uint32_t kPhiloxW1 = 0xBB67AE85u;
constexpr int kPhiloxRounds = 10;

// Every random quantity of the designs is one Philox block under the study's seed as key; the
// counter's top 32 bits name what the block is for, so the streams never overlap: block
// (domain, dim, index) for the uniforms, (domain, dim, 0) for per-coordinate keys.
enum Domain : std::uint64_t {
  kDomainUniform = 0,      // uniform01(seed, index, dim)
  kDomainLhsKey = 1,       // the permutation of coordinate d of a Latin hypercube
  kDomainSobolKey = 2,     // the Owen scramble of coordinate d
  kDomainSobolOffset = 3,  // the sub-2^-32 position of point r inside its cell
};

Philox4x32 block(std::uint64_t seed, Domain domain, std::uint32_t dim, std::uint64_t index) {
  return Philox4x32(seed, (static_cast<std::uint64_t>(domain) << 32) | dim, index);
}

std::uint64_t low64(const Philox4x32& b) {
  return (static_cast<std::uint64_t>(b.out[1]) << 32) | b.out[0];
}

// ---------------------------------------------------------------------------------------------
// The Feistel network of permute_index. Its round function is a keyed 64-bit mixer (the
// splitmix64 finaliser, a bijection with full avalanche), cheap enough to run some 16 times
// per call; eight rounds make the permutations of different keys look unrelated.
constexpr int kFeistelRounds = 8;

constexpr std::uint64_t low_mask(int w) { return w == 0 ? 0 : (~std::uint64_t{0} >> (64 - w)); }

// One pass of the network over [0, 2^bits). The halves may differ in width by one bit (bits
// odd): each round maps (L, R) → (R, L ⊕ F(R)), so the widths swap from round to round and
// every round, hence the whole network, is invertible.
std::uint64_t feistel(std::uint64_t x, int bits, const std::array<std::uint64_t, kFeistelRounds>& keys) {
  int lo_w = bits / 2;
  int hi_w = bits - lo_w;
  for (const std::uint64_t key : keys) {
    const std::uint64_t right = x & low_mask(lo_w);
    const std::uint64_t left = x >> lo_w;
    const std::uint64_t f = mix64(right ^ key) & low_mask(hi_w);
    x = (right << hi_w) | (left ^ f);
    std::swap(lo_w, hi_w);
  }
  return x;
}

// ---------------------------------------------------------------------------------------------
// Sobol direction numbers: Joe & Kuo, new-joe-kuo-6.21201, dimensions 2..21 (dimension 1,
// the van der Corput sequence, has all m_k = 1). Each row: degree s of the primitive
// polynomial, its inner coefficients a (bits a_1 … a_{s−1}, most significant first) and the
// initial m_1 … m_s.
struct JoeKuoRow {
  int s;
  std::uint32_t a;
  std::array<std::uint32_t, 7> m;
};

constexpr std::array<JoeKuoRow, kMaxSobolDimensions - 1> kJoeKuo = {{
    {1, 0, {1}},                             // d = 2
    {2, 1, {1, 3}},                          // d = 3
    {3, 1, {1, 3, 1}},                       // d = 4
    {3, 2, {1, 1, 1}},                       // d = 5
    {4, 1, {1, 1, 3, 3}},                    // d = 6
    {4, 4, {1, 3, 5, 13}},                   // d = 7
    {5, 2, {1, 1, 5, 5, 17}},                // d = 8
    {5, 4, {1, 1, 5, 5, 5}},                 // d = 9
    {5, 7, {1, 1, 7, 11, 19}},               // d = 10
    {5, 11, {1, 1, 5, 1, 1}},                // d = 11
    {5, 13, {1, 1, 1, 3, 11}},               // d = 12
    {5, 14, {1, 3, 5, 5, 31}},               // d = 13
    {6, 1, {1, 3, 3, 9, 7, 49}},             // d = 14
    {6, 13, {1, 1, 1, 15, 21, 21}},          // d = 15
    {6, 16, {1, 3, 1, 13, 27, 49}},          // d = 16
    {6, 19, {1, 1, 1, 15, 7, 5}},            // d = 17
    {6, 22, {1, 3, 1, 15, 13, 25}},          // d = 18
    {6, 25, {1, 1, 5, 5, 19, 61}},           // d = 19
    {7, 1, {1, 3, 7, 11, 23, 15, 103}},      // d = 20
    {7, 4, {1, 3, 7, 13, 13, 15, 69}},       // d = 21
}};

// A mistyped entry would silently spoil the net property of one coordinate: m_k must be odd
// and below 2^k, a must fit in s − 1 bits, and the unused m slots must be empty.
constexpr bool joe_kuo_table_is_well_formed() {
  for (const JoeKuoRow& row : kJoeKuo) {
    if (row.s < 1 || row.s > 7 || row.a >= (1u << (row.s - 1))) return false;
    for (int k = 0; k < 7; ++k) {
      const std::uint32_t m = row.m[k];
      if (k < row.s && (m % 2 == 0 || m >= (1u << (k + 1)))) return false;
      if (k >= row.s && m != 0) return false;
    }
  }
  return true;
}
static_assert(joe_kuo_table_is_well_formed(), "Joe-Kuo direction numbers: an entry is mistyped");

constexpr int kSobolBits = 32;
using DirectionTable = std::array<std::array<std::uint32_t, kSobolBits>, kMaxSobolDimensions>;

// v_k = m_k · 2^(32−k), with m_k past the initial ones from the polynomial's recurrence
// m_k = 2a_1 m_{k−1} ⊕ 4a_2 m_{k−2} ⊕ … ⊕ 2^s m_{k−s} ⊕ m_{k−s}, written on the v directly.
constexpr DirectionTable make_directions() {
  DirectionTable v{};
  for (int k = 0; k < kSobolBits; ++k) v[0][k] = 1u << (kSobolBits - 1 - k);
  for (int d = 1; d < kMaxSobolDimensions; ++d) {
    const JoeKuoRow& row = kJoeKuo[d - 1];
    const int s = row.s;
    for (int k = 0; k < kSobolBits; ++k) {
      if (k < s) {
        v[d][k] = row.m[k] << (kSobolBits - 1 - k);
        continue;
      }
      std::uint32_t x = v[d][k - s] ^ (v[d][k - s] >> s);
      for (int l = 1; l < s; ++l)
        if ((row.a >> (s - 1 - l)) & 1u) x ^= v[d][k - l];
      v[d][k] = x;
    }
  }
  return v;
}

constexpr DirectionTable kDirections = make_directions();

std::uint32_t sobol_bits(std::uint32_t r, int d) {
  std::uint32_t x = 0;
  for (; r != 0; r &= r - 1) x ^= kDirections[d][std::countr_zero(r)];
  return x;
}

constexpr std::uint32_t reverse_bits(std::uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4);
  x = ((x >> 8) & 0x00FF00FFu) | ((x & 0x00FF00FFu) << 8);
  return (x >> 16) | (x << 16);
}

// The Laine–Karras construction with Vegdahl's improved constants, on the bit-reversed value:
// adding a key and x ⊕= x·even (or x ·= odd) each change bit k only by a function of the
// bits below it, so after reversal digit k of the point is flipped by a function of the
// digits before it — a nested (Owen) scramble, a bijection of each dyadic interval's halves.
constexpr std::uint32_t owen_hash_reversed(std::uint32_t x, std::uint32_t key) {
  x ^= x * 0x3D20ADEAu;
  x += key;
  x *= (key >> 16) | 1u;
  x ^= x * 0x05526C56u;
  x ^= x * 0x53A22864u;
  return x;
}

// Two passes under independent 32-bit keys: a composition of nested scrambles is a nested
// scramble, and 64 key bits keep the scrambles of different seeds from repeating.
std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t key0, std::uint32_t key1) {
  return reverse_bits(owen_hash_reversed(owen_hash_reversed(reverse_bits(x), key0), key1));
}

// ---------------------------------------------------------------------------------------------
std::uint32_t checked_dim(int d) {
  if (d < 0) throw std::out_of_range("design_coordinate: negative coordinate index");
  return static_cast<std::uint32_t>(d);
}

std::uint32_t checked_sobol_index(std::uint64_t r, int d) {
  if (d < 0 || d >= kMaxSobolDimensions)
    throw std::out_of_range("sobol: coordinate index beyond the shipped direction numbers");
  if (r > std::numeric_limits<std::uint32_t>::max())
    throw std::out_of_range("sobol: more than 2^32 points");
  return static_cast<std::uint32_t>(r);
}

// (j + u)/n for stratum j of n, kept in [j/n, (j+1)/n) exactly despite rounding: the quotient
// can round onto the stratum's upper edge (u near 1, or j + u rounding up to j + 1). The fma
// gives the sign of x·n − j exactly, so the test is exact; at most a step or two is needed.
double in_stratum(std::uint64_t j, std::uint64_t n, double u) {
  const double dn = static_cast<double>(n);
  const double lo = static_cast<double>(j);
  const double hi = lo + 1.0;
  double x = (lo + u) / dn;
  while (std::fma(x, dn, -hi) >= 0.0) x = std::nextafter(x, 0.0);
  while (std::fma(x, dn, -lo) < 0.0) x = std::nextafter(x, 1.0);
  // j = 0 with a tiny u could in principle round to 0; the stratum's interior is not empty.
  if (x <= 0.0) x = std::numeric_limits<double>::denorm_min();
  return x;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The counter's four words are (counter_lo low, counter_lo high, counter_hi low, counter_hi
// high) and the key's two words (key low, key high): the order of the Random123 reference,
// so its known-answer vectors apply word for word.
Philox4x32::Philox4x32(std::uint64_t key, std::uint64_t counter_hi, std::uint64_t counter_lo) {
  std::uint32_t c0 = static_cast<std::uint32_t>(counter_lo);
  std::uint32_t c1 = static_cast<std::uint32_t>(counter_lo >> 32);
  std::uint32_t c2 = static_cast<std::uint32_t>(counter_hi);
  std::uint32_t c3 = static_cast<std::uint32_t>(counter_hi >> 32);
  std::uint32_t k0 = static_cast<std::uint32_t>(key);
  std::uint32_t k1 = static_cast<std::uint32_t>(key >> 32);
  for (int round = 0; round < kPhiloxRounds; ++round) {
    if (round > 0) {  // the key schedule advances between rounds, not before the first
      k0 += kPhiloxW0;
      k1 += kPhiloxW1;
    }
    const std::uint64_t p0 = static_cast<std::uint64_t>(kPhiloxM0) * c0;
    const std::uint64_t p1 = static_cast<std::uint64_t>(kPhiloxM1) * c2;
    const auto hi0 = static_cast<std::uint32_t>(p0 >> 32), lo0 = static_cast<std::uint32_t>(p0);
    const auto hi1 = static_cast<std::uint32_t>(p1 >> 32), lo1 = static_cast<std::uint32_t>(p1);
    c0 = hi1 ^ c1 ^ k0;
    c1 = lo1;
    c2 = hi0 ^ c3 ^ k1;
    c3 = lo0;
  }
  out[0] = c0;
  out[1] = c1;
  out[2] = c2;
  out[3] = c3;
}

// b · 2^-53 for the top 53 of 64 random bits is exact and below 1; only b = 0 would land on
// 0, and it is sent to 2^-54, the middle of its cell (probability 2^-53, no visible bias).
double uniform01(std::uint64_t seed, std::uint64_t index, std::uint32_t dim) {
  const std::uint64_t b = low64(block(seed, kDomainUniform, dim, index)) >> 11;
  return b == 0 ? 0x1p-54 : static_cast<double>(b) * 0x1p-53;
}

// Cycle walking: the network permutes [0, 2^bits) with 2^bits < 2n, and re-applying it until
// the value falls back into [0, n) follows i's cycle, so the result is a bijection of [0, n)
// (fewer than two passes on average) and needs no table.
std::uint64_t permute_index(std::uint64_t i, std::uint64_t n, std::uint64_t seed) {
  if (n <= 1) return 0;
  if (i >= n) i %= n;  // outside the domain: walking from there might never come back
  const int bits = std::bit_width(n - 1);
  std::array<std::uint64_t, kFeistelRounds> keys{};
  for (int k = 0; k < kFeistelRounds; ++k)
    keys[k] = mix64(seed + static_cast<std::uint64_t>(k + 1) * 0x9E3779B97F4A7C15ull);
  do {
    i = feistel(i, bits, keys);
  } while (i >= n);
  return i;
}

constexpr Named<DesignMethod> kDesignMethodNames[] = {
    {DesignMethod::monte_carlo, "monte-carlo"}, {DesignMethod::latin_hypercube, "latin-hypercube"},
    {DesignMethod::sobol, "sobol"}};

std::string_view design_method_name(DesignMethod m) { return name_in(kDesignMethodNames, m); }

double sobol_coordinate(std::uint64_t r, int d) {
  return static_cast<double>(sobol_bits(checked_sobol_index(r, d), d)) * 0x1p-32;
}

// n matters to the Latin hypercube only: Monte Carlo and Sobol points do not depend on how
// many are drawn (Sobol's balance is best when n is a power of two, which the caller checks).
double design_coordinate(DesignMethod method, std::uint64_t seed, std::uint64_t r, std::uint64_t n, int d) {
  switch (method) {
    case DesignMethod::monte_carlo: return uniform01(seed, r, checked_dim(d));
    case DesignMethod::latin_hypercube: {
      const std::uint32_t dim = checked_dim(d);
      if (r >= n) throw std::out_of_range("latin hypercube: point index r must be below n");
      const std::uint64_t j = permute_index(r, n, low64(block(seed, kDomainLhsKey, dim, 0)));
      return in_stratum(j, n, uniform01(seed, r, dim));
    }
    case DesignMethod::sobol: {
      const std::uint32_t r32 = checked_sobol_index(r, d);
      const auto dim = static_cast<std::uint32_t>(d);
      const Philox4x32 key = block(seed, kDomainSobolKey, dim, 0);
      const std::uint32_t y = owen_scramble(sobol_bits(r32, d), key.out[0], key.out[1]);
      // The 32 scrambled digits fix the point's cell of width 2^-32; the 21 bits below are
      // random (what a nested scramble does to the digits past 32, since distinct points
      // r < 2^32 lie in distinct cells), with the last set to 1 so the 53-bit value is odd:
      // never 0, never 1, and every stratification of the first 32 digits is kept.
      const std::uint32_t low = block(seed, kDomainSobolOffset, dim, r).out[0];
      const std::uint64_t b = (static_cast<std::uint64_t>(y) << 21) | (low & 0x1FFFFFu) | 1u;
      return static_cast<double>(b) * 0x1p-53;
    }
  }
  throw std::invalid_argument("design_coordinate: unknown design method");
}

// Acklam's rational approximation (relative error < 1.15e-9) followed by one Halley step on
// Φ(x) − p, which triples the number of correct digits: the result is as good as erfc. The
// work is done on the lower half, q = min(p, 1 − p) (1 − p is exact for p ≥ 1/2), so that
// Φ(x) − q never cancels and the upper tail keeps its relative accuracy in 1 − p.
double normal_quantile(double p) {
  if (!(p > 0.0 && p < 1.0)) {
    if (p == 0.0) return -std::numeric_limits<double>::infinity();
    if (p == 1.0) return std::numeric_limits<double>::infinity();
    return std::numeric_limits<double>::quiet_NaN();
  }
  constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                          1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                          6.680131188771972e+01,  -1.328068155288572e+01};
  constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                          -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                          3.754408661907416e+00};
  constexpr double p_low = 0.02425;

  const bool upper = p > 0.5;
  const double q = upper ? 1.0 - p : p;  // in (0, 1/2]
  double x;
  if (q < p_low) {  // tail: rational in √(−2 ln q)
    const double t = std::sqrt(-2.0 * std::log(q));
    x = (((((c[0] * t + c[1]) * t + c[2]) * t + c[3]) * t + c[4]) * t + c[5]) /
        ((((d[0] * t + d[1]) * t + d[2]) * t + d[3]) * t + 1.0);
  } else {  // central region: rational in (q − 1/2)²
    const double s = q - 0.5;
    const double t = s * s;
    x = (((((a[0] * t + a[1]) * t + a[2]) * t + a[3]) * t + a[4]) * t + a[5]) * s /
        (((((b[0] * t + b[1]) * t + b[2]) * t + b[3]) * t + b[4]) * t + 1.0);
  }
  // Halley: with e = Φ(x) − q and u = e/φ(x), x ← x − u/(1 + x u/2). For q near the
  // smallest doubles φ(x) underflows (u not finite); the start is then kept as it is.
  const double e = 0.5 * std::erfc(-x / std::numbers::sqrt2) - q;
  const double u = e * std::sqrt(2.0 * std::numbers::pi) * std::exp(0.5 * x * x);
  if (std::isfinite(u)) x -= u / (1.0 + 0.5 * x * u);
  return upper ? -x : x;
}

bool is_power_of_two(std::uint64_t n) { return std::has_single_bit(n); }

}  // namespace softpinch::studies
