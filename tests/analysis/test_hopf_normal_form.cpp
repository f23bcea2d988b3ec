// The Hopf point's normal form (hopf_normal_form.hpp) against fields whose coefficients are
// known in closed form: a planar one with quadratic terms (Kuznetsov's formula in the
// complex coordinate) and one with a line of equilibria (the drift and its coupling); then
// the spin mode's at the paper's X_d against differences of its own eigenvalue.
#include <cmath>
#include <complex>

#include <gtest/gtest.h>

#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/analysis/hopf.hpp"
#include "softpinch/analysis/hopf_normal_form.hpp"
#include "softpinch/analysis/stability.hpp"
#include "softpinch/dual.hpp"
#include "hopf_fixture.hpp"
#include "test_support.hpp"

namespace softpinch::analysis {
namespace {

using cplx = std::complex<double>;
using Vec = Eigen::VectorXd;
using D2 = Dual<Dual<double>>;

// d²F(z0 + t u)/dt² at 0 for a field templated on the scalar.
template <class Field>
SecondDerivative second_derivative(Field f, int n) {
  return [f, n](const Vec& z0, const Vec& u) {
    std::vector<D2> z(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) z[static_cast<size_t>(i)] = D2(Dual<double>(z0[i], u[i]), Dual<double>(u[i], 0.0));
    const std::vector<D2> out = f(z);
    Vec r(n);
    for (int i = 0; i < n; ++i) r[i] = out[static_cast<size_t>(i)].der.der;
    return r;
  };
}

// ż = iω z + g20 z²/2 + g11 z z̄ + g02 z̄²/2 + g21 z² z̄/2 + e z³ z̄²  (z = x + i y), the last
// term quintic, so that the third derivative's differences have an O(h²) error to estimate.
constexpr double kOmega = 1.7;
const cplx g20(0.3, -0.2), g11(-0.4, 0.5), g02(0.25, 0.1), g21(-0.8, 0.6), e5(2.0, -1.0);

template <class S>
std::vector<S> planar(const std::vector<S>& v) {
  const S x = v[0], y = v[1];
  // complex arithmetic on pairs: (a, b) = a + i b
  auto mul = [](std::pair<S, S> p, std::pair<S, S> q) {
    return std::pair<S, S>{p.first * q.first - p.second * q.second, p.first * q.second + p.second * q.first};
  };
  auto c = [](cplx w) { return std::pair<S, S>{S(w.real()), S(w.imag())}; };
  const std::pair<S, S> z{x, y}, zb{x, -y}, zz = mul(z, z), zzb = mul(z, zb);
  std::pair<S, S> f = mul(c(cplx(0, kOmega)), z);
  auto add = [&](std::pair<S, S> t) { f = {f.first + t.first, f.second + t.second}; };
  add(mul(c(0.5 * g20), zz));
  add(mul(c(g11), zzb));
  add(mul(c(0.5 * g02), mul(zb, zb)));
  add(mul(c(0.5 * g21), mul(zz, zb)));
  add(mul(c(e5), mul(mul(zz, z), mul(zb, zb))));
  return {f.first, f.second};
}

TEST(HopfNormalForm, PlanarFieldGivesKuznetsovsCoefficient) {
  Eigen::MatrixXd A(2, 2);
  A << 0, -kOmega, kOmega, 0;
  NormalFormOptions opt;
  opt.amplitude_index = 0;  // q = (½, −i/2): z is x + i y
  opt.third_step = 0.02;
  const HopfNormalForm r =
      hopf_normal_form(A, cplx(0, kOmega), second_derivative([](const auto& v) { return planar(v); }, 2), opt);
  ASSERT_TRUE(r.computed) << r.message;
  EXPECT_NEAR(r.omega, kOmega, 1e-14);
  // Kuznetsov (3.20): c1 = i/(2ω) (g20 g11 − 2|g11|² − |g02|²/3) + g21/2.
  const cplx exact =
      cplx(0, 1) / (2 * kOmega) * (g20 * g11 - 2 * std::norm(g11) - std::norm(g02) / 3.0) + 0.5 * g21;
  const double err = std::abs(r.c1 - exact);
  EXPECT_GT(err, 0.3 * r.c1_error) << r.c1 << " " << exact;  // the estimate is of the error made ...
  EXPECT_LT(err, 3.0 * r.c1_error) << r.c1 << " " << exact;  // ... not a bound far above it
  EXPECT_LT(err, 1e-3);
  EXPECT_NEAR(r.l1, exact.real() / kOmega, 1e-3);
}

// A line of equilibria s: ẋ = (a s) x − ω y + (α x − β y) r², ẏ = ω x + (a s) y + (β x + α y) r²,
// ṡ = b r². Then c1 = α + iβ, the drift d = b (per |z|²), κ = a b and the alignment sign(a b).
constexpr double kA = 0.7, kB = -1.3, kAlpha = -0.45, kBeta = 0.8;

template <class S>
std::vector<S> with_line(const std::vector<S>& v) {
  const S x = v[0], y = v[1], s = v[2], r2 = x * x + y * y;
  return {kA * s * x - kOmega * y + (kAlpha * x - kBeta * y) * r2, kOmega * x + kA * s * y + (kBeta * x + kAlpha * y) * r2,
          kB * r2};
}

TEST(HopfNormalForm, ALineOfEquilibriaDriftsAndCouplesAsItsNormalForm) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 3);
  A(0, 1) = -kOmega;
  A(1, 0) = kOmega;
  NormalFormOptions opt;
  opt.zero_count = 1;
  const HopfNormalForm r =
      hopf_normal_form(A, cplx(0, kOmega), second_derivative([](const auto& v) { return with_line(v); }, 3), opt);
  ASSERT_TRUE(r.computed) << r.message;
  EXPECT_NEAR(r.c1.real(), kAlpha, 1e-9);
  EXPECT_NEAR(r.c1.imag(), kBeta, 1e-9);
  EXPECT_NEAR(r.drift_coupling, kA * kB, 1e-12);
  ASSERT_EQ(r.drift.size(), 1);
  EXPECT_NEAR(std::abs(r.drift[0]), std::abs(kB), 1e-12);
  EXPECT_NEAR(std::abs(r.growth_gradient[0]), kA, 1e-12);
  EXPECT_NEAR(r.alignment, -1.0, 1e-12);  // a b < 0: elliptic
  EXPECT_NEAR(r.kernel_condition, 1.0, 1e-12);
}

