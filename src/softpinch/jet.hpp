// Forward-mode numbers with several derivative directions at once: the stiff stepper's
// Jacobian (closed_loop_jacobian.cpp) and the analyses.
//
//   Jet<N>:  a + Σ_i b_i ε_i with ε_i ε_j = 0: a value and its N first directional
//            derivatives, what N passes of Dual<double> give, in one pass.
//   Jet2<N>: a value, its gradient g (N) and its Hessian h along N directions (packed lower
//            triangle, h[k(i, j)] = ∂²/∂i∂j, i ≥ j), what the N(N+1)/2 passes of
//            Dual<Dual<double>> give, in one pass.
// Both run through every kernel templated on the scalar (src/softpinch/dual.hpp's Dual does
// the same for one direction), so their derivatives are exact; Jet<N> does each direction's
// arithmetic in Dual's order, so its derivatives are Dual's to the bit. Comparisons look at
// values only: branches follow the primal computation.
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Core>

// The operations are small and called by the hundred per pass: inlined always, and each
// builds its result in place (no zeroing, no copies of the derivative arrays).
#if defined(__GNUC__)
#define SOFTPINCH_JET_INLINE [[gnu::always_inline]] inline
#else
#define SOFTPINCH_JET_INLINE inline
#endif

namespace softpinch {

struct JetUninitialised {};  // a result whose every field the operation writes

template <int N>
struct Jet2;

template <int N>
struct Jet {
  double val;
  std::array<double, N> der;

  constexpr Jet() : val(0), der{} {}
  constexpr Jet(double v) : val(v), der{} {}  // NOLINT: constants promote implicitly
  explicit Jet(JetUninitialised) {}

