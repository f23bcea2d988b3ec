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
  int iterations;    // Newton iterations used
  double residual;   // largest equation residual [m]
};

class PoseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws PoseError when Newton does not converge or the pose is not physical (§4).
Pose build_initial_pose(const Parameters& p, const PoseSpec& spec);

// The six residuals of §15 at (q, x) with R fixed; exposed for tests.
template <class S>
Eigen::Matrix<S, 6, 1> pose_residual(const Parameters& p, const PoseSpec& spec, const Vec4<double>& quat,
                                     const Vec3<S>& q, const Vec3<S>& x);

}  // namespace softpinch