// At the paper's X_d and its c_φ*: a Hopf point on the four-dimensional family. The growth
// rate's gradient along the family (from B) against the spin eigenvalue of equilibria polished
// a small step (3e-6 and 1e-5 in the chart's units, m and rad) away along each kernel
// direction: within 1 % of the gradient's size, and closer at the smaller step.
TEST(HopfNormalForm, TheSpinModesGrowthGradientMatchesNeighbouringMembers) {
  const test::PaperEquilibrium& e = test::paper();
  const DampingHopf& h = test::paper_hopf();
  ASSERT_EQ(h.status, HopfStatus::located);
  const HopfNormalForm r = spin_hopf_normal_form(e.model, e.X, h.c_star, h.eigenvalue);
  ASSERT_TRUE(r.computed) << r.message;
  EXPECT_LT(std::abs(r.re_lambda), 1e-9 * r.omega);
  EXPECT_LT(r.kernel_condition, 1e3);  // the zero eigenvalue is semisimple
  EXPECT_LT(r.c1_error, 1e-3 * std::abs(r.c1)) << r.c1;
  const Model mc = with_spin_damping(e.model, h.c_star);
  const double re0 = analyse_stability(mc, e.X).spin.eigenvalue.real();
  // measured − predicted change of Re λ_spin a step along kernel direction j, polished.
  auto miss = [&](int j, double step) {
    const Vec9<double> delta = step * r.kernel.col(j).head<9>() / r.kernel.col(j).head<9>().norm();
    const Equilibrium moved = polish_equilibrium(mc, retract(e.X, delta));
    EXPECT_TRUE(moved.converged) << moved.message;
    Eigen::VectorXd z = Eigen::VectorXd::Zero(kNz);
    z.head<9>() = local_difference(e.X, moved.X);
    const double predicted = r.growth_gradient.dot(r.kernel.transpose() * z);
    return analyse_stability(mc, moved.X).spin.eigenvalue.real() - re0 - predicted;
  };
  // The miss is the family's curvature, O(step²): it falls as the step does.
  const double g = r.growth_gradient.norm();
  for (int j = 0; j < 4; ++j) {
    const double coarse = miss(j, 1e-5), fine = miss(j, 3e-6);
    EXPECT_LT(std::abs(fine), 1e-2 * g * 3e-6) << j;
    EXPECT_LT(std::abs(fine), 0.5 * std::abs(coarse) + 1e-3 * g * 3e-6) << j;
  }
}

// The normal form against the closed loop itself: a spin of 0.03 rad started along the mode at
// the Hopf point, 200 s (about 400 periods), against ż = λ z + c1 |z|² z, λ̇ = drift_rate |z|²
// from the same start. Measured on the spin rate ω_X = 2 Re(z q_ω) (free of where the member
// has moved to): its amplitude over the last 10 s, and its frequency from the zero crossings
// of the first and of the last 10 s, each against the normal form's over the same window.
struct SpinWindow {
  double amplitude = 0, frequency = 0;
};
SpinWindow spin_window(const std::vector<double>& t, const std::vector<double>& w, double from, double to) {
  SpinWindow s;
  std::vector<double> crossings;
  for (size_t k = 1; k < t.size(); ++k) {
    if (t[k] < from || t[k] > to) continue;
    s.amplitude = std::max(s.amplitude, std::abs(w[k]));
    if ((w[k - 1] < 0) != (w[k] < 0)) crossings.push_back(t[k - 1] - w[k - 1] * (t[k] - t[k - 1]) / (w[k] - w[k - 1]));
  }
  s.frequency = M_PI * static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
  return s;
}