  SOFTPINCH_JET_INLINE Jet& operator+=(const Jet& o) {
    val += o.val;
    for (int i = 0; i < N; ++i) der[i] += o.der[i];
    return *this;
  }
  SOFTPINCH_JET_INLINE Jet& operator-=(const Jet& o) {
    val -= o.val;
    for (int i = 0; i < N; ++i) der[i] -= o.der[i];
    return *this;
  }
  SOFTPINCH_JET_INLINE Jet& operator*=(const Jet& o) { return *this = *this * o; }
  SOFTPINCH_JET_INLINE Jet& operator/=(const Jet& o) { return *this = *this / o; }
};

// f(a) from f(a.val) and f'(a.val).
template <int N>
SOFTPINCH_JET_INLINE Jet<N> jet_chain(const Jet<N>& a, double f, double df) {
  Jet<N> r{JetUninitialised{}};
  r.val = f;
  for (int i = 0; i < N; ++i) r.der[i] = df * a.der[i];
  return r;
}
// a·b for a double b: the linear case of jet_chain.
template <int N>
SOFTPINCH_JET_INLINE Jet<N> jet_scale(const Jet<N>& a, double val, double b) {
  return jet_chain(a, val, b);
}

template <int N> SOFTPINCH_JET_INLINE Jet<N> operator+(const Jet<N>& a, const Jet<N>& b) {
  Jet<N> r{JetUninitialised{}};
  r.val = a.val + b.val;
  for (int i = 0; i < N; ++i) r.der[i] = a.der[i] + b.der[i];
  return r;
}
template <int N> SOFTPINCH_JET_INLINE Jet<N> operator-(const Jet<N>& a, const Jet<N>& b) {
  Jet<N> r{JetUninitialised{}};
  r.val = a.val - b.val;
  for (int i = 0; i < N; ++i) r.der[i] = a.der[i] - b.der[i];
  return r;
}
// In Dual's order: (ab)' = a' b + a b'.
template <int N> SOFTPINCH_JET_INLINE Jet<N> operator*(const Jet<N>& a, const Jet<N>& b) {
  Jet<N> r{JetUninitialised{}};
  r.val = a.val * b.val;
  for (int i = 0; i < N; ++i) r.der[i] = a.der[i] * b.val + a.val * b.der[i];
  return r;
}
// In Dual's order: c = a/b, c' = (a' − c b')/b.
template <int N> SOFTPINCH_JET_INLINE Jet<N> operator/(const Jet<N>& a, const Jet<N>& b) {
  const double inv = 1.0 / b.val;
  Jet<N> r{JetUninitialised{}};
  r.val = a.val * inv;
  for (int i = 0; i < N; ++i) r.der[i] = (a.der[i] - r.val * b.der[i]) * inv;
  return r;
}
template <int N> SOFTPINCH_JET_INLINE Jet<N> operator/(const Jet<N>& a, double b) {
  Jet<N> r{JetUninitialised{}};
  r.val = a.val / b;
  for (int i = 0; i < N; ++i) r.der[i] = a.der[i] / b;
  return r;
}

// What both kinds of jet do alike: the operations with a double that are linear (through
// jet_scale), and comparisons, which look at values only.
template <class T> inline constexpr bool kIsJet = false;
template <int N> inline constexpr bool kIsJet<Jet<N>> = true;
template <int N> inline constexpr bool kIsJet<Jet2<N>> = true;
template <class T> concept AnyJet = kIsJet<T>;

template <AnyJet J> SOFTPINCH_JET_INLINE J operator-(const J& a) { return jet_scale(a, -a.val, -1.0); }
template <AnyJet J> SOFTPINCH_JET_INLINE J operator+(const J& a) { return a; }
template <AnyJet J> SOFTPINCH_JET_INLINE J operator+(J a, double b) { a.val += b; return a; }
template <AnyJet J> SOFTPINCH_JET_INLINE J operator+(double b, J a) { a.val += b; return a; }
template <AnyJet J> SOFTPINCH_JET_INLINE J operator-(J a, double b) { a.val -= b; return a; }
template <AnyJet J> SOFTPINCH_JET_INLINE J operator-(double b, const J& a) { return jet_scale(a, b - a.val, -1.0); }
template <AnyJet J> SOFTPINCH_JET_INLINE J operator*(const J& a, double b) { return jet_scale(a, a.val * b, b); }
template <AnyJet J> SOFTPINCH_JET_INLINE J operator*(double b, const J& a) { return jet_scale(a, a.val * b, b); }
template <AnyJet J> SOFTPINCH_JET_INLINE J operator/(double b, const J& a) { return J(b) / a; }

template <AnyJet J> SOFTPINCH_JET_INLINE bool operator<(const J& a, const J& b) { return a.val < b.val; }
template <AnyJet J> SOFTPINCH_JET_INLINE bool operator>(const J& a, const J& b) { return a.val > b.val; }
template <AnyJet J> SOFTPINCH_JET_INLINE bool operator<=(const J& a, const J& b) { return a.val <= b.val; }
template <AnyJet J> SOFTPINCH_JET_INLINE bool operator>=(const J& a, const J& b) { return a.val >= b.val; }
template <AnyJet J> SOFTPINCH_JET_INLINE bool operator==(const J& a, const J& b) { return a.val == b.val; }
template <AnyJet J> SOFTPINCH_JET_INLINE bool operator!=(const J& a, const J& b) { return a.val != b.val; }
template <AnyJet J> SOFTPINCH_JET_INLINE bool operator<(const J& a, double b) { return a.val < b; }
template <AnyJet J> SOFTPINCH_JET_INLINE bool operator>(const J& a, double b) { return a.val > b; }
template <AnyJet J> SOFTPINCH_JET_INLINE bool operator<(double a, const J& b) { return a < b.val; }
template <AnyJet J> SOFTPINCH_JET_INLINE bool operator>(double a, const J& b) { return a > b.val; }

template <int N> SOFTPINCH_JET_INLINE Jet<N> sin(const Jet<N>& a) { return jet_chain(a, std::sin(a.val), std::cos(a.val)); }
template <int N> SOFTPINCH_JET_INLINE Jet<N> cos(const Jet<N>& a) { return jet_chain(a, std::cos(a.val), -std::sin(a.val)); }
template <int N> SOFTPINCH_JET_INLINE Jet<N> sqrt(const Jet<N>& a) {
  Jet<N> r{JetUninitialised{}};
  r.val = std::sqrt(a.val);
  for (int i = 0; i < N; ++i) r.der[i] = a.der[i] / (2.0 * r.val);
  return r;
}
template <int N> SOFTPINCH_JET_INLINE Jet<N> abs(const Jet<N>& a) { return a.val < 0 ? -a : a; }
template <int N> SOFTPINCH_JET_INLINE Jet<N> exp(const Jet<N>& a) {
  const double e = std::exp(a.val);
  return jet_chain(a, e, e);
}
template <int N> SOFTPINCH_JET_INLINE Jet<N> log(const Jet<N>& a) {
  Jet<N> r{JetUninitialised{}};
  r.val = std::log(a.val);
  for (int i = 0; i < N; ++i) r.der[i] = a.der[i] / a.val;
  return r;
}

// ---- Second order ---------------------------------------------------------------------------

template <int N>
struct Jet2 {
  static constexpr int kPacked = N * (N + 1) / 2;
  // Index of ∂²/∂i∂j in h, i ≥ j.
  static constexpr int index(int i, int j) { return i * (i + 1) / 2 + j; }

