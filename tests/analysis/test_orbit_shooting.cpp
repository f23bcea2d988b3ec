// Periodic orbits by shooting (analysis/orbit_shooting.hpp, variational_return.hpp) on plain
// fields whose orbits, periods and multipliers are known in closed form: a limit cycle with a
// contracting direction, a family of cycles over a line of equilibria (a trivial multiplier
// that the pins make regular), and the same family made to drift (no orbit closes: the drift
// per period is reported, and it is what a simulation of one period gives).
#include <cmath>

#include <gtest/gtest.h>

#include "softpinch/analysis/orbit_shooting.hpp"
#include "softpinch/analysis/variational_return.hpp"
#include "plain_orbit_step.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::analysis;
using Vec3d = Eigen::Vector3d;
using Mat3d = Eigen::Matrix3d;

// x' = x(w − r²) − y(ω + b r²), y' = y(w − r²) + x(ω + b r²), and a third coordinate:
// CONTRACT: z' = −z + x² (w = MU fixed); else w' = EPS r² (a family over the line r = 0 when
// EPS = 0, drifting otherwise).
struct PlaneField {
  bool contract = true;
  double mu = 0.25, omega = 2.0, b = 0.5, eps = 0;
  Vec3d f(const Vec3d& v) const {
    const double x = v[0], y = v[1], r2 = x * x + y * y;
    const double w = contract ? mu : v[2], g = w - r2, om = omega + b * r2;
    return {x * g - y * om, y * g + x * om, contract ? -v[2] + x * x : eps * r2};
  }
};

struct PlaneProblem {
  using Point = Vec3d;
  PlaneField field;
  bool pinned = false;  // w pinned (and along the family)
  VariationalControl control;

  int dimension() const { return 3; }
  int section_coordinate() const { return 1; }
  Eigen::VectorXd scale() const { return Eigen::VectorXd::Ones(3); }
  Point retract(const Point& y, const Eigen::VectorXd& d) const { return y + d; }
  ReturnStep step(const Point& y) const {
    return test::plain_orbit_step([this](const Vec3d& v) { return field.f(v); }, y, control);
  }
  Eigen::VectorXd pins(const Point& y) const { return pinned ? Eigen::VectorXd::Constant(1, y[2]) : Eigen::VectorXd(0); }
  Eigen::MatrixXd pin_gradient(const Point&) const {
    return pinned ? Eigen::MatrixXd(Eigen::RowVector3d(0, 0, 1)) : Eigen::MatrixXd(0, 3);
  }
  Eigen::MatrixXd family(const Point& y) const { return pin_gradient(y).transpose(); }
};

// The state after time T from Y by plain dop853 (no variational equations): the check by simulation.
Vec3d flow(const PlaneField& field, const Vec3d& y, double T) {
  auto rhs = [&](double, const Vec3d& v, Vec3d& out) { out = field.f(v); };
  auto none = [](Vec3d&) {};
  StepControl ctl;
  ctl.rtol = 1e-12;
  ctl.atol = 1e-14;
  ctl.h_max = 0.01;
  DormandPrince853<3, decltype(rhs), decltype(none)> s(rhs, none, ctl);
  s.reset(0, y);
  while (s.t() < T) EXPECT_TRUE(s.step(T));
  return s.y();
}

const FloquetMultiplier& of_kind(const std::vector<FloquetMultiplier>& ms, MultiplierKind k, int which = 0) {
  for (const FloquetMultiplier& m : ms)
    if (m.kind == k && which-- == 0) return m;
  ADD_FAILURE() << "no multiplier of kind " << multiplier_kind_name(k);
  return ms.front();
}

