// Desired tip compressions Δx_di of Eq. 35 (MODEL.md §11).
//
//   k_i Δx_di² = F,  F = f_d (1 + (l1 + l2 − Δx_d1 − Δx_d2)/(r1 + r2)).
// With s = √F and κ = k1^(−1/2) + k2^(−1/2):  s² + (f_d κ/(r1+r2)) s − f_d (1 + (l1+l2)/(r1+r2)) = 0,
// whose one positive root gives Δx_di = s/√k_i.
#pragma once

#include <cmath>

#include "softpinch/parameters.hpp"

namespace softpinch {

template <class T>
struct BasicDesiredCompression {
  T F = 0;    // common normal force at the desired compressions [N]
  T dx1 = 0;  // Δx_d1 [m]
  T dx2 = 0;  // Δx_d2 [m]
};
using DesiredCompression = BasicDesiredCompression<double>;

template <class T>
BasicDesiredCompression<T> desired_compression(const BasicParameters<T>& p) {
  using std::sqrt;
  const T kappa = 1.0 / sqrt(p.k1) + 1.0 / sqrt(p.k2);
  const T b = p.f_d * kappa / (p.r1 + p.r2);
  const T c = p.f_d * (1.0 + (p.l1 + p.l2) / (p.r1 + p.r2));
  // Positive root of s² + b s − c = 0 in the form free of cancellation.
  const T s = 2.0 * c / (b + sqrt(b * b + 4.0 * c));
  return {s * s, s / sqrt(p.k1), s / sqrt(p.k2)};
}

}  // namespace softpinch
