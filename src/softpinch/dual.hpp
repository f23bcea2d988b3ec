// Forward-mode dual numbers: a + b·ε with ε² = 0.
//
// Dual<T> carries one directional derivative exactly. It nests (Dual<Dual<double>>
// gives second directional derivatives), so every kernel templated on the scalar type
// yields exact first and second derivatives from the same code that simulates. It has
// no heap storage, so it is as fixed-size as double inside Eigen matrices.
#pragma once

#include <cmath>
#include <ostream>
#include <type_traits>

#include <Eigen/Core>

namespace softpinch {

template <class T>
struct Dual {
  T val{};  // value
  T der{};  // derivative along the seeded direction

  constexpr Dual() = default;
  constexpr Dual(double v) : val(v), der(0) {}  // NOLINT: constants promote implicitly
  template <class U = T, std::enable_if_t<!std::is_same_v<U, double>, int> = 0>
  constexpr Dual(const T& v) : val(v), der(0) {}  // NOLINT
  constexpr Dual(const T& v, const T& d) : val(v), der(d) {}

  Dual& operator+=(const Dual& o) { val += o.val; der += o.der; return *this; }
  Dual& operator-=(const Dual& o) { val -= o.val; der -= o.der; return *this; }
  Dual& operator*=(const Dual& o) { der = der * o.val + val * o.der; val *= o.val; return *this; }
  Dual& operator/=(const Dual& o) {
    const T inv = T(1) / o.val;
    val *= inv;
    der = (der - val * o.der) * inv;
    return *this;
  }
};

template <class T> Dual<T> operator+(Dual<T> a, const Dual<T>& b) { return a += b; }
template <class T> Dual<T> operator-(Dual<T> a, const Dual<T>& b) { return a -= b; }
template <class T> Dual<T> operator*(Dual<T> a, const Dual<T>& b) { return a *= b; }
template <class T> Dual<T> operator/(Dual<T> a, const Dual<T>& b) { return a /= b; }
template <class T> Dual<T> operator-(const Dual<T>& a) { return {-a.val, -a.der}; }
template <class T> Dual<T> operator+(const Dual<T>& a) { return a; }

// Mixed operations with plain doubles (model constants).
template <class T> Dual<T> operator+(Dual<T> a, double b) { a.val += b; return a; }
template <class T> Dual<T> operator+(double b, Dual<T> a) { a.val += b; return a; }
template <class T> Dual<T> operator-(Dual<T> a, double b) { a.val -= b; return a; }
template <class T> Dual<T> operator-(double b, const Dual<T>& a) { return {b - a.val, -a.der}; }
template <class T> Dual<T> operator*(const Dual<T>& a, double b) { return {a.val * b, a.der * b}; }
template <class T> Dual<T> operator*(double b, const Dual<T>& a) { return {a.val * b, a.der * b}; }
template <class T> Dual<T> operator/(const Dual<T>& a, double b) { return {a.val / b, a.der / b}; }
template <class T> Dual<T> operator/(double b, const Dual<T>& a) { return Dual<T>(b) / a; }

// Comparisons look at values only: branches follow the primal computation.
template <class T> bool operator<(const Dual<T>& a, const Dual<T>& b) { return a.val < b.val; }
template <class T> bool operator>(const Dual<T>& a, const Dual<T>& b) { return a.val > b.val; }
template <class T> bool operator<=(const Dual<T>& a, const Dual<T>& b) { return a.val <= b.val; }
template <class T> bool operator>=(const Dual<T>& a, const Dual<T>& b) { return a.val >= b.val; }
template <class T> bool operator==(const Dual<T>& a, const Dual<T>& b) { return a.val == b.val; }
template <class T> bool operator!=(const Dual<T>& a, const Dual<T>& b) { return a.val != b.val; }
template <class T> bool operator<(const Dual<T>& a, double b) { return a.val < b; }
template <class T> bool operator>(const Dual<T>& a, double b) { return a.val > b; }
template <class T> bool operator<(double a, const Dual<T>& b) { return a < b.val; }
template <class T> bool operator>(double a, const Dual<T>& b) { return a > b.val; }

template <class T> Dual<T> sin(const Dual<T>& a) { using std::cos; using std::sin; return {sin(a.val), a.der * cos(a.val)}; }
template <class T> Dual<T> cos(const Dual<T>& a) { using std::cos; using std::sin; return {cos(a.val), -a.der * sin(a.val)}; }
template <class T> Dual<T> sqrt(const Dual<T>& a) {
  using std::sqrt;
  const T s = sqrt(a.val);
  return {s, a.der / (2.0 * s)};
}
template <class T> Dual<T> abs(const Dual<T>& a) { return a.val < T(0) ? -a : a; }
template <class T> Dual<T> exp(const Dual<T>& a) { using std::exp; const T e = exp(a.val); return {e, a.der * e}; }
template <class T> Dual<T> log(const Dual<T>& a) { using std::log; return {log(a.val), a.der / a.val}; }
template <class T> Dual<T> acos(const Dual<T>& a) {
  using std::acos; using std::sqrt;
  return {acos(a.val), -a.der / sqrt(1.0 - a.val * a.val)};
}
template <class T> Dual<T> atan2(const Dual<T>& y, const Dual<T>& x) {
  using std::atan2;
  const T r2 = x.val * x.val + y.val * y.val;
  return {atan2(y.val, x.val), (x.val * y.der - y.val * x.der) / r2};
}

template <class T> std::ostream& operator<<(std::ostream& os, const Dual<T>& a) {
  return os << a.val << "+" << a.der << "e";
}

// Plain value of any scalar (strips all dual layers).
inline double value_of(double a) { return a; }
template <class T> double value_of(const Dual<T>& a) { return value_of(a.val); }

}  // namespace softpinch

namespace Eigen {
template <class T>
struct NumTraits<softpinch::Dual<T>> : NumTraits<T> {
  using Real = softpinch::Dual<T>;
  using NonInteger = softpinch::Dual<T>;
  using Nested = softpinch::Dual<T>;
  using Literal = softpinch::Dual<T>;
  enum { IsComplex = 0, IsInteger = 0, IsSigned = 1, RequireInitialization = 1,
         ReadCost = 2 * NumTraits<T>::ReadCost, AddCost = 2 * NumTraits<T>::AddCost,
         MulCost = 3 * NumTraits<T>::MulCost };
};
template <class T, typename BinaryOp>
struct ScalarBinaryOpTraits<softpinch::Dual<T>, double, BinaryOp> { using ReturnType = softpinch::Dual<T>; };
template <class T, typename BinaryOp>
struct ScalarBinaryOpTraits<double, softpinch::Dual<T>, BinaryOp> { using ReturnType = softpinch::Dual<T>; };
}  // namespace Eigen
