// Windows of whole spin periods (analysis/spin_windows.hpp): on a small swing about the paper
// equilibrium, the period is the spin mode's, the mean configuration is the equilibrium to
// second order in the swing, and the averages are those of a sinusoid.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "softpinch/analysis/hopf.hpp"
#include "softpinch/analysis/spin_windows.hpp"
#include "paper_equilibrium.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::analysis;
using namespace softpinch::test;

struct Swing {
  std::vector<WindowStats> windows;
  double omega = 0;  // Im λ_spin [rad/s]
};

// A run at c_φ = c* (neither growing nor decaying) from X displaced along the spin mode with
// ω_X(0) = A, cut into windows of at least MIN_DURATION.
Swing swing(double A, double min_duration, double t_end) {
  const PaperEquilibrium& e = paper();
  const DampingHopf h = locate_damping_hopf(e.model, e.X);
  const Model m = with_spin_damping(e.model, h.c_star);
  const StabilityReport r = analyse_stability(m, e.X);
  ComplexVector14 v = r.eigenvectors.col(r.spin.index);
  v /= v[kNz - 1];
  const Vector14 z = A * v.real();
  SimulationOptions opt;
  opt.t_end = t_end;
  opt.dt_out = 0.005;
  opt.control.rtol = 1e-10;
  opt.control.atol = 1e-13;
  Swing s;
  s.omega = r.spin.eigenvalue.imag();
  SpinWindows w(m, min_duration);
  simulate(m, make_state(retract(e.X, Vec9<double>(z.head<9>())), Vec5<double>(z.tail<5>())), opt,
           [&](double t, const StateVector<double>& y) {
             if (w.add(t, y)) s.windows.push_back(w.last());
           });
  return s;
}

TEST(SpinWindows, SmallSwingHasTheSpinModesPeriodAndMean) {
  const PaperEquilibrium& e = paper();
  double previous = 0;
  for (double A : {2e-2, 1e-2}) {
    const Swing s = swing(A, 0.0, 3.0);
    ASSERT_GE(s.windows.size(), 4u);
    for (const WindowStats& w : s.windows) {
      EXPECT_EQ(w.periods, 1);
      // The period: the mode's, up to the amplitude's O(A²) shift and the crossing's O(h³).
      EXPECT_NEAR(w.period() * s.omega / (2 * std::numbers::pi), 1.0, 1e-4);
      // A sinusoid: rms = peak/√2 (the samples' peak is within (ω h)²/2 of the true one).
      EXPECT_NEAR(w.spin_rms * std::sqrt(2.0) / w.spin_peak, 1.0, 3e-3);
    }
    // The mean configuration is X to second order in the swing: halving A quarters it.
    const double d = local_difference(e.X, s.windows[2].X_mean).cwiseAbs().maxCoeff();
    EXPECT_LT(d, 0.05 * A);
    if (previous > 0) {
      EXPECT_NEAR(previous / d, 4.0, 0.8);
    }
    previous = d;
  }
}

TEST(SpinWindows, WindowsAreWholePeriodsAtLeastTheirDuration) {
  const Swing s = swing(1e-2, 1.2, 6.0);
  ASSERT_GE(s.windows.size(), 3u);
  for (size_t i = 0; i < s.windows.size(); ++i) {
    const WindowStats& w = s.windows[i];
    EXPECT_GE(w.t_end - w.t_begin, 1.2);
    EXPECT_EQ(w.periods, 3);  // a period is 0.498 s: three make the first past 1.2 s
    if (i > 0) {
      EXPECT_EQ(w.t_begin, s.windows[i - 1].t_end);
    }
  }
}

}  // namespace
