#include "softpinch/desired_compression.hpp"

#include <cmath>

namespace softpinch {

DesiredCompression desired_compression(const Parameters& p) {
  const double kappa = 1.0 / std::sqrt(p.k1) + 1.0 / std::sqrt(p.k2);
  const double b = p.f_d * kappa / (p.r1 + p.r2);
  const double c = p.f_d * (1.0 + (p.l1 + p.l2) / (p.r1 + p.r2));
  // Positive root of s² + b s − c = 0 in the form free of cancellation.
  const double s = 2.0 * c / (b + std::sqrt(b * b + 4.0 * c));
  return {s * s, s / std::sqrt(p.k1), s / std::sqrt(p.k2)};
}

}  // namespace softpinch
