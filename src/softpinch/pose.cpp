#include "softpinch/pose.hpp"

#include <Eigen/LU>

#include "softpinch/constraints.hpp"
#include "softpinch/contact.hpp"
#include "softpinch/desired_compression.hpp"
#include "softpinch/dual.hpp"
#include "softpinch/number_text.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/rotation.hpp"

namespace softpinch {

template <class S>
Eigen::Matrix<S, 6, 1> pose_residual(const Parameters& p, const PoseSpec& spec, const Vec4<double>& quat,
                                     const Vec3<S>& q, const Vec3<S>& x) {
  FingerKinematics<S> k;
  compute_finger_kinematics(p, q, k);
  ContactGeometry<S> c;
  compute_contact_geometry(p, k, Configuration<S>{q, x, quat.cast<S>()}, c);
  Eigen::Matrix<S, 6, 1> r;
  r << c.dx1 - spec.dx1, c.dx2 - spec.dx2, (c.Y1 - c.Y2) - spec.dY, (c.Z1 - c.Z2) - spec.dZ,
      0.5 * (c.Y1 + c.Y2) - spec.mean_Y, 0.5 * (c.Z1 + c.Z2) - spec.mean_Z;
  return r;
}

template Eigen::Matrix<double, 6, 1> pose_residual(const Parameters&, const PoseSpec&, const Vec4<double>&,
                                                   const Vec3<double>&, const Vec3<double>&);


Pose build_initial_pose(const Parameters& p, const PoseSpec& input) {
  PoseSpec spec = input;
  const DesiredCompression dxd = desired_compression(p);
  if (std::isnan(spec.dx1)) spec.dx1 = dxd.dx1;
  if (std::isnan(spec.dx2)) spec.dx2 = dxd.dx2;
  if (!(spec.dx1 > 0 && spec.dx1 < p.r1))
    throw InvalidValue("dx1_0", format_digits(spec.dx1, 6), "0 < dx1_0 < r1 = " + format_digits(p.r1, 6) + " (or \"desired\")");
  if (!(spec.dx2 > 0 && spec.dx2 < p.r2))
    throw InvalidValue("dx2_0", format_digits(spec.dx2, 6), "0 < dx2_0 < r2 = " + format_digits(p.r2, 6) + " (or \"desired\")");
  const Vec4<double> quat = quaternion_exp(spec.rot0);

  // Starting guess: object midway between the roots, fingers leaning in to reach its faces.
  Vec3<double> x(0.5 * p.L, 0.5 * (p.l11 + p.l21) * 0.95, 0.0);
  const double reach1 = 0.5 * p.L - (p.l1 + p.r1 - spec.dx1);
  const double reach2 = 0.5 * p.L - (p.l2 + p.r2 - spec.dx2);
  Vec3<double> q(-std::asin(std::clamp(reach1 / p.l11, -0.9, 0.9)), 0.0,
                 std::asin(std::clamp(reach2 / p.l21, -0.9, 0.9)));

  using D = Dual<double>;
  constexpr int kMaxIterations = 60;
  const double tol = 1e-15;
  double res = 0;
  int it = 0;
  Eigen::Matrix<double, 6, 1> r = pose_residual<double>(p, spec, quat, q, x);
  for (; it < kMaxIterations; ++it) {
    res = r.cwiseAbs().maxCoeff();
    if (res <= tol) break;
    Eigen::Matrix<double, 6, 6> J;
    for (int j = 0; j < 6; ++j) {
      Vec3<D> qd = q.cast<D>(), xd = x.cast<D>();
      if (j < 3) qd[j].der = 1; else xd[j - 3].der = 1;
      const auto rd = pose_residual<D>(p, spec, quat, qd, xd);
      for (int i = 0; i < 6; ++i) J(i, j) = rd[i].der;
    }
    const Eigen::Matrix<double, 6, 1> step = J.fullPivLu().solve(-r);
    if (!step.allFinite()) break;
    // Backtracking keeps each iterate's residual decreasing.
    double alpha = 1;
    for (int ls = 0; ls < 30; ++ls, alpha *= 0.5) {
      const Vec3<double> qn = q + alpha * step.head<3>(), xn = x + alpha * step.tail<3>();
      const auto rn = pose_residual<double>(p, spec, quat, qn, xn);
      if (rn.cwiseAbs().maxCoeff() < res || ls == 29) { q = qn; x = xn; r = rn; break; }
    }
    if (res < 1e-12 && r.cwiseAbs().maxCoeff() >= res) break;  // at rounding level
  }
  res = r.cwiseAbs().maxCoeff();
  if (!(res <= 1e-12)) {
    throw PoseError("pose builder (Newton, MODEL.md section 15) did not converge: residual " + format_digits(res, 6) +
                    " m after " + std::to_string(it) + " iterations; check dx1_0, dx2_0, dY0, dZ0, mean_Y0, "
                    "mean_Z0 and rot0 (the fingers may not reach such a pose)");
  }
  Pose pose{{q, x, quat}, it, res};

  // The pose must be physical (§4).
  FingerKinematics<double> k;
  compute_finger_kinematics(p, q, k);
  ContactGeometry<double> c;
  compute_contact_geometry(p, k, pose.X, c);
  auto fail = [&](const std::string& what) { throw PoseError("initial pose is not physical: " + what); };
  if (!(std::abs(c.Y1) < 0.5 * p.h && std::abs(c.Y2) < 0.5 * p.h))
    fail("contacts at Y1 = " + format_digits(c.Y1, 6) + ", Y2 = " + format_digits(c.Y2, 6) + " m; allowed is |Y_i| < h/2 = " + format_digits(0.5 * p.h, 6) +
         " (set by mean_Y0 and dY0)");
  if (!(std::abs(c.Z1) < 0.5 * p.d && std::abs(c.Z2) < 0.5 * p.d))
    fail("contacts at Z1 = " + format_digits(c.Z1, 6) + ", Z2 = " + format_digits(c.Z2, 6) + " m; allowed is |Z_i| < d/2 = " + format_digits(0.5 * p.d, 6) +
         " (set by mean_Z0 and dZ0)");
  if (!(c.cos_rim1 > 0 && c.cos_rim2 > 0))
    fail("contact past the rim of a tip (angles " + format_digits(rim_angle_deg(c.cos_rim1), 6) + " and " +
         format_digits(rim_angle_deg(c.cos_rim2), 6) + " deg from the link axes; allowed is < 90)");
  return pose;
}

Vec5<double> initial_free_velocity(const Parameters& p, const Configuration<double>& X, const VelocitySpec& spec) {
  if (spec.at_rest()) return Vec5<double>::Zero();
  FingerKinematics<double> k;
  compute_finger_kinematics(p, X.q, k);
  ContactGeometry<double> c;
  compute_contact_geometry(p, k, X, c);
  auto frame_spin = [&](const Vec5<double>& nu) {
    const Vec9<double> v = admissible_velocity(p, k, c, nu);
    return (c.R * Vec3<double>(v.tail<3>()))[0];
  };
  Vec5<double> nu = Vec5<double>::Zero();
  nu.head<3>() = spec.joint_rates;
  const double s0 = frame_spin(nu);
  const double a = frame_spin(Vec5<double>::Unit(4));
  if (!(std::abs(a) >= 1e-3))
    throw PoseError("spin_rate0 = " + format_digits(spec.spin_rate, 6) + ": the object's spin omega_X turns it about the frame "
                    "x-axis at only " + format_digits(a, 6) + " rad/s per rad/s in this pose (rot0 tilts the faces' normal too far "
                    "from x); allowed is spin_rate0 = 0 there");
  nu[4] = (spec.spin_rate - s0) / a;
  return nu;
}

}  // namespace softpinch
