// The initial pose builder of MODEL.md §15.
//
// Given R(0), the compressions Δx_i(0), the differences Y1 − Y2 and Z1 − Z2 and the
// contacts' mean position ((Y1 + Y2)/2, (Z1 + Z2)/2), Newton's method solves the six
// equations for the six unknowns q(0), x(0). The Jacobian is exact (dual numbers).
#pragma once

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "softpinch/parameters.hpp"
#include "softpinch/types.hpp"

namespace softpinch {

struct PoseSpec {
  Vec3<double> rot0 = Vec3<double>::Zero();  // rotation vector of R(0), frame [rad]
  double dx1 = std::numeric_limits<double>::quiet_NaN();  // Δx_1(0); NaN: Δx_d1
  double dx2 = std::numeric_limits<double>::quiet_NaN();  // Δx_2(0); NaN: Δx_d2
  double dY = -2.2e-3;      // Y1 − Y2 [m]
  double dZ = -3.491e-4;    // Z1 − Z2 [m]
  double mean_Y = 0;        // (Y1 + Y2)/2 [m]
  double mean_Z = -5e-3;    // (Z1 + Z2)/2 [m]
};

struct Pose {
  Configuration<double> X;
  int iterations = 0;    // Newton iterations used
  double residual = 0;   // largest equation residual [m]
};

class PoseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws PoseError when Newton does not converge or the pose is not physical (§4).
Pose build_initial_pose(const Parameters& p, const PoseSpec& spec);

// Initial velocities. MODEL.md §15 starts at rest; a study may start with the object
// spinning or the joints moving. The velocity must satisfy the rolling constraints, so it
// is given through the five free velocities ν = (q̇11, q̇20, q̇21, r_Xᵀẋ, ω_X) (§8): the
// joint rates as given, r_Xᵀẋ = 0, and ω_X chosen so that the object's frame spin rate
// e_xᵀ R ω is spin_rate. The other velocities follow from v = N(X) ν.
struct VelocitySpec {
  double spin_rate = 0;                             // e_xᵀ ω_s at t = 0 [rad/s]
  Vec3<double> joint_rates = Vec3<double>::Zero();  // (q̇11, q̇20, q̇21) at t = 0 [rad/s]
  bool at_rest() const { return spin_rate == 0 && joint_rates.isZero(0); }
};

// ν at X for the spec. The spin rate is linear in ν, s(ν) = s(ν with ω_X = 0) + a ω_X, and
// a = e_xᵀ R N e_5 is about r_X · e_x; throws PoseError when |a| < 1e-3 (the faces' normal
// nearly perpendicular to the frame x-axis, so ω_X cannot set the spin rate).
Vec5<double> initial_free_velocity(const Parameters& p, const Configuration<double>& X, const VelocitySpec& spec);

// The six residuals of §15 at (q, x) with R fixed; exposed for tests.
template <class S>
Eigen::Matrix<S, 6, 1> pose_residual(const Parameters& p, const PoseSpec& spec, const Vec4<double>& quat,
                                     const Vec3<S>& q, const Vec3<S>& x);

}  // namespace softpinch
