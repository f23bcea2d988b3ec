// Linearised stability (MODEL.md §13): the exact Jacobian, the zero eigenvalues of the
// equilibrium family, the spin mode, and a simulation that confirms its eigenvalue.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "paper_equilibrium.hpp"
#include "spin_envelope.hpp"
#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/analysis/stability.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::analysis;

using softpinch::test::paper;
using softpinch::test::PaperEquilibrium;
using softpinch::test::slope;
using softpinch::test::spin_peaks;
using softpinch::test::SpinEnvelope;

TEST(Stability, ExactJacobianMatchesCentralDifferences) {
  const PaperEquilibrium& e = paper();
  const Matrix14 J = closed_loop_jacobian(e.model, e.X);
  // Central differences with h = 1e-6 carry O(h²) truncation and O(ε/h) rounding: about 1e-8
  // of the largest entry.
  const Matrix14 Jfd = closed_loop_jacobian_fd(e.model, e.X, 1e-6);
  EXPECT_LT((J - Jfd).cwiseAbs().maxCoeff(), 1e-7 * J.cwiseAbs().maxCoeff());
}

TEST(Stability, RestPointAndFourZeroEigenvaluesAtPaperDamping) {
  const PaperEquilibrium& e = paper();
  const StabilityReport r = analyse_stability(e.model, e.X);
  EXPECT_LT(r.rest_residual, 1e-9);
  EXPECT_EQ(r.zero_count, 4);
  // The four zeros stand well apart from the rest: sorted by size, the fourth is under
  // 1e-9 of the largest and the fifth above 1e-6 of it.
  std::array<double, kNz> size;
  for (int i = 0; i < kNz; ++i) size[i] = std::abs(r.eigenvalues[i]);
  std::sort(size.begin(), size.end());
  EXPECT_LE(size[3], 1e-9 * size[kNz - 1]);
  EXPECT_GT(size[4], 1e-6 * size[kNz - 1]);
  EXPECT_EQ(r.verdict, Verdict::stable_on_family);
  EXPECT_LT(r.spectral_abscissa, -1.0);
  EXPECT_GT(r.spin.spin_share, 0.8);
  EXPECT_GT(r.spin.damping_ratio, 1.0);  // at c_phi = 0.001 the spin is overdamped
}

// Each eigenvector: J v = λ v, unit length, and its phase fixed (the largest component real
// and positive), so a conjugate pair's vectors are conjugate.
TEST(Stability, EigenvectorsAreUnitWithTheirLargestComponentRealPositive) {
  const PaperEquilibrium& e = paper();
  const StabilityReport r = analyse_stability(e.model, e.X);
  const Eigen::Matrix<std::complex<double>, kNz, kNz> J = r.jacobian.cast<std::complex<double>>();
  double scale = 0;
  for (int i = 0; i < kNz; ++i) scale = std::max(scale, std::abs(r.eigenvalues[i]));
  for (int i = 0; i < kNz; ++i) {
    const auto v = r.eigenvectors.col(i);
    EXPECT_NEAR(v.norm(), 1.0, 1e-12) << i;
    EXPECT_LT((J * v - r.eigenvalues[i] * v).norm(), 1e-8 * scale) << i;
    int big = 0;
    for (int k = 1; k < kNz; ++k)
      if (std::abs(v[k]) > std::abs(v[big])) big = k;
    EXPECT_EQ(v[big].imag(), 0.0) << i;
    EXPECT_GT(v[big].real(), 0.0) << i;
    if (i + 1 < kNz && r.eigenvalues[i].imag() > 0 && r.eigenvalues[i + 1] == std::conj(r.eigenvalues[i])) {
      EXPECT_EQ((r.eigenvectors.col(i + 1) - v.conjugate()).norm(), 0.0) << i;
    }
  }
}

