// A run started along the spin mode of an equilibrium, and the exponential rate of its spin
// envelope: how the tests check a linearisation's spin eigenvalue against a simulation
// (test_hopf: both sides of c_φ*; test_continuation_pinch: both sides of a branch's Hopf point;
// test_stability: a kick at the equilibrium).
#pragma once

#include <cmath>
#include <vector>

#include "softpinch/analysis/chart.hpp"
#include "softpinch/analysis/hopf.hpp"
#include "softpinch/analysis/stability.hpp"
#include "softpinch/simulator.hpp"

namespace softpinch::test {

using namespace softpinch::analysis;

// Peaks of the frame spin rate e_xᵀω_s over a run (a parabola through three samples each).
struct SpinEnvelope {
  std::vector<double> t, log_amplitude;
  Status status = Status::held;
};

// A run of M from X0 with free velocities NU (dopri5 at rtol 1e-11, sampled every 1e-3 s),
// and the peaks of its frame spin rate e_xᵀω_s (a parabola through three samples each).
inline SpinEnvelope spin_peaks(const Model& m, const Configuration<double>& X0, const Vec5<double>& nu, double t_end) {
  SimulationOptions opt;
  opt.t_end = t_end;
  opt.dt_out = 1e-3;
  opt.control.rtol = 1e-11;
  opt.control.atol = 1e-15;
  std::vector<double> ts, w;
  Workspace<double> ws;
  const SimulationResult run = simulate(m, make_state(X0, nu), opt, [&](double t, const StateVector<double>& y) {
    evaluate_state(m, y, ws);
    ts.push_back(t);
    w.push_back(ws.rates.omega_s[0]);
  });
  SpinEnvelope env;
  env.status = run.status;
  for (size_t i = 1; i + 1 < w.size(); ++i) {
    if (w[i] > w[i - 1] && w[i] >= w[i + 1]) {
      const double p = 0.5 * (w[i - 1] - 2 * w[i] + w[i + 1]), q = 0.5 * (w[i + 1] - w[i - 1]);
      const double s = -q / (2 * p);
      env.t.push_back(ts[i] + s * (ts[i + 1] - ts[i]));
      env.log_amplitude.push_back(std::log(w[i] + q * s + p * s * s));
    }
  }
  return env;
}

// A run at c_φ = c from X displaced along the spin mode: z0 = a Re(v), v the eigenvector with
// its ω_X component 1, so ω_X(0) = a. The velocity part is ν, the free velocities, so the
// rolling constraints hold exactly at t = 0; the configuration part is the chart X ⊞ δ.
inline SpinEnvelope spin_envelope(const Model& model, const Configuration<double>& X, double c, double a, double t_end) {
  const Model m = with_spin_damping(model, c);
  const StabilityReport r = analyse_stability(m, X);
  ComplexVector14 v = r.eigenvectors.col(r.spin.index);
  v /= v[kNz - 1];
  const Vector14 z = a * v.real();
  return spin_peaks(m, retract(X, Vec9<double>(z.head<9>())), Vec5<double>(z.tail<5>()), t_end);
}

// Least-squares slope of y on x.
inline double slope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace softpinch::test
