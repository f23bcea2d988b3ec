#include "softpinch/studies/sensitivity_indices.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "softpinch/studies/parallel_for.hpp"
#include "softpinch/studies/sampling.hpp"

namespace softpinch::studies {

namespace {

// The bootstrap's Philox key: apart from the design's own draws under the same seed.
std::uint64_t bootstrap_key(std::uint64_t seed) { return splitmix64(seed ^ 0x426F6F7473747270ull); }

// ---- Poisson(1) weights ------------------------------------------------------------------
// w = the least k with x < T_k for a uniform 32-bit x, T_k = round(2^32 F(k)), F the
// Poisson(1) distribution function: P(w = k) is p_k = e^-1 / k! to 2^-32. Computed once in
// plain double arithmetic (the same bits everywhere).
struct PoissonTable {
  static constexpr int kLevels = 16;  // F(15) = 1 − 2e-14: T_15 is 2^32
  std::array<std::uint64_t, kLevels> t{};
  PoissonTable() {
    constexpr double kInvE = 0.36787944117144233;  // e^-1
    double p = kInvE, f = 0;
    for (int k = 0; k < kLevels; ++k) {
      f += p;
      p /= (k + 1);
      t[static_cast<size_t>(k)] = std::min<std::uint64_t>(static_cast<std::uint64_t>(std::llround(std::ldexp(f, 32))),
                                                          std::uint64_t{1} << 32);
    }
    t[kLevels - 1] = std::uint64_t{1} << 32;
  }
  // Branch-free for w < 6 (all but 6e-4 of the draws).
  int operator()(std::uint32_t x) const {
    int k = (x >= t[0]) + (x >= t[1]) + (x >= t[2]) + (x >= t[3]) + (x >= t[4]) + (x >= t[5]);
    if (k == 6)
      while (x >= t[static_cast<size_t>(k)]) ++k;
    return k;
  }
};

const PoissonTable& poisson_table() {
  static const PoissonTable table;
  return table;
}

// Row j's weight in resample b: word j mod 4 of the Philox block (b, ⌊j / 4⌋).
struct Weights {
  std::uint64_t key;
  void block(std::int64_t b, std::int64_t j4, int out[4]) const {
    const Philox4x32 r(key, static_cast<std::uint64_t>(b), static_cast<std::uint64_t>(j4));
    const PoissonTable& pt = poisson_table();
    for (int k = 0; k < 4; ++k) out[k] = pt(r.out[k]);
  }
};

// ---- Sobol' sums -------------------------------------------------------------------------
// Every estimate, of the sample and of each resample, comes from weighted sums over the base
// rows of K = 4 + 2d terms per output: (f_A − c), (f_B − c), (f_A − c)² + (f_B − c)², 1,
// then per input (f_B − c)(f_ABi − f_A) and (f_A − f_ABi)². A row an output does not use has
// all of its terms 0. The terms of all outputs sit side by side in rows of K, made block by
// block as needed, so a resample's sums are one weighted pass over them.
constexpr int kFixedTerms = 4;
int terms_per_output(int d) { return kFixedTerms + 2 * d; }

SobolOutputIndices indices_from_sums(const double* s, int d) {
  SobolOutputIndices r;
  const double n = s[3];
  r.inputs.resize(static_cast<size_t>(d));
  if (!(n > 0)) return r;
  const double mean = (s[0] + s[1]) / (2 * n);
  const double v = s[2] / (2 * n) - mean * mean;
  r.variance = v;
  if (!(v > 0)) return r;
  for (int i = 0; i < d; ++i) {
    r.inputs[static_cast<size_t>(i)].S1 = s[kFixedTerms + 2 * i] / n / v;
    r.inputs[static_cast<size_t>(i)].ST = s[kFixedTerms + 2 * i + 1] / (2 * n) / v;
  }
  return r;
}

// acc[k] += Σ_{(row, w) in list} w · table[row][k], in list order, for k0 ≤ k < k0 + C: C
// columns held in registers across the rows.
template <int C>
inline __attribute__((always_inline)) void accumulate_columns(double* acc, const double* table, int K, int k0, const int* rows, const int* w, int count) {
  double a[C];
  for (int k = 0; k < C; ++k) a[k] = acc[k0 + k];
  for (int m = 0; m < count; ++m) {
    const double wm = w[m];
    const double* row = table + static_cast<std::ptrdiff_t>(rows[m]) * K + k0;
    for (int k = 0; k < C; ++k) a[k] += wm * row[k];
  }
  for (int k = 0; k < C; ++k) acc[k0 + k] = a[k];
}

// The same for every column: in chunks of 16, then 8, 4, 2 and 1. On x86-64 also compiled
// for AVX2 (chosen at run time): wider registers, each sum still in the same order and
// without fused multiply-adds, so the bits are those of the baseline build. Not under
// ThreadSanitizer: the clones' resolver runs while the program is loaded, before the TSan
// runtime is ready, and its instrumented code crashes there.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__SANITIZE_THREAD__)
__attribute__((target_clones("avx2", "default")))
#endif
void accumulate(double* acc, const double* table, int K, const int* rows, const int* w, int count) {
  int k0 = 0;
  for (; k0 + 16 <= K; k0 += 16) accumulate_columns<16>(acc, table, K, k0, rows, w, count);
  if (k0 + 8 <= K) accumulate_columns<8>(acc, table, K, k0, rows, w, count), k0 += 8;
  if (k0 + 4 <= K) accumulate_columns<4>(acc, table, K, k0, rows, w, count), k0 += 4;
  if (k0 + 2 <= K) accumulate_columns<2>(acc, table, K, k0, rows, w, count), k0 += 2;
  if (k0 < K) accumulate_columns<1>(acc, table, K, k0, rows, w, count);
}

}  // namespace

Interval percentile_interval(std::vector<double> values, double confidence) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }), values.end());
  Interval r;
  if (values.empty()) return r;
  std::sort(values.begin(), values.end());
  auto quantile = [&](double q) {
    const double h = q * static_cast<double>(values.size() - 1);
    const auto lo = static_cast<size_t>(std::floor(h));
    const size_t hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (h - static_cast<double>(lo)) * (values[hi] - values[lo]);
  };
  r.low = quantile((1 - confidence) / 2);
  r.high = quantile((1 + confidence) / 2);
  return r;
}