  double val;
  std::array<double, N> g;
  std::array<double, kPacked> h;

  constexpr Jet2() : val(0), g{}, h{} {}
  constexpr Jet2(double v) : val(v), g{}, h{} {}  // NOLINT: constants promote implicitly
  explicit Jet2(JetUninitialised) {}

  SOFTPINCH_JET_INLINE Jet2& operator+=(const Jet2& o) {
    val += o.val;
    for (int i = 0; i < N; ++i) g[i] += o.g[i];
    for (int k = 0; k < kPacked; ++k) h[k] += o.h[k];
    return *this;
  }
  SOFTPINCH_JET_INLINE Jet2& operator-=(const Jet2& o) {
    val -= o.val;
    for (int i = 0; i < N; ++i) g[i] -= o.g[i];
    for (int k = 0; k < kPacked; ++k) h[k] -= o.h[k];
    return *this;
  }
  SOFTPINCH_JET_INLINE Jet2& operator*=(const Jet2& o) { return *this = *this * o; }
  SOFTPINCH_JET_INLINE Jet2& operator/=(const Jet2& o) { return *this = *this / o; }
};

// f(a) from f, f' and f'' at a.val: f(a)'' = f' a'' + f'' a' a'ᵀ.
template <int N>
SOFTPINCH_JET_INLINE Jet2<N> jet_chain(const Jet2<N>& a, double f, double df, double ddf) {
  Jet2<N> r{JetUninitialised{}};
  r.val = f;
  for (int i = 0; i < N; ++i) r.g[i] = df * a.g[i];
  for (int i = 0, k = 0; i < N; ++i)
    for (int j = 0; j <= i; ++j, ++k) r.h[k] = df * a.h[k] + ddf * a.g[i] * a.g[j];
  return r;
}
// a·b for a double b.
template <int N>
SOFTPINCH_JET_INLINE Jet2<N> jet_scale(const Jet2<N>& a, double val, double b) {
  Jet2<N> r{JetUninitialised{}};
  r.val = val;
  for (int i = 0; i < N; ++i) r.g[i] = b * a.g[i];
  for (int k = 0; k < Jet2<N>::kPacked; ++k) r.h[k] = b * a.h[k];
  return r;
}

template <int N> SOFTPINCH_JET_INLINE Jet2<N> operator+(const Jet2<N>& a, const Jet2<N>& b) {
  Jet2<N> r{JetUninitialised{}};
  r.val = a.val + b.val;
  for (int i = 0; i < N; ++i) r.g[i] = a.g[i] + b.g[i];
  for (int k = 0; k < Jet2<N>::kPacked; ++k) r.h[k] = a.h[k] + b.h[k];
  return r;
}
template <int N> SOFTPINCH_JET_INLINE Jet2<N> operator-(const Jet2<N>& a, const Jet2<N>& b) {
  Jet2<N> r{JetUninitialised{}};
  r.val = a.val - b.val;
  for (int i = 0; i < N; ++i) r.g[i] = a.g[i] - b.g[i];
  for (int k = 0; k < Jet2<N>::kPacked; ++k) r.h[k] = a.h[k] - b.h[k];
  return r;
}
// (ab)'' = a'' b + a b'' + a' b'ᵀ + b' a'ᵀ.
template <int N> SOFTPINCH_JET_INLINE Jet2<N> operator*(const Jet2<N>& a, const Jet2<N>& b) {
  Jet2<N> r{JetUninitialised{}};
  r.val = a.val * b.val;
  for (int i = 0; i < N; ++i) r.g[i] = a.g[i] * b.val + a.val * b.g[i];
  for (int i = 0, k = 0; i < N; ++i)
    for (int j = 0; j <= i; ++j, ++k) r.h[k] = a.h[k] * b.val + a.val * b.h[k] + a.g[i] * b.g[j] + a.g[j] * b.g[i];
  return r;
}
// c = a/b from a = c b: c' = (a' − c b')/b, c'' = (a'' − c b'' − c' b'ᵀ − b' c'ᵀ)/b.
template <int N> SOFTPINCH_JET_INLINE Jet2<N> operator/(const Jet2<N>& a, const Jet2<N>& b) {
  const double inv = 1.0 / b.val;
  Jet2<N> r{JetUninitialised{}};
  r.val = a.val * inv;
  for (int i = 0; i < N; ++i) r.g[i] = (a.g[i] - r.val * b.g[i]) * inv;
  for (int i = 0, k = 0; i < N; ++i)
    for (int j = 0; j <= i; ++j, ++k)
      r.h[k] = (a.h[k] - r.val * b.h[k] - r.g[i] * b.g[j] - r.g[j] * b.g[i]) * inv;
  return r;
}
template <int N> SOFTPINCH_JET_INLINE Jet2<N> operator/(const Jet2<N>& a, double b) { return a * (1.0 / b); }


template <int N> SOFTPINCH_JET_INLINE Jet2<N> sin(const Jet2<N>& a) {
  const double s = std::sin(a.val), c = std::cos(a.val);
  return jet_chain(a, s, c, -s);
}
template <int N> SOFTPINCH_JET_INLINE Jet2<N> cos(const Jet2<N>& a) {
  const double s = std::sin(a.val), c = std::cos(a.val);
  return jet_chain(a, c, -s, -c);
}
template <int N> SOFTPINCH_JET_INLINE Jet2<N> sqrt(const Jet2<N>& a) {
  const double s = std::sqrt(a.val);
  return jet_chain(a, s, 0.5 / s, -0.25 / (s * a.val));
}
template <int N> SOFTPINCH_JET_INLINE Jet2<N> abs(const Jet2<N>& a) { return a.val < 0 ? -a : a; }
template <int N> SOFTPINCH_JET_INLINE Jet2<N> exp(const Jet2<N>& a) {
  const double e = std::exp(a.val);
  return jet_chain(a, e, e, e);
}
template <int N> SOFTPINCH_JET_INLINE Jet2<N> log(const Jet2<N>& a) {
  const double inv = 1.0 / a.val;
  return jet_chain(a, std::log(a.val), inv, -inv * inv);
}

// The first-order part of a jet: Jet<N>'s der, Jet2<N>'s g.
template <int N> SOFTPINCH_JET_INLINE std::array<double, N>& first_order(Jet<N>& a) { return a.der; }
template <int N> SOFTPINCH_JET_INLINE std::array<double, N>& first_order(Jet2<N>& a) { return a.g; }

// The jet vector d0 + D ε along the N columns of D: component j has the value d0_j and the
// first-order part D(j, ·), nothing of higher order.
template <class J, int R, int N>
Eigen::Matrix<J, R, 1> jet_along(const Eigen::Matrix<double, R, 1>& d0, const Eigen::Matrix<double, R, N>& D) {
  Eigen::Matrix<J, R, 1> out;
  for (int j = 0; j < R; ++j) {
    out[j] = J(d0[j]);
    for (int a = 0; a < N; ++a) first_order(out[j])[a] = D(j, a);
  }
  return out;
}

}  // namespace softpinch

