// y = (τ, v), τ' = 1, v' = −λ(τ) (v − cos τ) − sin τ: Prothero and Robinson's problem made
// autonomous, whose solution v = cos τ does not depend on the stiffness λ. The stiff
// methods' tests (test_rodas4, test_ros34pw2, test_stiffness_switching) take λ constant,
// growing or fading: STIFFNESS gives λ(τ) and λ'(τ) as its static lambda and dlambda.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace softpinch::test {

template <class Stiffness>
struct Relaxation {
  void operator()(double, const Eigen::Vector2d& y, Eigen::Vector2d& dy) const {
    dy[0] = 1;
    dy[1] = -Stiffness::lambda(y[0]) * (y[1] - std::cos(y[0])) - std::sin(y[0]);
  }
};

template <class Stiffness>
struct RelaxationJacobian {
  void operator()(double, const Eigen::Vector2d& y, Eigen::Matrix2d& J) const {
    const double l = Stiffness::lambda(y[0]);
    J << 0, 0, -Stiffness::dlambda(y[0]) * (y[1] - std::cos(y[0])) - l * std::sin(y[0]) - std::cos(y[0]), -l;
  }
};

// λ = 1e8: an explicit method would need some λ T / 3.3 steps.
struct ConstantStiffness {
  static constexpr double kLambda = 1e8;
  static double lambda(double) { return kLambda; }
  static double dlambda(double) { return 0; }
};

}  // namespace softpinch::test
