#include "softpinch/analysis/family_member.hpp"

#include <cmath>
#include <numbers>

#include <Eigen/LU>

#include "softpinch/analysis/balance.hpp"
#include "softpinch/analysis/hopf.hpp"

namespace softpinch::analysis {

double spin_angle_of(const Configuration<double>& X) {
  const Mat3<double> R = rotation_matrix(Vec4<double>(X.quat));
  return std::atan2(R(2, 1), R(1, 1));
}

MemberCoordinates member_coordinates(const Model& m, const Configuration<double>& X) {
  Workspace<double> ws;
  compute_positions(m, X, ws);
  const ContactGeometry<double>& c = ws.geo;
  MemberCoordinates mc;
  mc.dY = c.Y1 - c.Y2;
  mc.dZ = c.Z1 - c.Z2;
  mc.Yc = 0.5 * (c.Y1 + c.Y2);
  mc.Zc = 0.5 * (c.Z1 + c.Z2);
  mc.spin_angle = spin_angle_of(X);
  mc.q = X.q;
  mc.potential = potential_energy(m, X, ws);
  return mc;
}

namespace {

bool physical(const Model& m, const Configuration<double>& X) {
  Workspace<double> ws;
  compute_positions(m, X, ws);
  return (contact_margins(m.p, ws.geo).array() > 0).all();
}

// The scaled size of a step N ξ: radians for angles, metres over 1 cm for positions (the
// equilibrium movement's units).
double scaled_size(const Vec9<double>& d) {
  double s = 0;
  for (int i = 0; i < kNv; ++i) s = std::max(s, std::abs(d[i]) / (i >= 3 && i < 6 ? 0.01 : 1.0));
  return s;
}

}  // namespace

FamilyMember member_of(const Model& m, const Configuration<double>& X_mean, const MemberOptions& opt) {
  FamilyMember f;
  f.X = X_mean;
  f.X.quat.normalize();
  if (!physical(m, f.X)) {
    f.message = "the mean configuration is not physical";
    return f;
  }
  const Mat95<double> N = null_space_at(m, f.X);
  const Configuration<double> base = f.X;
  f.balance_residual = balance_residual(m, f.X);
  while (f.balance_residual > opt.tolerance && f.iterations < opt.max_iterations) {
    const BalanceLinearisation lin = balance_linearisation(m, f.X);
    const Eigen::Matrix<double, 5, 5> JN = lin.J * N;
    Eigen::PartialPivLU<Eigen::Matrix<double, 5, 5>> lu(JN);
    Vec5<double> step = -lu.solve(lin.r);
    if (!step.allFinite()) {
      f.message = "the balance Jacobian along the admissible directions is singular";
      return f;
    }
    const double size = scaled_size(Vec9<double>(N * step));
    if (size > opt.max_step) step *= opt.max_step / size;
    f.xi += step;
    f.X = retract(base, Vec9<double>(N * f.xi));
    f.X.quat.normalize();
    ++f.iterations;
    if (!physical(m, f.X)) {
      f.message = "the search along the admissible directions left the physical region";
      return f;
    }
    const double r = balance_residual(m, f.X);
    // Rounding reached: the residual no longer falls.
    if (!(r < f.balance_residual) && r < 1e3 * opt.tolerance) {
      f.balance_residual = std::min(r, f.balance_residual);
      break;
    }
    f.balance_residual = r;
  }
  f.found = f.balance_residual <= 1e3 * opt.tolerance;
  if (!f.found) f.message = "Newton along the admissible directions did not converge (balance residual " +
                            std::to_string(f.balance_residual) + ")";
  return f;
}

MemberSpin member_spin(const Model& m, const Configuration<double>& X) {
  MemberSpin s;
  const StabilityReport r = analyse_stability(m, X);
  s.eigenvalue = r.spin.eigenvalue;
  s.frequency_hz = r.spin.frequency_hz;
  s.verdict = r.verdict;
  bool found = r.spin.index >= 0;
  if (m.p.c_phi == 0) {
    s.eigenvalue_undamped = s.eigenvalue;
  } else {
    const StabilityReport r0 = analyse_stability(with_spin_damping(m, 0.0), X);
    s.eigenvalue_undamped = r0.spin.eigenvalue;
    found = found && r0.spin.index >= 0;
  }
  s.found = found;
  return s;
}

}  // namespace softpinch::analysis