// The costs are Dual<double>'s and Dual<Dual<double>>'s: Eigen then takes the same evaluation
// paths (unrolling, the order of reductions) as for the duals, so Jet<N> gives Dual's bits.
namespace Eigen {
template <int N>
struct NumTraits<softpinch::Jet<N>> : NumTraits<double> {
  using Real = softpinch::Jet<N>;
  using NonInteger = softpinch::Jet<N>;
  using Nested = softpinch::Jet<N>;
  using Literal = softpinch::Jet<N>;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 2, AddCost = 2, MulCost = 3 };
};
template <int N>
struct NumTraits<softpinch::Jet2<N>> : NumTraits<double> {
  using Real = softpinch::Jet2<N>;
  using NonInteger = softpinch::Jet2<N>;
  using Nested = softpinch::Jet2<N>;
  using Literal = softpinch::Jet2<N>;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1, ReadCost = 4, AddCost = 4, MulCost = 9 };
};
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<softpinch::Jet<N>, double, BinaryOp> {
  using ReturnType = softpinch::Jet<N>;
};
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<double, softpinch::Jet<N>, BinaryOp> {
  using ReturnType = softpinch::Jet<N>;
};
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<softpinch::Jet2<N>, double, BinaryOp> {
  using ReturnType = softpinch::Jet2<N>;
};
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<double, softpinch::Jet2<N>, BinaryOp> {
  using ReturnType = softpinch::Jet2<N>;
};
}  // namespace Eigen