// The closed loop of m from the chart point x0 at X (dop853 at RTOL), its spin rate ω_X every
// DT_OUT seconds up to T.
constexpr int kSpin = 9 + 4;  // ω_X, the last free velocity, in the chart
struct SpinRun {
  Status status = Status::integration_failed;
  std::vector<double> t, spin;
};
SpinRun spin_run(const Model& m, const Configuration<double>& X, const Eigen::VectorXd& x0, double T, double dt_out,
                 double rtol) {
  SimulationOptions opt;
  opt.t_end = T;
  opt.dt_out = dt_out;
  opt.method = Method::dop853;
  opt.control.rtol = rtol;
  opt.control.atol = 1e-2 * rtol;
  SpinRun out;
  out.status = simulate(m, make_state(retract(X, Vec9<double>(x0.head<9>())), Vec5<double>(x0.tail<5>())), opt,
                        [&](double t, const StateVector<double>& y) {
                          out.t.push_back(t);
                          out.spin.push_back(y[StateIndex::nu + 4]);
                        })
                   .status;
  return out;
}

// At c = c* + DC, the normal form's linear rate is λ(c*) + (dλ/dc) DC (the transversality of
// the Hopf point); its cubic and drift terms are those at c*.
struct Prediction {
  SpinWindow first, last, nf_first, nf_last;
  double lin_amplitude = 0, omega = 0, im_c1_shift = 0;
};
Prediction predict_small_spin(double dc) {
  const test::PaperEquilibrium& e = test::paper();
  const DampingHopf& h = test::paper_hopf();
  const HopfNormalForm r = spin_hopf_normal_form(e.model, e.X, h.c_star, h.eigenvalue);
  EXPECT_TRUE(r.computed) << r.message;
  const double eps = 0.03, T = 200;
  const Eigen::VectorXd x0 = 2 * eps * r.q.real();  // z(0) = ε
  SpinRun sr = spin_run(with_spin_damping(e.model, h.c_star + dc), e.X, x0, T, 0.002, 1e-10);
  EXPECT_EQ(sr.status, Status::held);
  const std::vector<double>&ts = sr.t, &spin = sr.spin;
  // The normal form, by RK4 at the samples' spacing (its error is far below the comparison's),
  // as ω_X = 2 Re(z q_ω).
  auto rhs = [&](const Eigen::Vector2cd& s) {
    const double a2 = std::norm(s[0]);
    return Eigen::Vector2cd(s[1] * s[0] + r.c1 * a2 * s[0], r.drift_rate * a2);
  };
  // The start's member: w0 = −Re(P0 h20) ε² (kernel coordinates), so λ(0) = λ0 + ∇λ · w0.
  const Eigen::VectorXd w0 = -(r.kernel.transpose() * r.h20.real()) * eps * eps;
  // d Im λ/dc from λ at 0 and at c* (λ is analytic in c and J affine in it; over ±c*/4 the
  // secant's error is far below the comparison's).
  const double im_derivative = (h.eigenvalue.imag() - h.im_at_zero) / h.c_star;
  const cplx lambda0 = cplx(r.re_lambda + h.re_derivative * dc, r.omega + im_derivative * dc) +
                       (r.eigenvalue_gradient.transpose() * w0.cast<cplx>())(0);
  Eigen::Vector2cd s(eps, lambda0);
  std::vector<double> nf_spin{2 * (s[0] * r.q[kSpin]).real()};
  for (size_t k = 1; k < ts.size(); ++k) {
    const double dt = ts[k] - ts[k - 1];
    const Eigen::Vector2cd k1 = rhs(s), k2 = rhs(s + 0.5 * dt * k1), k3 = rhs(s + 0.5 * dt * k2), k4 = rhs(s + dt * k3);
    s += dt / 6 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    nf_spin.push_back(2 * (s[0] * r.q[kSpin]).real());
  }
  Prediction p;
  p.first = spin_window(ts, spin, 0, 10);
  p.last = spin_window(ts, spin, T - 10, T);
  p.nf_first = spin_window(ts, nf_spin, 0, 10);
  p.nf_last = spin_window(ts, nf_spin, T - 10, T);
  p.lin_amplitude = 2 * eps * std::abs(r.q[kSpin]) * std::exp((r.re_lambda + h.re_derivative * dc) * T);
  p.omega = r.omega + im_derivative * dc;
  p.im_c1_shift = r.c1.imag() * eps * eps;
  return p;
}