TEST(Stability, SpinModeFarLessDampedWithoutSpinViscosity) {
  const PaperEquilibrium& e = paper();
  const StabilityReport damped = analyse_stability(e.with_c_phi(1e-3), e.X);
  const StabilityReport free = analyse_stability(e.with_c_phi(0), e.X);
  EXPECT_EQ(free.zero_count, 4);
  EXPECT_GT(free.spin.frequency_hz, 1.0);  // oscillates
  EXPECT_LT(std::abs(free.spin.damping_ratio), 1e-2 * damped.spin.damping_ratio);
  EXPECT_NE(free.verdict, Verdict::stable_on_family);
}

TEST(Stability, SimulationConfirmsTheUndampedSpinEigenvalue) {
  const PaperEquilibrium& e = paper();
  const Model m = e.with_c_phi(0);
  const StabilityReport r = analyse_stability(m, e.X);
  // A small kick of the spin rate at the equilibrium.
  Vec5<double> kick = Vec5<double>::Zero();
  kick[4] = 1e-3;
  const SpinEnvelope p = spin_peaks(m, e.X, kick, 60.0);
  EXPECT_EQ(p.status, Status::held);
  // Skip the first 5 s, where the faster modes (|Re λ| ≥ 8/s) still show.
  std::vector<double> t, loga;
  for (size_t i = 0; i < p.t.size(); ++i)
    if (p.t[i] > 5) { t.push_back(p.t[i]); loga.push_back(p.log_amplitude[i]); }
  ASSERT_GT(t.size(), 50u);
  const double period = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  const double predicted_period = 2 * std::numbers::pi / r.spin.eigenvalue.imag();
  EXPECT_NEAR(period, predicted_period, 0.05 * predicted_period);
  const double rate = slope(t, loga);
  RecordProperty("simulated_period_s", std::to_string(period));
  RecordProperty("simulated_rate_per_s", std::to_string(rate));
  EXPECT_NEAR(rate, r.spin.eigenvalue.real(), 0.05 * std::abs(r.spin.eigenvalue.real()))
      << "simulated growth rate " << rate << " vs eigenvalue " << r.spin.eigenvalue;
}

TEST(Stability, SimulationConfirmsTheOverdampedSpinDecay) {
  const PaperEquilibrium& e = paper();
  const StabilityReport r = analyse_stability(e.model, e.X);
  ASSERT_EQ(r.spin.eigenvalue.imag(), 0.0);
  Vec5<double> nu = Vec5<double>::Zero();
  nu[4] = 1e-3;
  SimulationOptions opt;
  opt.t_end = 8;
  opt.dt_out = 0.01;
  opt.control.rtol = 1e-11;
  opt.control.atol = 1e-16;
  std::vector<double> t, logw;
  Workspace<double> ws;
  simulate(e.model, make_state(e.X, nu), opt, [&](double tt, const StateVector<double>& y) {
    evaluate_state(e.model, y, ws);
    // After 3 s the next slowest mode (Re λ ≈ −9/s) has decayed by e^-27.
    if (tt >= 3) { t.push_back(tt); logw.push_back(std::log(std::abs(ws.rates.omega_s[0]))); }
  });
  const double rate = slope(t, logw);
  RecordProperty("simulated_rate_per_s", std::to_string(rate));
  EXPECT_NEAR(rate, r.spin.eigenvalue.real(), 0.05 * std::abs(r.spin.eigenvalue.real()));
}

TEST(Stability, SweepValuesMoveTheSpinModeMonotonically) {
  const PaperEquilibrium& e = paper();
  double previous = -1;
  for (double c : {1e-6, 1e-5, 1e-4, 1e-3}) {
    const StabilityReport r = analyse_stability(e.with_c_phi(c), e.X);
    EXPECT_EQ(r.zero_count, 4) << c;
    EXPECT_EQ(r.verdict, Verdict::stable_on_family) << c;
    EXPECT_GT(r.spin.damping_ratio, previous) << c;
    previous = r.spin.damping_ratio;
  }
}

}  // namespace
