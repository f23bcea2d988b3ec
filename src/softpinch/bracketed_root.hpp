// A root of a scalar function inside a bracket: the event times of the simulator and the
// section crossings of the return map (analysis/section_return.hpp).
#pragma once

#include <algorithm>

namespace softpinch {

// Root of g(t) on [a, b] with g(a) > 0 ≥ g(b), by the Illinois variant of regula falsi
// (Dahlquist & Björck, Numerical Methods, §6.2): superlinear, and never leaves the bracket.
// Returns the first point known to be past the root (g ≤ 0) once the bracket is at most TOL
// wide (or after 200 evaluations).
template <class G>
double illinois_root(G g, double a, double b, double ga, double gb, double tol) {
  int side = 0;
  for (int it = 0; it < 200 && b - a > tol; ++it) {
    const double c = std::clamp((a * gb - b * ga) / (gb - ga), a, b);
    const double gc = g(c);
    if (gc > 0) {
      a = c; ga = gc;
      if (side == -1) gb *= 0.5;
      side = -1;
    } else {
      b = c; gb = gc;
      if (side == 1) ga *= 0.5;
      side = 1;
    }
  }
  return b;
}

}  // namespace softpinch