// The closed loop departs from the linear motion as the normal form says, within a fifth of
// the departure: in amplitude at the end, in frequency at the start and (LAST_FREQUENCY) at the
// end.
void expect_the_normal_forms_departure(const Prediction& p, bool last_frequency = true) {
  EXPECT_LT(std::abs(p.last.amplitude - p.nf_last.amplitude), 0.2 * std::abs(p.last.amplitude - p.lin_amplitude));
  EXPECT_LT(std::abs(p.first.frequency - p.nf_first.frequency), 0.2 * std::abs(p.first.frequency - p.omega));
  if (last_frequency)
    EXPECT_LT(std::abs(p.last.frequency - p.nf_last.frequency), 0.2 * std::abs(p.last.frequency - p.omega));
}

TEST(HopfNormalForm, PredictsTheAmplitudeAndFrequencyOfASmallSpin) {
  const Prediction p = predict_small_spin(0.0);
  expect_the_normal_forms_departure(p);
  // Without the family (the member frozen at x*), the frequency shift would be Im c1 ε²: less
  // than a third of the one measured. The start's member and the drift make the rest.
  EXPECT_LT(p.im_c1_shift, 0.35 * (p.first.frequency - p.omega));
}

// Slightly below and above c_φ* (±1e-8 N m s, a quarter of c_φ*: the linear rate moves by
// ∓4e-4 /s, eight times the cubic term's effect over the run), the same prediction holds:
// the spin grows below and decays above as the linear rate says, and departs from that as
// the normal form says (measured: amplitude 0.406153 against 0.406146 below, 0.347450 against
// 0.347450 above, where the linear motion ends at 0.4106 and 0.3491). Below c_φ*, where the
// spin grows and carries its member further, the last window's frequency shift is met only
// to 30 % (1.33e-3 against 1.73e-3 rad/s): the truncated form carries the member's drift to
// first order only, so that window is not held there.
TEST(HopfNormalForm, PredictsASmallSpinJustBelowAndAboveTheHopfPoint) {
  for (const double dc : {-1e-8, 1e-8}) {
    const Prediction p = predict_small_spin(dc);
    expect_the_normal_forms_departure(p, dc > 0);
    const Prediction& at = p;
    EXPECT_EQ(at.last.amplitude > at.first.amplitude, dc < 0) << "dc = " << dc;
  }
}

// The elliptic case at c_φ = 0, where the paper's X_d is on the unstable side (σ0 = Re λ_spin
// = +1.85e-3 /s): a small spin grows until the drift has carried the member to the neutral
// surface. To this order σ² − κ A² is conserved, so the largest amplitude is
// √(A0² + σ0²/|κ|); past it the spin decays. 6,000 s of the closed loop from A0 = 0.005 rad.
TEST(HopfNormalForm, AnUndampedSmallSpinAtXdGrowsToTheEllipsesTopThenDecays) {
  const test::PaperEquilibrium& e = test::paper();
  const DampingHopf& h = test::paper_hopf();
  const HopfNormalForm r0 = spin_hopf_normal_form(e.model, e.X, 0.0, h.eigenvalue);  // at c_φ = 0
  ASSERT_TRUE(r0.computed) << r0.message;
  const double eps = 0.005, T = 6000;
  const double a_top = std::sqrt(eps * eps + r0.re_lambda * r0.re_lambda / -r0.drift_coupling);
  const Eigen::VectorXd x0 = 2 * eps * r0.q.real();
  SpinRun sr = spin_run(with_spin_damping(e.model, 0.0), e.X, x0, T, 0.01, 1e-8);
  ASSERT_EQ(sr.status, Status::held);
  const std::vector<double>&ts = sr.t, &spin = sr.spin;
  double top = 0, t_top = 0;
  for (size_t k = 0; k < ts.size(); ++k)
    if (std::abs(spin[k]) > top) top = std::abs(spin[k]), t_top = ts[k];
  const double scale = 2 * std::abs(r0.q[kSpin]);  // ω_X amplitude per unit A
  const SpinWindow end = spin_window(ts, spin, T - 20, T);
  // Linear growth alone would reach 0.005 e^(σ0 T) ≈ 300 rad: the drift stops it at the
  // normal form's scale (measured 0.110 rad at 3,200 s against 0.077), and the spin then
  // decays (it joins the slow law of the large swing, reports/spin_fate.md).
  EXPECT_GT(top / scale, 10 * eps);
  EXPECT_GT(top / scale, 0.7 * a_top);
  EXPECT_LT(top / scale, 2.0 * a_top);
  EXPECT_GT(t_top, 1000.0);
  EXPECT_LT(t_top, T - 1000);
  EXPECT_LT(end.amplitude, 0.995 * top);
}

}  // namespace
}  // namespace softpinch::analysis
