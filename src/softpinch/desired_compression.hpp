// Desired tip compressions Δx_di of Eq. 35 (MODEL.md §11).
//
//   k_i Δx_di² = F,  F = f_d (1 + (l1 + l2 − Δx_d1 − Δx_d2)/(r1 + r2)).
// With s = √F and κ = k1^(−1/2) + k2^(−1/2):  s² + (f_d κ/(r1+r2)) s − f_d (1 + (l1+l2)/(r1+r2)) = 0,
// whose one positive root gives Δx_di = s/√k_i.
#pragma once

#include "softpinch/parameters.hpp"

namespace softpinch {

struct DesiredCompression {
  double F = 0;    // common normal force at the desired compressions [N]
  double dx1 = 0;  // Δx_d1 [m]
  double dx2 = 0;  // Δx_d2 [m]
};

DesiredCompression desired_compression(const Parameters& p);

}  // namespace softpinch
