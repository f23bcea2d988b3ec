#include "softpinch/studies/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace softpinch::studies {

// The Wilson bounds are evaluated in counts, (k + z²/2 ± z √(k(N−k)/N + z²/4)) / (N + z²),
// which is the header's formula multiplied through by N: no S(1−S) of two rounded factors,
// and k = 0 or k = N give the exact end point 0 or 1 (set exactly, not left to rounding).
Proportion proportion(long successes, long trials, double z) {
  if (trials < 0 || successes < 0 || successes > trials)
    throw std::invalid_argument("proportion: need 0 <= successes <= trials");
  Proportion p;
  p.successes = successes;
  p.trials = trials;
  if (trials == 0) return p;  // no information: S = 0 by convention, interval [0, 1]

  const double k = static_cast<double>(successes);
  const double n = static_cast<double>(trials);
  const double s = k / n;
  p.fraction = s;
  p.standard_error = std::sqrt(s * (1.0 - s) / n);

  const double z2 = z * z;
  const double centre = k + 0.5 * z2;
  const double half = std::abs(z) * std::sqrt(k * (n - k) / n + 0.25 * z2);
  const double denom = n + z2;
  p.wilson_low = successes == 0 ? 0.0 : std::clamp((centre - half) / denom, 0.0, s);
  p.wilson_high = successes == trials ? 1.0 : std::clamp((centre + half) / denom, s, 1.0);
  return p;
}

}  // namespace softpinch::studies