namespace {

// The rows' terms of every output side by side (terms_per_output each): which rows an
// output uses (all its values finite) and the centre c subtracted from its values.
struct SobolTerms {
  std::span<const SobolOutputValues> outputs;
  int d = 0, Ko = 0, K = 0;
  size_t N = 0, O = 0;
  std::vector<std::uint8_t> used;  // O × N
  std::vector<double> centre;      // O

  SobolTerms(std::span<const SobolOutputValues> out, int inputs)
      : outputs(out), d(inputs), Ko(terms_per_output(inputs)), K(Ko * static_cast<int>(out.size())),
        N(out.front().f_A.size()), O(out.size()), used(O * N), centre(O) {
    for (size_t o = 0; o < O; ++o) {
      const SobolOutputValues& v = outputs[o];
      double c = 0;
      std::int64_t n = 0;
      for (size_t j = 0; j < N; ++j) {
        bool ok = std::isfinite(v.f_A[j]) && std::isfinite(v.f_B[j]);
        for (int i = 0; i < d && ok; ++i) ok = std::isfinite(v.f_AB[static_cast<size_t>(i) * N + j]);
        used[o * N + j] = ok;
        if (ok) {
          c += v.f_A[j] + v.f_B[j];
          ++n;
        }
      }
      centre[o] = n > 0 ? c / (2.0 * static_cast<double>(n)) : 0.0;
    }
  }

  // Rows in blocks whose terms (some 200 KB) stay in cache while the resamples pass over them.
  size_t block_rows() const {
    return std::max<size_t>(16, (192 * 1024) / (static_cast<size_t>(K) * sizeof(double)) / 4 * 4);
  }

