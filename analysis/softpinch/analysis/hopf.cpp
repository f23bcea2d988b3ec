#include "softpinch/analysis/hopf.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <numbers>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "softpinch/bracketed_root.hpp"
#include "softpinch/enum_names.hpp"
#include "softpinch/number_text.hpp"
#include "softpinch/stop_request.hpp"
#include "softpinch/analysis/chart.hpp"
#include "softpinch/analysis/equilibrium.hpp"

namespace softpinch::analysis {

namespace {

using Real = long double;
using RealMatrix = Eigen::Matrix<Real, kNz, kNz>;
using Complex = std::complex<Real>;
using ComplexMatrix = Eigen::Matrix<Complex, kNz, kNz>;
using ComplexVector = Eigen::Matrix<Complex, kNz, 1>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A number in a message.
std::complex<double> to_double(Complex z) {
  return {static_cast<double>(z.real()), static_cast<double>(z.imag())};
}

// The spin mode of J0 + c J1, everything c-independent computed once.
struct Pencil {
  RealMatrix J0, J1;
  Mat95<double> N;
  Vec9<double> mass;
  double zero_tolerance = 1e-9;

  SpinOfPencil spin(double c) const {
    SpinOfPencil s;
    const RealMatrix J = J0 + static_cast<Real>(c) * J1;
    if (!J.allFinite()) return s;
    s.matrix_norm = static_cast<double>(J.norm());
    Eigen::EigenSolver<RealMatrix> es(J, true);
    if (es.info() != Eigen::Success) return s;
    const auto ev = es.eigenvalues();
    const auto vec = es.eigenvectors();
    Real max_abs = 0;
    for (int i = 0; i < kNz; ++i) max_abs = std::max(max_abs, std::abs(ev[i]));
    // The largest kinetic-energy share in ω_X among the non-zero modes with Im ≥ 0, as
    // analyse_stability picks the spin mode.
    int best = -1;
    double best_share = -1;
    for (int i = 0; i < kNz; ++i) {
      if (std::abs(ev[i]) <= static_cast<Real>(zero_tolerance) * max_abs || ev[i].imag() < 0) continue;
      Eigen::Matrix<std::complex<double>, 9, 1> v;
      for (int k = 0; k < kNv; ++k) {
        std::complex<double> sum = 0;
        for (int a = 0; a < kNfree; ++a) sum += N(k, a) * to_double(vec(9 + a, i));
        v[k] = sum;
      }
      double total = 0;
      for (int k = 0; k < kNv; ++k) total += mass[k] * std::norm(v[k]);
      const double share = total > 0 ? mass[6] * std::norm(v[6]) / total : 0;
      if (share > best_share) {
        best_share = share;
        best = i;
      }
    }
    if (best < 0) return s;
    const Complex lambda = ev[best];
    const ComplexVector v = vec.col(best);
    // The left eigenvector (Jᵀ u = λ u) by two steps of inverse iteration, shifted a little
    // off λ so that the factorisation stays finite.
    const Complex shift = lambda + Complex(0, 1e-12L * std::max<Real>(std::abs(lambda), 1));
    const ComplexMatrix A = J.transpose().cast<Complex>() - shift * ComplexMatrix::Identity();
    const Eigen::PartialPivLU<ComplexMatrix> lu(A);
    ComplexVector u = v.conjugate();  // a start with a component along u
    for (int it = 0; it < 3; ++it) {
      u = lu.solve(u);
      const Real n = u.norm();
      if (!(n > 0) || !std::isfinite(static_cast<double>(n))) return s;
      u /= n;
    }
    const Complex uv = (u.transpose() * v)(0);
    if (std::abs(uv) == 0) return s;
    s.derivative = to_double(Complex((u.transpose() * J1.cast<Complex>() * v)(0)) / uv);
    s.eigenvalue = to_double(lambda);
    s.share = best_share;
    s.condition = static_cast<double>(u.norm() * v.norm() / std::abs(uv));
    // |u|ᵀ|J||v| / |uᵀv|: how far entry-wise relative errors ε in J move λ, at most ε times it.
    const Eigen::Matrix<Real, kNz, 1> au = u.cwiseAbs(), av = v.cwiseAbs();
    s.entrywise_sensitivity = static_cast<double>((au.transpose() * J.cwiseAbs() * av)(0) / std::abs(uv));
    s.found = std::isfinite(s.eigenvalue.real()) && std::isfinite(s.derivative.real());
    return s;
  }
};

Pencil make_pencil(const Model& m, const Configuration<double>& X, const DampingPencil& P, double zero_tolerance) {
  Pencil pencil;
  pencil.J0 = P.J0.cast<Real>();
  pencil.J1 = P.J1.cast<Real>();
  pencil.N = null_space_at(m, X);
  pencil.mass = mass_diagonal_at(m, X);
  pencil.zero_tolerance = zero_tolerance;
  return pencil;
}

// The bracket [a, b] of c_φ* and the Newton start c: a = 0 (growing); b from the Newton
// estimate at 0, grown tenfold until the spin decays there. False when H is finished (no
// bracket: its status and message say why).
bool bracket_crossing(const Pencil& pencil, const SpinOfPencil& s0, const HopfOptions& opt, DampingHopf& h, double& a,
                      double& b, double& c) {
  a = 0;
  b = 0;
  c = s0.derivative.real() < 0 ? -s0.eigenvalue.real() / s0.derivative.real() : 0;
  if (!(c > 0) || !std::isfinite(c)) c = 1e-12 * opt.c_max;
  c = std::min(c, opt.c_max);
  double trial = std::min(2 * c, opt.c_max);
  for (;;) {
    throw_if_stop_requested();  // locate_damping_hopf reports it as a failure; the caller sees the request
    const SpinOfPencil sc = pencil.spin(trial);
    ++h.iterations;
    if (!sc.found) {
      h.message = "lost the spin mode at c_phi = " + format_digits(trial, 10);
      return false;
    }
    if (sc.eigenvalue.real() < 0) {
      b = trial;
      break;
    }
    a = trial;
    if (trial >= opt.c_max) {
      h.status = HopfStatus::no_crossing_found;
      h.bracket_low = a;
      h.message = "the spin mode still grows at c_phi = c_max = " + format_digits(opt.c_max, 10);
      return false;
    }
    trial = std::min(10 * trial, opt.c_max);
  }
  if (!(c > a && c < b)) c = 0.5 * (a + b);
  return true;
}

// Newton on Re λ(c) = 0 from c, kept inside [a, b]; fills H's crossing and its precision.
void newton_in_bracket(const Pencil& pencil, const HopfOptions& opt, DampingHopf& h, double a, double b, double c) {
  SpinOfPencil sc;
  double last_step = INFINITY;
  bool converged = false;
  for (int it = 0; it < opt.max_iterations; ++it) {
    throw_if_stop_requested();
    sc = pencil.spin(c);
    ++h.iterations;
    if (!sc.found) {
      h.message = "lost the spin mode at c_phi = " + format_digits(c, 10);
      return;
    }
    const double f = sc.eigenvalue.real();
    if (f > 0) a = c;
    else if (f < 0) b = c;
    double next = f == 0 ? c : c - f / sc.derivative.real();
    if (!(next > a && next < b)) next = 0.5 * (a + b);
    last_step = std::abs(next - c);
    if (f == 0 || last_step <= opt.relative_tolerance * c || (b - a) <= opt.relative_tolerance * c) {
      converged = true;
      last_step = std::min(last_step, b - a);
      break;
    }
    c = next;
  }
  h.c_star = c;
  h.eigenvalue = sc.eigenvalue;
  h.frequency_hz = sc.eigenvalue.imag() / (2 * std::numbers::pi);
  h.re_derivative = sc.derivative.real();
  h.spin_share = sc.share;
  h.relative_precision = last_step / c;
  h.rounding_floor =
      std::numeric_limits<double>::epsilon() * sc.entrywise_sensitivity / std::abs(c * sc.derivative.real());
  h.bracket_low = a;
  h.bracket_high = b;
  if (!converged) {
    h.message = "no convergence in " + std::to_string(opt.max_iterations) + " steps (last |dc|/c = " +
                format_digits(h.relative_precision, 10) + ")";
    return;
  }
  if (!(sc.eigenvalue.imag() > 0)) {  // a real eigenvalue through 0 is no Hopf point
    h.message = "the spin mode is real where Re lambda = 0 (c_phi = " + format_digits(c, 10) + "): no Hopf crossing";
    return;
  }
  h.status = HopfStatus::located;
  h.message = "located: Re lambda_spin = 0 at c_phi = " + format_digits(c, 10) + " after " +
              std::to_string(h.iterations) + " eigenvalue problems";
}

DampingHopf locate(const Model& m, const Configuration<double>& X, const HopfOptions& opt) {
  DampingHopf h;
  if (!(opt.reference_c > 0) || !(opt.c_max > 0) || !(opt.relative_tolerance > 0)) {
    h.message = "options: reference_c, c_max and relative_tolerance must be positive";
    return h;
  }
  const DampingPencil P = damping_pencil(m, X, opt.reference_c);
  if (!P.J0.allFinite() || !P.J1.allFinite()) {
    h.message = "the Jacobian is not finite at this configuration";
    return h;
  }
  // The affine form checked at a third value of c_φ.
  {
    const double c = m.p.c_phi > 0 && m.p.c_phi != opt.reference_c ? m.p.c_phi : 10 * opt.reference_c;
    const Matrix14 Jc = closed_loop_jacobian(with_spin_damping(m, c), X);
    h.affinity_error = (Jc - (P.J0 + c * P.J1)).cwiseAbs().maxCoeff() / Jc.cwiseAbs().maxCoeff();
  }
  const Pencil pencil = make_pencil(m, X, P, opt.zero_tolerance);

  const SpinOfPencil s0 = pencil.spin(0);
  if (!s0.found) {
    h.message = "no spin mode at c_phi = 0 (no non-zero eigenvalue with a share in omega_X)";
    return h;
  }
  h.re_at_zero = s0.eigenvalue.real();
  h.im_at_zero = s0.eigenvalue.imag();
  if (s0.eigenvalue.real() <= 0) {
    h.status = HopfStatus::spin_stable_without_damping;
    h.eigenvalue = s0.eigenvalue;
    h.spin_share = s0.share;
    h.re_derivative = s0.derivative.real();
    h.frequency_hz = s0.eigenvalue.imag() / (2 * std::numbers::pi);
    h.message = "the spin mode is stable at c_phi = 0 (Re lambda = " + format_digits(s0.eigenvalue.real(), 10) +
                " 1/s): no crossing for c_phi >= 0";
    return h;
  }
  double a = 0, b = 0, c = 0;
  if (bracket_crossing(pencil, s0, opt, h, a, b, c)) newton_in_bracket(pencil, opt, h, a, b, c);
  return h;
}

// Re λ_spin(k, 0) of model M at X, or NaN.
double re_at_zero(const Model& m, const Configuration<double>& X, const HopfOptions& opt) {
  const DampingPencil P = damping_pencil(m, X, opt.reference_c);
  const SpinOfPencil s = make_pencil(m, X, P, opt.zero_tolerance).spin(0);
  return s.found ? s.eigenvalue.real() : kNaN;
}

double re_at_zero(const CurveInput& p, const HopfOptions& opt) { return re_at_zero(p.model, p.X, opt); }

}  // namespace

constexpr Named<HopfStatus> kHopfStatusNames[] = {
    {HopfStatus::located, "located"}, {HopfStatus::spin_stable_without_damping, "spin_stable_without_damping"},
    {HopfStatus::no_crossing_found, "no_crossing_found"}, {HopfStatus::failed, "failed"}};

std::string_view hopf_status_name(HopfStatus s) { return name_in(kHopfStatusNames, s); }

Model with_spin_damping(const Model& m, double c) {
  Parameters p = m.p;
  p.c_phi = c;
  return Model(p, m.q0);
}

DampingPencil damping_pencil(const Model& m, const Configuration<double>& X, double reference_c) {
  DampingPencil P;
  P.J0 = closed_loop_jacobian(with_spin_damping(m, 0), X);
  P.J1 = (closed_loop_jacobian(with_spin_damping(m, reference_c), X) - P.J0) / reference_c;
  return P;
}

SpinOfPencil spin_of_pencil(const Model& m, const Configuration<double>& X, const Matrix14& J0, const Matrix14& J1,
                            double c, double zero_tolerance) noexcept {
  try {
    return make_pencil(m, X, DampingPencil{J0, J1}, zero_tolerance).spin(c);
  } catch (const std::exception&) {
    return {};
  }
}

DampingHopf locate_damping_hopf(const Model& m, const Configuration<double>& X, const HopfOptions& opt) noexcept {
  try {
    return locate(m, X, opt);
  } catch (const std::exception& e) {
    DampingHopf h;
    h.message = std::string("failed: ") + e.what();
    return h;
  } catch (...) {
    DampingHopf h;
    h.message = "failed: an unknown error";
    return h;
  }
}

DampingHopf locate_damping_hopf_with_error(const Model& m, const Configuration<double>& X,
                                           const HopfOptions& opt) noexcept {
  DampingHopf h = locate_damping_hopf(m, X, opt);
  if (h.status != HopfStatus::located) return h;
  try {
    const Equilibrium again = polish_equilibrium(m, X);
    if (!again.converged) return h;
    const DampingHopf moved = locate_damping_hopf(m, again.X, opt);
    if (moved.status != HopfStatus::located) return h;
    h.c_star_error = h.c_star * std::max(h.relative_precision, h.rounding_floor) + std::abs(moved.c_star - h.c_star);
  } catch (...) {  // the error stays unknown
  }
  return h;
}

std::vector<HopfCurvePoint> damping_hopf_curve(const std::vector<CurveInput>& points, const HopfOptions& opt) noexcept {
  std::vector<HopfCurvePoint> curve;
  try {
    curve.reserve(points.size());
    for (const CurveInput& p : points) {
      if (stop_requested()) break;  // what was computed is returned; the caller sees the request
      curve.push_back({p.parameter, locate_damping_hopf(p.model, p.X, opt)});
    }
  } catch (...) {  // only an allocation can throw here; what was computed is returned
  }
  return curve;
}

namespace {

// Refines the zero of Re λ_spin(k, 0) bracketed by (k0, f0) and (k1, f1) with the one
// bracketed root finder; a failed branch point leaves the secant estimate of the last bracket.
// The zero's error (HopfCurveZero::error) from the branch point AT at the root B, the other end
// of the bracket C, the slope dk/dRe λ across the first bracket (the last one is too narrow:
// its Re λ differ by little more than rounding).
void zero_error(HopfCurveZero& z, const CurveInput& at, const RootSample& b, const RootSample& c, double dk_df,
                const HopfOptions& opt) {
  if (!at.converged) return;
  const CurveShift& Z = *at.converged;
  const double f_z = re_at_zero(Z.model, Z.X, opt);
  if (!std::isfinite(f_z)) return;
  const double dk = (Z.parameter - b.s) - (f_z - b.g) * dk_df;
  z.error = 2 * std::abs(dk) / Z.factor + std::abs(c.s - b.s);  // twice the first order, as the branch's own
  z.refined = z.located && Z.within_tolerance;
}

void refine_curve_zero(HopfCurveZero& z, double k0, double f0, double k1, double f1, const BranchPointAt& point_at,
                       double tolerance, int max_iterations, const HopfOptions& opt) {
  double failed_at = kNaN;
  std::vector<CurveInput> evaluated;  // the branch points asked for, for the root's error
  const BrentOutcome<RootSample> r = brent_root(
      RootSample{k0, f0}, RootSample{k1, f1}, RootTolerance{0, tolerance}, max_iterations,
      [&](double k) -> std::optional<RootSample> {
        std::optional<CurveInput> p = point_at(k);
        const double f = p ? re_at_zero(*p, opt) : kNaN;
        if (!std::isfinite(f)) {
          failed_at = k;
          return std::nullopt;
        }
        evaluated.push_back(std::move(*p));
        return RootSample{k, f};
      });
  const bool failed = r.status == RootStatus::evaluation_failed;
  const RootSample &b = r.best, &c = r.other;
  z.iterations = r.evaluations;
  z.located = r.converged();
  z.refined = false;
  if (!failed) {
    std::optional<CurveInput> at;
    for (const CurveInput& e : evaluated)
      if (e.parameter == b.s) at = e;
    if (!at) at = point_at(b.s);  // an end of the first bracket: a branch point
    if (at && f1 != f0) zero_error(z, *at, b, c, (k1 - k0) / (f1 - f0), opt);
  }
  z.parameter = failed ? b.s - b.g * (c.s - b.s) / (c.g - b.g) : b.s;
  z.low = std::min(b.s, c.s);
  z.high = std::max(b.s, c.s);
  z.re_low = b.s < c.s ? b.g : c.g;
  z.re_high = b.s < c.s ? c.g : b.g;
  if (failed)
    z.message = "point_at gave no branch point with a spin mode at " + format_digits(failed_at, 10) +
                "; secant estimate of the last bracket";
  else if (z.located)
    z.message = "located (Brent): Re lambda_spin(k, 0) = 0 after " + std::to_string(z.iterations) + " branch points" +
                (z.refined ? ", on a branch within its path tolerance"
                           : "; the branch's path error there is unknown or above its tolerance");
  else
    z.message = "not refined within " + std::to_string(max_iterations) + " branch points";
}

}  // namespace

std::vector<HopfCurveZero> hopf_curve_zeros(const std::vector<HopfCurvePoint>& curve, const BranchPointAt& point_at,
                                            double tolerance, int max_iterations, const HopfOptions& opt) noexcept {
  std::vector<HopfCurveZero> zeros;
  try {
    // Neighbours among the points with a spin mode at c = 0.
    int previous = -1;
    for (int i = 0; i < static_cast<int>(curve.size()); ++i) {
      const double re = curve[i].hopf.re_at_zero;
      if (!std::isfinite(re)) continue;
      if (previous >= 0) {
        const double re_prev = curve[previous].hopf.re_at_zero;
        if ((re_prev > 0) != (re > 0)) {
          HopfCurveZero z;
          const double k0 = curve[previous].parameter, k1 = curve[i].parameter, f0 = re_prev, f1 = re;
          z.low = std::min(k0, k1);
          z.high = std::max(k0, k1);
          z.re_low = k0 < k1 ? f0 : f1;
          z.re_high = k0 < k1 ? f1 : f0;
          z.parameter = k0 - f0 * (k1 - k0) / (f1 - f0);
          z.message = "bracketed between two branch points (secant estimate)";
          if (point_at) refine_curve_zero(z, k0, f0, k1, f1, point_at, tolerance, max_iterations, opt);
          zeros.push_back(z);
        }
      }
      previous = i;
    }
  } catch (const std::exception& e) {
    HopfCurveZero z;
    z.message = std::string("failed: ") + e.what();
    zeros.push_back(z);
  } catch (...) {
  }
  return zeros;
}

}  // namespace softpinch::analysis
