// Branches of periodic orbits (analysis/orbit_continuation.hpp) on fields whose branches are
// known in closed form: a fold of cycles (r' = r(μ + 2r² − r⁴): the stable outer and the
// unstable inner cycle meet at μ = −1, r = 1), and a period doubling (a cycle on a Möbius band
// whose transverse plane turns half a turn per revolution: multipliers −e^(2πa) and −e^(−2π),
// crossing −1 at a = 0).
#include <cmath>

#include <gtest/gtest.h>

#include "softpinch/analysis/orbit_continuation.hpp"
#include "softpinch/analysis/variational_return.hpp"
#include "plain_orbit_step.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::analysis;
using Vec3d = Eigen::Vector3d;
using Mat3d = Eigen::Matrix3d;

// A field F(v, p) on R³ at the parameter p, as an orbit problem with the section y = 0.
template <class F>
struct FieldProblem {
  using Point = Vec3d;
  F field;
  double p = 0;

  int dimension() const { return 3; }
  int section_coordinate() const { return 1; }
  Eigen::VectorXd scale() const { return Eigen::VectorXd::Ones(3); }
  Point retract(const Point& y, const Eigen::VectorXd& d) const { return y + d; }
  Eigen::VectorXd difference(const Point& y, const Point& z) const { return z - y; }
  Eigen::VectorXd pins(const Point&) const { return Eigen::VectorXd(0); }
  Eigen::MatrixXd pin_gradient(const Point&) const { return Eigen::MatrixXd(0, 3); }
  Eigen::MatrixXd family(const Point&) const { return Eigen::MatrixXd(3, 0); }
  ReturnStep step(const Point& y) const {
    VariationalControl control;
    control.rtol = 1e-11;
    control.atol = 1e-13;
    return test::plain_orbit_step([this](const Vec3d& v) { return field(v, p); }, y, control);
  }
};

// r' = r(μ + 2r² − r⁴), θ' = 1, z' = −z.
struct FoldField {
  Vec3d operator()(const Vec3d& v, double mu) const {
    const double x = v[0], y = v[1], r2 = x * x + y * y, g = mu + 2 * r2 - r2 * r2;
    return {x * g - y, y * g + x, -v[2]};
  }
};

// The Möbius band about the unit circle: u = r − 1 and v = z, turned back by θ/2, obey
// (p, q)' = (a p, −q) with θ' = 1.
struct MoebiusField {
  Vec3d operator()(const Vec3d& w, double a) const {
    const double r = std::hypot(w[0], w[1]), th = std::atan2(w[1], w[0]), u = r - 1, v = w[2];
    const double c = std::cos(th / 2), s = std::sin(th / 2);
    const double p = c * u + s * v, q = -s * u + c * v;
    const double dp = a * p - 0.5 * q, dq = -q + 0.5 * p;  // (a p, −q) + ½ J (p, q)
    const double du = c * dp - s * dq, dv = s * dp + c * dq;
    return {du * std::cos(th) - r * std::sin(th), du * std::sin(th) + r * std::cos(th), dv};
  }
};

template <class F>
auto factory_of() {
  return [](double p) { return FieldProblem<F>{F{}, p}; };
}

TEST(OrbitContinuation, TurnsAtTheFoldOfCyclesAndLocatesIt) {
  const auto factory = factory_of<FoldField>();
  OrbitBranchOptions opt;
  opt.ds = 0.05;
  opt.max_steps = 40;
  const double mu0 = -0.5, r0 = std::sqrt(1 + std::sqrt(1 + mu0));  // the outer, stable cycle
  const OrbitBranch<Vec3d> b = continue_orbits(factory, Vec3d(r0, 0, 0), mu0, -2.0, opt);
  ASSERT_GE(b.points.size(), 10u) << b.end;
  EXPECT_NEAR(b.points.front().point[0], r0, 1e-9);
  ASSERT_EQ(b.special.size(), 1u) << b.end;
  const OrbitSpecialPoint& fold = b.special.front();
  EXPECT_EQ(fold.kind, OrbitSpecialKind::fold);
  EXPECT_TRUE(fold.located);
  EXPECT_NEAR(fold.parameter, -1.0, 1e-7);
  EXPECT_LT(fold.parameter_error, 1e-6);
  EXPECT_NEAR(fold.period, 2 * M_PI, 1e-8);
  // Every point on the branch is a cycle r⁴ − 2r² = μ, stable outside r = 1, unstable inside:
  // the radial multiplier e^(4r²(1 − r²) 2π).
  for (const auto& pt : b.points) {
    const double r2 = pt.point.head<2>().squaredNorm();
    EXPECT_NEAR(pt.parameter, r2 * r2 - 2 * r2, 1e-8);
    double radial = 0;
    for (const auto& m : pt.multipliers)
      if (m.kind == MultiplierKind::nontrivial && std::abs(m.value - std::exp(-2 * M_PI)) > 1e-6) radial = m.value.real();
    EXPECT_NEAR(radial, std::exp(4 * r2 * (1 - r2) * 2 * M_PI), 1e-6 * std::max(1.0, radial)) << "mu " << pt.parameter;
  }
  // It came back along the inner branch, down to the subcritical Hopf point μ = 0, r = 0,
  // where the cycles become too small to close relative to their size.
  EXPECT_LT(b.points.back().point.head<2>().norm(), 0.01);
  EXPECT_NE(b.end.find("step_too_small"), std::string::npos) << b.end;
}

TEST(OrbitContinuation, LocatesThePeriodDoublingOnAMoebiusBand) {
  const auto factory = factory_of<MoebiusField>();
  OrbitBranchOptions opt;
  opt.ds = 0.07;
  const OrbitBranch<Vec3d> b = continue_orbits(factory, Vec3d(1, 0, 0), -0.3, 0.3, opt);
  EXPECT_EQ(b.end, "reached_stop");
  ASSERT_EQ(b.special.size(), 1u);
  const OrbitSpecialPoint& pd = b.special.front();
  EXPECT_EQ(pd.kind, OrbitSpecialKind::period_doubling);
  EXPECT_TRUE(pd.located);
  EXPECT_NEAR(pd.parameter, 0.0, 1e-7);
  EXPECT_NEAR(pd.period, 2 * M_PI, 1e-8);
  for (const auto& pt : b.points) {
    double flipping = 0;
    for (const auto& m : pt.multipliers)
      if (m.kind == MultiplierKind::nontrivial && m.value.real() < -0.01) flipping = m.value.real();
    EXPECT_NEAR(flipping, -std::exp(2 * M_PI * pt.parameter), 1e-6 * std::exp(2 * M_PI * pt.parameter));
  }
}

TEST(OrbitContinuation, AStartThatIsNoOrbitIsRefused) {
  const auto factory = factory_of<FoldField>();
  // Below the fold (μ = −3) there is no cycle: from r = 3 Newton runs to the equilibrium.
  const OrbitBranch<Vec3d> b = continue_orbits(factory, Vec3d(3, 0, 0), -3.0, 0.0, OrbitBranchOptions{});
  EXPECT_TRUE(b.points.empty());
  EXPECT_NE(b.end.find("does not close"), std::string::npos) << b.end;
}

}  // namespace