  // The terms of rows [j0, j1), row-major into T ((j1 − j0) × K).
  void fill(size_t j0, size_t j1, double* T) const {
    for (size_t j = j0; j < j1; ++j)
      for (size_t o = 0; o < O; ++o) {
        double* t = T + (j - j0) * static_cast<size_t>(K) + o * static_cast<size_t>(Ko);
        if (!used[o * N + j]) {
          std::fill(t, t + Ko, 0.0);
          continue;
        }
        const SobolOutputValues& v = outputs[o];
        const double a = v.f_A[j] - centre[o], b = v.f_B[j] - centre[o];
        t[0] = a;
        t[1] = b;
        t[2] = a * a + b * b;
        t[3] = 1;
        for (int i = 0; i < d; ++i) {
          const double ab = v.f_AB[static_cast<size_t>(i) * N + j];
          t[kFixedTerms + 2 * i] = b * (ab - v.f_A[j]);
          t[kFixedTerms + 2 * i + 1] = (v.f_A[j] - ab) * (v.f_A[j] - ab);
        }
      }
  }

  // The sample's own sums (every weight 1), over the rows in increasing order.
  std::vector<double> sums() const {
    std::vector<double> out(static_cast<size_t>(K), 0.0);
    const size_t rows = block_rows();
    std::vector<double> T(rows * static_cast<size_t>(K));
    for (size_t j0 = 0; j0 < N; j0 += rows) {
      const size_t j1 = std::min(N, j0 + rows);
      fill(j0, j1, T.data());
      for (size_t j = 0; j < j1 - j0; ++j)
        for (int k = 0; k < K; ++k) out[static_cast<size_t>(k)] += T[j * static_cast<size_t>(K) + static_cast<size_t>(k)];
    }
    return out;
  }
};

// The resamples' sums (B × K). A task holds a range of resamples and passes over every row
// block once; each resample's sums run over the rows in increasing order whatever the tasks,
// so the bits do not depend on the threads. About four tasks a thread, 64 resamples or more.
std::vector<double> bootstrap_sums(const SobolTerms& terms, const BootstrapOptions& bootstrap) {
  const std::int64_t B = bootstrap.resamples;
  const int K = terms.K;
  const size_t N = terms.N, block_rows = terms.block_rows();
  std::vector<double> acc(static_cast<size_t>(B) * static_cast<size_t>(K), 0.0);
  const Weights weights{bootstrap_key(bootstrap.seed)};
  const int threads = std::max(1, bootstrap.threads);
  const std::int64_t per_task = std::max<std::int64_t>(64, (B + 4 * threads - 1) / (4 * threads));
  const std::int64_t tasks = (B + per_task - 1) / per_task;
  parallel_for_dynamic(tasks, threads, [&](std::int64_t task, int) {
    std::vector<double> T(block_rows * static_cast<size_t>(K));
    std::vector<int> rows(block_rows), w(block_rows);
    const std::int64_t b_end = std::min(B, (task + 1) * per_task);
    for (size_t j0 = 0; j0 < N; j0 += block_rows) {
      const size_t j1 = std::min(N, j0 + block_rows);
      terms.fill(j0, j1, T.data());
      for (std::int64_t b = task * per_task; b < b_end; ++b) {
        int count = 0;
        for (size_t j4 = j0; j4 < j1; j4 += 4) {
          int draw[4];
          weights.block(b, static_cast<std::int64_t>(j4 / 4), draw);
          for (size_t k = 0; k < 4 && j4 + k < j1; ++k) {
            rows[static_cast<size_t>(count)] = static_cast<int>(j4 + k - j0);
            w[static_cast<size_t>(count)] = draw[k];
            count += draw[k] != 0;  // a row drawn 0 times is overwritten
          }
        }
        accumulate(acc.data() + b * K, T.data(), K, rows.data(), w.data(), count);
      }
    }
  });
  return acc;
}

}  // namespace

