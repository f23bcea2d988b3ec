// Rolling constraints (MODEL.md §6, §8): the rows A against the material-point slip
// velocities, Eq. 8–9 along admissible motions, the null-space map N, the term Ȧv against
// a finite difference, and |A v| over a run of the full 9-velocity equations with no
// projection or stabilisation at all.
#include <cstdint>
#include <random>

#include <gtest/gtest.h>

#include "softpinch/constraints.hpp"
#include "softpinch/dynamics.hpp"
#include "softpinch/integrator.hpp"
#include "test_support.hpp"

namespace softpinch {
namespace {

using test::D;
using test::kFdStep;
using test::kFdTol;

// Rows and slip velocities are sums of a few products of lengths ≤ 0.1 m with rates
// ≤ ~1: both sides are exact formulas, so the difference is rounding, ≈ ε · 0.1 m/s.
constexpr double kVelRoundTol = 1e-15;
// Angular rates and unit-rate columns are O(1): a handful of roundings on O(1) numbers.
constexpr double kRateRoundTol = 1e-14;
constexpr int kStates = 50;

struct Eval {
  FingerKinematics<double> k;
  ContactGeometry<double> c;
  Mat49<double> A;
};

Eval evaluate(const Parameters& p, const Configuration<double>& X) {
  Eval e;
  compute_finger_kinematics(p, X.q, e.k);
  compute_contact_geometry(p, e.k, X, e.c);
  compute_rolling_rows(p, e.k, e.c, e.A);
  return e;
}

// CHECK(s, X, e, rng) at kStates random states from SEED (test::for_random_states): each
// state with its configuration X and X's kinematics, contact geometry and rows e.
template <class Check>
void for_evaluated_states(std::uint64_t seed, Check&& check) {
  test::for_random_states(seed, kStates, [&](const test::RandomState& s, std::mt19937_64& rng) {
    const Configuration<double> X = configuration_of(s.y);
    check(s, X, evaluate(s.p, X), rng);
  });
}

// r_Yᵀ(v_fi − v_oi), r_Zᵀ(v_fi − v_oi) of MODEL.md §6, rows (Y1, Z1, Y2, Z2), from the
// material-point velocities v_fi = ẋ0i + ω_fi × (x_i − x0i), v_oi = ẋ + ω_s × (x_i − x).
Vec4<double> slip_velocities(const Parameters& p, const Configuration<double>& X, const Vec9<double>& v) {
  const test::IndependentContact c = test::independent_contact(p, X);
  FingerKinematics<double> k;  // J0i and ω_fi are checked against derivatives in test_kinematics
  compute_finger_kinematics(p, X.q, k);
  const Vec3<double> qd = v.head<3>(), xd = v.segment<3>(3), w = v.tail<3>();
  const Vec3<double> omega_s = c.R * w;
  const Vec3<double> vf1 = k.J01 * qd[0] + tip_angular_velocity_1(qd).cross(c.xc1 - c.x01);
  const Vec3<double> vf2 = k.J02 * qd.tail<2>() + tip_angular_velocity_2(k, qd).cross(c.xc2 - c.x02);
  const Vec3<double> vo1 = xd + omega_s.cross(c.xc1 - X.x);
  const Vec3<double> vo2 = xd + omega_s.cross(c.xc2 - X.x);
  const Vec3<double> rY = c.R.col(1), rZ = c.R.col(2);
  return Vec4<double>(rY.dot(vf1 - vo1), rZ.dot(vf1 - vo1), rY.dot(vf2 - vo2), rZ.dot(vf2 - vo2));
}

TEST(RollingRows, EqualMaterialPointSlipVelocities) {
  for_evaluated_states(31, [](const test::RandomState& s, const Configuration<double>& X, const Eval& e,
                              std::mt19937_64& rng) {
    for (int trial = 0; trial < 4; ++trial) {
      const Vec9<double> v = test::random_v(rng);
      EXPECT_LT((e.A * v - slip_velocities(s.p, X, v)).cwiseAbs().maxCoeff(), kVelRoundTol);
    }
    // Column by column: each velocity coordinate's own slip.
    for (int j = 0; j < kNv; ++j) {
      const Vec9<double> v = Vec9<double>::Unit(j);
      EXPECT_LT((e.A.col(j) - slip_velocities(s.p, X, v)).cwiseAbs().maxCoeff(), kRateRoundTol) << "column " << j;
    }
  });
}

TEST(RollingRows, NullSpaceBasis) {
  for_evaluated_states(32, [](const test::RandomState& s, const Configuration<double>&, const Eval& e,
                              std::mt19937_64& rng) {
    const Mat95<double> N = null_space_basis(s.p, e.k, e.c);
    // A N = 0 to rounding (entries of A and N are O(1) at most).
    EXPECT_LT((e.A * N).cwiseAbs().maxCoeff(), kRateRoundTol);
    const Vec5<double> nu = test::random_nu(rng);
    const Vec9<double> v = admissible_velocity(s.p, e.k, e.c, nu);
    EXPECT_LT((v - N * nu).cwiseAbs().maxCoeff(), kRateRoundTol);
    EXPECT_LT((free_velocity(e.c, v) - nu).cwiseAbs().maxCoeff(), kRateRoundTol);
    EXPECT_LT((e.A * v).cwiseAbs().maxCoeff(), kVelRoundTol);
    // Free velocities of the basis columns are the unit vectors: N has rank 5.
    for (int j = 0; j < kNfree; ++j)
      EXPECT_LT((free_velocity(e.c, Vec9<double>(N.col(j))) - Vec5<double>::Unit(j)).cwiseAbs().maxCoeff(), kRateRoundTol);
  });
}

// Along admissible motion the contacts roll on the faces as Eq. 8–9 say. Derived from
// Y_i = p_iY with ṗ_i = Rᵀ(ẋ0i − ẋ) − ω × p_i and the rows of MODEL.md §6 (b_i − p_i = ρ_i e_X):
//   Ẏ_i = ρ_i (ω_Z − r_Zᵀ ω_fi),   Ż_i = −ρ_i (ω_Y − r_Yᵀ ω_fi),   ρ_i = −(−1)^i (r_i − Δx_i),
// i.e. Ẏ_i = −(−1)^i (r_i − Δx_i)(ω_Z − r_Zᵀω_fi) and Ż_i = (−1)^i (r_i − Δx_i)(ω_Y − r_Yᵀω_fi).
TEST(RollingRows, ContactsRollAsEquations8And9) {
  for_evaluated_states(33, [](const test::RandomState& s, const Configuration<double>& X, const Eval& e,
                              std::mt19937_64&) {
    const Parameters& p = s.p;
    const Vec9<double> v = admissible_velocity(p, e.k, e.c, Vec5<double>(s.y.segment<5>(StateIndex::nu)));
    // Exact time derivatives of Y_i, Z_i along X moving with v.
    const Configuration<D> Xd = test::dual_config(X, v);
    FingerKinematics<D> kd;
    compute_finger_kinematics(p, Xd.q, kd);
    ContactGeometry<D> cd;
    compute_contact_geometry(p, kd, Xd, cd);
    const Vec3<double> qd = v.head<3>(), w = v.tail<3>();
    const Vec3<double> wf1 = tip_angular_velocity_1(qd), wf2 = tip_angular_velocity_2(e.k, qd);
    const Vec3<double> rY = e.c.R.col(1), rZ = e.c.R.col(2);
    const double s1 = -1, s2 = 1;  // (−1)^i
    const double Y1d = -s1 * (p.r1 - e.c.dx1) * (w[2] - rZ.dot(wf1));
    const double Z1d = s1 * (p.r1 - e.c.dx1) * (w[1] - rY.dot(wf1));
    const double Y2d = -s2 * (p.r2 - e.c.dx2) * (w[2] - rZ.dot(wf2));
    const double Z2d = s2 * (p.r2 - e.c.dx2) * (w[1] - rY.dot(wf2));
    // Both sides ~ r_i · 1 rad/s ≈ 1e-2 m/s; the left one sums terms ~0.05 m/s.
    EXPECT_NEAR(cd.Y1.der, Y1d, kVelRoundTol);
    EXPECT_NEAR(cd.Z1.der, Z1d, kVelRoundTol);
    EXPECT_NEAR(cd.Y2.der, Y2d, kVelRoundTol);
    EXPECT_NEAR(cd.Z2.der, Z2d, kVelRoundTol);
    // The check has teeth: these rates are not small.
    EXPECT_GT(std::abs(Y1d) + std::abs(Z1d) + std::abs(Y2d) + std::abs(Z2d), 1e-5);
  });
}

// Ȧ(X, v) v = d/dh [A(X ⊞ h v) v] at h = 0, for admissible and arbitrary v.
TEST(RollingRows, AdotVMatchesCentralDifference) {
  for_evaluated_states(34, [](const test::RandomState& s, const Configuration<double>& X, const Eval& e,
                              std::mt19937_64& rng) {
    for (int trial = 0; trial < 3; ++trial) {
      const Vec9<double> v = trial == 0
          ? admissible_velocity(s.p, e.k, e.c, Vec5<double>(s.y.segment<5>(StateIndex::nu)))
          : test::random_v(rng);
      ContactRates<double> r;
      compute_contact_rates(s.p, e.k, e.c, v, r);
      const Eval ep = evaluate(s.p, test::config_plus(X, v, kFdStep));
      const Eval em = evaluate(s.p, test::config_plus(X, v, -kFdStep));
      const Vec4<double> fd = (ep.A * v - em.A * v) / (2 * kFdStep);
      EXPECT_LT((r.Adot_v - fd).cwiseAbs().maxCoeff(), kFdTol) << "trial " << trial;
      EXPECT_GT(fd.cwiseAbs().maxCoeff(), 1e-4) << "a non-trivial Ȧv";
      // The other rates: Δẋ_i = G_i v and ṗ_i.
      EXPECT_NEAR(r.ddx1, e.c.G1.dot(v), kVelRoundTol);
      EXPECT_NEAR(r.ddx2, e.c.G2.dot(v), kVelRoundTol);
      EXPECT_LT((r.pd1 - (ep.c.p1 - em.c.p1) / (2 * kFdStep)).cwiseAbs().maxCoeff(), kFdTol);
      EXPECT_LT((r.pd2 - (ep.c.p2 - em.c.p2) / (2 * kFdStep)).cwiseAbs().maxCoeff(), kFdTol);
    }
  });
}

// The full 9-velocity equations M v̇ + b = τ + Aᵀλ, A v̇ + Ȧv = 0, integrated as they
// are, with v a state of its own (no v = N ν, no projection, no stabilisation): A v is
// then a first integral, d/dt(A v) = A v̇ + Ȧv = 0, so |A v| stays at the level of the
// integration error only if Ȧv is right.
//
// Checked locally (not committed): with the sign of the ω_X term of Ȧv row Y1 flipped in
// constraints.hpp (r.pd1[2] * w[0] → −r.pd1[2] * w[0]), max |A v| over this run reaches
// 1.8e-3 m/s; with the library as is it stays ≈ 6e-16 m/s.
struct FullVelocityRhs {
  static constexpr int N = 19;  // q (3), x (3), quat (4), v (9)
  using Vec = Eigen::Matrix<double, N, 1>;
  const Model* m;
  Workspace<double>* ws;
  void operator()(double, const Vec& z, Vec& dz) const {
    const Configuration<double> X{z.segment<3>(0), z.segment<3>(3), z.segment<4>(6)};
    const Vec9<double> v = z.segment<9>(10);
    compute_positions(*m, X, *ws);
    compute_forward_dynamics(*m, X, v, *ws);
    dz.segment<3>(0) = v.head<3>();
    dz.segment<3>(3) = v.segment<3>(3);
    dz.segment<4>(6) = quaternion_rate(X.quat, Vec3<double>(v.tail<3>()));
    dz.segment<9>(10) = ws->vdot;
  }
};
struct NormalizeQuat {
  void operator()(FullVelocityRhs::Vec& z) const { z.segment<4>(6).normalize(); }
};

TEST(RollingRows, ConstraintResidualStaysAtRoundingWithoutStabilisation) {
  // The default scenario, started moving: every velocity coordinate is active.
  const test::Scenario sc;
  Workspace<double> ws;
  compute_positions(sc.model, sc.pose.X, ws);
  const Vec5<double> nu0(0.5, -0.3, 0.4, 0.005, 1.0);
  const Vec9<double> v0 = admissible_velocity(sc.p, ws.kin, ws.geo, nu0);
  FullVelocityRhs::Vec z;
  z << sc.pose.X.q, sc.pose.X.x, sc.pose.X.quat, v0;

  StepControl ctl;
  ctl.rtol = 1e-12;
  ctl.atol = 1e-14;
  ctl.h_max = 1e-3;
  DormandPrince5<FullVelocityRhs::N, FullVelocityRhs, NormalizeQuat> stepper(FullVelocityRhs{&sc.model, &ws}, {}, ctl);
  stepper.reset(0.0, z);
  double max_Av = 0, max_v = 0;
  Workspace<double> probe;
  while (stepper.t() < 2.0) {
    ASSERT_TRUE(stepper.step(2.0));
    const auto& y = stepper.y();
    const Configuration<double> X{y.segment<3>(0), y.segment<3>(3), y.segment<4>(6)};
    compute_positions(sc.model, X, probe);
    const Vec9<double> v = y.segment<9>(10);
    max_Av = std::max(max_Av, (probe.A * v).cwiseAbs().maxCoeff());
    max_v = std::max(max_v, v.cwiseAbs().maxCoeff());
    ASSERT_GT(physical_margins(sc.model, probe.geo).value[0], 0) << "the grasp holds over the run";
  }
  // Bound: A v is a first integral here; the stepper keeps it up to its local error (A is
  // nonlinear in X) and rounding, and at rtol 1e-12 it stays ≈ 6e-16 m/s over the run.
  // 1e-13 m/s leaves ~150×; a wrong Ȧv gives ~1e-3 m/s.
  constexpr double kAvTol = 1e-13;
  EXPECT_LT(max_Av, kAvTol);
  EXPECT_GT(max_v, 0.1) << "the motion is not trivial";
}

}  // namespace
}  // namespace softpinch