TEST(OrbitShooting, FindsALimitCycleWithItsPeriodAndMultipliers) {
  PlaneProblem p;
  OrbitOptions opt;
  const OrbitSolve<Vec3d> o = solve_orbit(p, Vec3d(0.8, 0, 0.3), opt);
  ASSERT_EQ(o.status, OrbitStatus::closed) << o.message;
  const double mu = p.field.mu, T = 2 * M_PI / (p.field.omega + p.field.b * mu);
  EXPECT_NEAR(o.point[0], std::sqrt(mu), 1e-9);
  EXPECT_NEAR(o.period, T, 1e-9);
  ASSERT_EQ(o.multipliers.size(), 3u);
  const FloquetMultiplier& time = of_kind(o.multipliers, MultiplierKind::time);
  EXPECT_NEAR(std::abs(time.value - 1.0), 0, 1e-8);
  EXPECT_GT(time.alignment, 0.999);
  // The radial multiplier exp(−2μT) and the contraction exp(−T).
  const double radial = std::exp(-2 * mu * T), contraction = std::exp(-T);
  const FloquetMultiplier& a = of_kind(o.multipliers, MultiplierKind::nontrivial, 0);
  const FloquetMultiplier& c = of_kind(o.multipliers, MultiplierKind::nontrivial, 1);
  EXPECT_NEAR(a.value.real(), radial, 1e-8);
  EXPECT_NEAR(c.value.real(), contraction, 1e-8);
  EXPECT_EQ(a.value.imag(), 0.0);
  // Checked by simulation: one period from the orbit returns to it.
  EXPECT_LE((flow(p.field, o.point, o.period) - o.point).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(OrbitShooting, APerturbationDecaysAsItsMultiplierSays) {
  PlaneProblem p;
  const OrbitSolve<Vec3d> o = solve_orbit(p, Vec3d(0.6, 0, 0), OrbitOptions{});
  ASSERT_EQ(o.status, OrbitStatus::closed);
  Eigen::EigenSolver<Eigen::MatrixXd> es(o.monodromy);
  for (int i = 0; i < 3; ++i) {
    if (std::abs(es.eigenvalues()[i] - 1.0) < 1e-6) continue;  // the time direction
    const Vec3d v = es.eigenvectors().col(i).real().normalized();
    const double eps = 1e-6;
    const Vec3d after = flow(p.field, o.point + eps * v, o.period) - o.point;
    EXPECT_NEAR(after.dot(v) / eps, es.eigenvalues()[i].real(), 1e-4) << "multiplier " << i;
  }
}

TEST(OrbitShooting, PinsMakeAFamilyOfCyclesRegularAndNameItsTrivialMultiplier) {
  PlaneProblem p;
  p.field.contract = false;
  p.pinned = true;
  const OrbitSolve<Vec3d> o = solve_orbit(p, Vec3d(0.4, 0, 0.36), OrbitOptions{});
  ASSERT_EQ(o.status, OrbitStatus::closed) << o.message;
  EXPECT_NEAR(o.point[2], 0.36, 1e-12);  // held by its pin
  EXPECT_NEAR(o.point[0], 0.6, 1e-9);    // r² = w
  EXPECT_LE(std::abs(o.drift[0]), 1e-12);
  const FloquetMultiplier& fam = of_kind(o.multipliers, MultiplierKind::family);
  EXPECT_NEAR(std::abs(fam.value - 1.0), 0, 1e-8);
  EXPECT_GT(fam.alignment, 0.9);
  const double T = 2 * M_PI / (p.field.omega + p.field.b * 0.36);
  EXPECT_NEAR(of_kind(o.multipliers, MultiplierKind::nontrivial).value.real(), std::exp(-2 * 0.36 * T), 1e-8);
}

TEST(OrbitShooting, ADriftingFamilyHasNoOrbitAndItsDriftIsTheSimulatedOne) {
  PlaneProblem p;
  p.field.contract = false;
  p.field.eps = 0.01;
  p.pinned = true;
  const OrbitSolve<Vec3d> o = solve_orbit(p, Vec3d(0.4, 0, 0.36), OrbitOptions{});
  ASSERT_EQ(o.status, OrbitStatus::drifts) << o.message;
  EXPECT_NEAR(o.point[2], 0.36, 1e-12);
  // w' = ε r² > 0: per period about ε w T.
  const double T = 2 * M_PI / (p.field.omega + p.field.b * 0.36);
  EXPECT_NEAR(o.pin_change[0], 0.01 * 0.36 * T, 0.05 * 0.01 * 0.36 * T);
  // Simulated: from the unfolded point the return differs only along the slow direction U,
  // so the following periods drift at the same rate (no transient), by the drift's w-part.
  const Vec3d one = flow(p.field, o.point, o.period);
  const Vec3d back = one - o.point;
  const Eigen::Vector3d along = o.unfolding.col(0) * o.drift[0];
  EXPECT_LE((back - along).cwiseAbs().maxCoeff(), 1e-9) << back.transpose();
  EXPECT_NEAR(o.pin_change[0], back[2], 1e-9);
  // The next period drifts a little more, as the cycle grows behind w (r² lags w, so less
  // than w's own growth).
  const double ratio = p.step(one).residual[2] / back[2];
  EXPECT_GT(ratio, 1.02);
  EXPECT_LT(ratio, (0.36 + back[2]) / 0.36);
  EXPECT_GT(o.search_iterations, 0);
}

TEST(OrbitShooting, AFailedReturnIsAFailureNotAnOrbit) {
  PlaneProblem p;
  p.control.max_time = 0.5;  // shorter than a period
  const OrbitSolve<Vec3d> o = solve_orbit(p, Vec3d(0.5, 0, 0), OrbitOptions{});
  EXPECT_EQ(o.status, OrbitStatus::failed);
  EXPECT_NE(o.message.find("no return"), std::string::npos) << o.message;
}

}  // namespace