std::vector<SobolOutputIndices> sobol_indices(std::span<const SobolOutputValues> outputs, int d,
                                              const BootstrapOptions& bootstrap) {
  if (d < 1) throw std::invalid_argument("sobol_indices: at least one input");
  if (outputs.empty()) return {};
  const size_t N = outputs.front().f_A.size();
  for (const SobolOutputValues& o : outputs)
    if (o.f_A.size() != N || o.f_B.size() != N || o.f_AB.size() != N * static_cast<size_t>(d))
      throw std::invalid_argument("sobol_indices: every output needs N values of A and B and d N of AB");
  if (N > static_cast<size_t>(INT32_MAX)) throw std::invalid_argument("sobol_indices: more than 2^31 base rows");

  const SobolTerms terms(outputs, d);
  const int Ko = terms.Ko, K = terms.K;
  const std::vector<double> sums = terms.sums();
  std::vector<SobolOutputIndices> result;
  for (size_t o = 0; o < terms.O; ++o) {
    result.push_back(indices_from_sums(sums.data() + o * static_cast<size_t>(Ko), d));
    result.back().n_used = static_cast<std::int64_t>(sums[o * static_cast<size_t>(Ko) + 3]);
  }
  const std::int64_t B = bootstrap.resamples;
  if (B <= 0) return result;

  const std::vector<double> acc = bootstrap_sums(terms, bootstrap);
  for (size_t o = 0; o < terms.O; ++o) {
    if (!(result[o].variance > 0)) continue;
    std::vector<std::vector<double>> s1(static_cast<size_t>(d)), st(static_cast<size_t>(d));
    for (std::int64_t b = 0; b < B; ++b) {
      const SobolOutputIndices r = indices_from_sums(acc.data() + b * K + static_cast<std::ptrdiff_t>(o) * Ko, d);
      for (size_t i = 0; i < static_cast<size_t>(d); ++i) {
        s1[i].push_back(r.inputs[i].S1);
        st[i].push_back(r.inputs[i].ST);
      }
    }
    for (size_t i = 0; i < static_cast<size_t>(d); ++i) {
      result[o].inputs[i].S1_ci = percentile_interval(std::move(s1[i]), bootstrap.confidence);
      result[o].inputs[i].ST_ci = percentile_interval(std::move(st[i]), bootstrap.confidence);
    }
  }
  return result;
}

MorrisOutputIndices morris_indices(std::span<const double> effects, int d, const BootstrapOptions& bootstrap) {
  if (d < 1 || effects.size() % static_cast<size_t>(d) != 0)
    throw std::invalid_argument("morris_indices: r × d elementary effects");
  const auto D = static_cast<size_t>(d);
  const size_t r = effects.size() / D;
  std::vector<size_t> used;
  for (size_t t = 0; t < r; ++t) {
    bool ok = true;
    for (size_t i = 0; i < D; ++i) ok = ok && std::isfinite(effects[t * D + i]);
    if (ok) used.push_back(t);
  }
  MorrisOutputIndices out;
  out.n_used = static_cast<std::int64_t>(used.size());
  out.inputs.resize(D);
  if (used.empty()) return out;
  const double n = static_cast<double>(used.size());
  for (size_t i = 0; i < D; ++i) {
    double sum = 0, sum_abs = 0;
    for (size_t t : used) {
      sum += effects[t * D + i];
      sum_abs += std::abs(effects[t * D + i]);
    }
    MorrisInputIndices& m = out.inputs[i];
    m.mu = sum / n;
    m.mu_star = sum_abs / n;
    if (used.size() >= 2) {
      double ss = 0;
      for (size_t t : used) ss += (effects[t * D + i] - m.mu) * (effects[t * D + i] - m.mu);
      m.sigma = std::sqrt(ss / (n - 1));
    }
  }
  if (bootstrap.resamples <= 0) return out;
  // Resample b's k-th draw is used trajectory ⌊u n⌋, u = uniform01(key, b, k) (k < 2^32).
  const std::uint64_t key = bootstrap_key(bootstrap.seed);
  std::vector<std::vector<double>> values(D, std::vector<double>(static_cast<size_t>(bootstrap.resamples)));
  std::vector<double> sum_abs(D);
  for (std::int64_t b = 0; b < bootstrap.resamples; ++b) {
    std::fill(sum_abs.begin(), sum_abs.end(), 0.0);
    for (size_t k = 0; k < used.size(); ++k) {
      const double u = uniform01(key, static_cast<std::uint64_t>(b), static_cast<std::uint32_t>(k));
      const size_t t = used[std::min(used.size() - 1, static_cast<size_t>(u * n))];
      for (size_t i = 0; i < D; ++i) sum_abs[i] += std::abs(effects[t * D + i]);
    }
    for (size_t i = 0; i < D; ++i) values[i][static_cast<size_t>(b)] = sum_abs[i] / n;
  }
  for (size_t i = 0; i < D; ++i) out.inputs[i].mu_star_ci = percentile_interval(std::move(values[i]), bootstrap.confidence);
  return out;
}

}  // namespace softpinch::studies
