// Equations of motion (MODEL.md §2, §5, §7, §8): the mass matrix against the links' kinetic
// energy, the Coriolis terms against Lagrange's equations, the applied forces against
// their virtual power computed from where each force acts, the multiplier solve, the
// reduced right-hand side, and the workless gyroscopic term against the conservation of
// a free body's angular momentum.
#include <random>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include "softpinch/closed_loop.hpp"
#include "softpinch/dynamics.hpp"
#include "softpinch/integrator.hpp"
#include "test_support.hpp"

namespace softpinch {
namespace {

using test::D;

// Closed forms against closed forms: a few dozen roundings, relative to the size of the
// terms compared (≈ 100 ε).
constexpr double kRelRoundTol = 2e-14;
constexpr int kStates = 50;

// Kinetic energy of a uniform link turning about its fixed root (rotation Rd, with
// dual part Ṙ): ½ m |v_cm|² + ½ ωᵀ I ω, centre of mass at (l/2) a, inertia I_axis about
// the link axis a = R e_y and I_transverse about any perpendicular axis.
double link_kinetic_energy(const Mat3<D>& Rd, double m, double l, double I_axis, double I_transverse) {
  const auto [R, Rdot] = test::frame_rate(Rd);
  const Vec3<double> w = test::vee(Rdot * R.transpose());
  const Vec3<double> a = R.col(1);
  const Vec3<double> v_cm = w.cross(0.5 * l * a);
  const Mat3<double> I = I_axis * a * a.transpose() + I_transverse * (Mat3<double>::Identity() - a * a.transpose());
  return 0.5 * m * v_cm.squaredNorm() + 0.5 * w.dot(I * w);
}

double finger_kinetic_energy(const Parameters& p, const Vec3<double>& q, const Vec3<double>& qd) {
  const Mat3<D> R1 = test::Rz(D(q[0], qd[0]));
  const Mat3<D> R2 = test::Rx(D(q[1], qd[1])) * test::Rz(D(q[2], qd[2]));
  return link_kinetic_energy(R1, p.m11, p.l11, p.I_XX11, p.I_YY11) +
         link_kinetic_energy(R2, p.m21, p.l21, p.I_XX21, p.I_YY21);
}

Vec9<double> mass_diagonal(const Model& m, const Vec3<double>& q) {
  Workspace<double> ws;
  compute_finger_kinematics(m.p, q, ws.kin);
  Vec9<double> mass, bias;
  compute_mass_and_bias(m, ws, Vec9<double>(Vec9<double>::Zero()), mass, bias);
  return mass;
}

TEST(Dynamics, MassMatrixIsTheLinksKineticEnergy) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int n = 0; n < kStates; ++n) {
    Parameters p;
    if (n % 2) p = test::random_parameters(rng);
    p.I_XX21 = (n % 3 + 1) * 1e-6;  // the axial inertia matters in H2; vary it
    const Model m(p);
    const Vec3<double> q(u(rng), u(rng), u(rng));
    const Vec9<double> mass = mass_diagonal(m, q);
    // Unit rates pick out the diagonal entries; a pair of them the (zero) off-diagonal one.
    const double K1 = finger_kinetic_energy(p, q, Vec3<double>(1, 0, 0));
    const double K20 = finger_kinetic_energy(p, q, Vec3<double>(0, 1, 0));
    const double K21 = finger_kinetic_energy(p, q, Vec3<double>(0, 0, 1));
    const double K2b = finger_kinetic_energy(p, q, Vec3<double>(0, 1, 1));
    EXPECT_NEAR(mass[0], 2 * K1, kRelRoundTol * mass[0]);
    EXPECT_NEAR(mass[1], 2 * K20, kRelRoundTol * mass[1]);
    EXPECT_NEAR(mass[2], 2 * K21, kRelRoundTol * mass[2]);
    EXPECT_NEAR(K2b - K20 - K21, 0.0, kRelRoundTol * mass[2]) << "H2 is diagonal";
    // Finger 1's rate does not couple to finger 2's, and the object's block is M I3, H.
    EXPECT_NEAR(finger_kinetic_energy(p, q, Vec3<double>(1, 1, 1)), K1 + K2b, kRelRoundTol * mass[2]);
    EXPECT_EQ(mass.segment<3>(3), Vec3<double>::Constant(p.M));
    EXPECT_EQ(mass.tail<3>(), Vec3<double>(p.I_XX, p.I_YY, p.I_ZZ));
  }
}

// For K = ½ q̇ᵀ H(q) q̇ Lagrange's equations give the joint bias b = Ḣ q̇ − ½ ∂(q̇ᵀ H q̇)/∂q,
// taken exactly here with duals through the (separately checked) mass diagonal.
TEST(Dynamics, CoriolisTermsFollowFromTheMassMatrix) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int n = 0; n < kStates; ++n) {
    Parameters p = n % 2 ? test::random_parameters(rng) : Parameters{};
    p.I_XX21 = (n % 3 + 1) * 1e-6;
    const Model m(p);
    const Vec3<double> q(u(rng), u(rng), u(rng)), qd(u(rng), u(rng), u(rng));
    Vec9<double> v = Vec9<double>::Zero();
    v.head<3>() = qd;
    v.tail<3>() = Vec3<double>(u(rng), u(rng), u(rng));
    Workspace<double> ws;
    compute_finger_kinematics(p, q, ws.kin);
    Vec9<double> mass, bias;
    compute_mass_and_bias(m, ws, v, mass, bias);
    auto mass_along = [&](const Vec3<double>& dir) {
      Workspace<D> wd;
      Vec3<D> qq;
      for (int i = 0; i < 3; ++i) qq[i] = D(q[i], dir[i]);
      compute_finger_kinematics(p, qq, wd.kin);
      Vec9<D> md, bd;
      compute_mass_and_bias(m, wd, Vec9<D>(v.cast<D>()), md, bd);
      return test::derivatives<9>(md);
    };
    const Vec3<double> Hdot = mass_along(qd).head<3>();
    Vec3<double> b;
    for (int j = 0; j < 3; ++j) {
      const Vec3<double> dH = mass_along(Vec3<double>::Unit(j)).head<3>();
      b[j] = Hdot[j] * qd[j] - 0.5 * dH.dot(qd.cwiseProduct(qd));
    }
    const double scale = mass.head<3>().maxCoeff() * qd.squaredNorm();
    EXPECT_LT((bias.head<3>() - b).cwiseAbs().maxCoeff(), kRelRoundTol * scale);
    EXPECT_EQ(bias.segment<3>(3), Vec3<double>::Zero());
    // Euler's equations: the gyroscopic term is ω × Hω.
    const Vec3<double> w = v.tail<3>();
    const Vec3<double> Hw(p.I_XX * w[0], p.I_YY * w[1], p.I_ZZ * w[2]);
    EXPECT_LT((bias.tail<3>() - w.cross(Hw)).cwiseAbs().maxCoeff(), kRelRoundTol * Hw.norm() * w.norm());
  }
}

// The virtual power τ(X, v)ᵀ w of every applied force, from where it acts (MODEL.md §5,
// §7, §9): normal forces +f1 r_X, −f2 r_X at the contact points on the object and their
// opposites through the tip centres, gravity, spin damping and the controller of Eq. 29–33.
double virtual_power(const Model& m, const Configuration<double>& X, const Vec9<double>& v, const Vec9<double>& w) {
  const Parameters& p = m.p;
  const test::IndependentContact c = test::independent_contact(p, X);
  FingerKinematics<double> k;
  compute_finger_kinematics(p, X.q, k);
  ContactGeometry<double> geo;
  compute_contact_geometry(p, k, X, geo);
  const Vec3<double> rX = c.R.col(0);
  // Forces, at the actual state (X, v).
  const double f1 = p.k1 * c.dx1 * c.dx1 + p.c_delta1 * c.dx1 * geo.G1.dot(v);
  const double f2 = p.k2 * c.dx2 * c.dx2 + p.c_delta2 * c.dx2 * geo.G2.dot(v);
  const Vec3<double> tau_spin = -p.c_phi * (c.R * v.tail<3>())[0] * Vec3<double>::UnitX();
  const double M_hat = p.M_hat0 + p.g / (2 * p.gamma_M) * (c.x01[1] + c.x02[1] - m.y0_sum0);
  const double N1 = p.N_hat1_0 + p.r1 / p.gamma_N1 * (X.q[0] - m.q0[0]);
  const double N2 = p.N_hat2_0 + p.r2 / p.gamma_N2 * (X.q[2] - m.q0[2]);
  const double N02 = p.N_hat02_0 + p.r2 / p.gamma_N02 * (X.q[1] - m.q0[1]);
  const Vec3<double> d12 = c.x01 - c.x02;
  const double u1 = -p.c1 * v[0] - m.fd_over_r * k.J01.dot(d12) - 0.5 * M_hat * p.g * k.J01[1] - p.r1 * N1;
  Eigen::Vector2d u2 = -Eigen::Vector2d(p.c20 * v[1], p.c2 * v[2]) + m.fd_over_r * k.J02.transpose() * d12 -
                       0.5 * M_hat * p.g * k.J02.row(1).transpose() - p.r2 * N2 * Eigen::Vector2d(0, 1) -
                       p.r2 * N02 * Eigen::Vector2d(1, 0);
  double u1_total = u1;
  if (p.gravity_compensation) {
    // g_i(q_i) = ∂P_i/∂q_i with P1 = −m11 g (l11/2) cos q11, P2 = −m21 g (l21/2) cos q21 cos q20.
    u1_total += p.m11 * p.g * 0.5 * p.l11 * std::sin(X.q[0]);
    u2 += p.m21 * p.g * 0.5 * p.l21 * Eigen::Vector2d(std::cos(X.q[2]) * std::sin(X.q[1]), std::sin(X.q[2]) * std::cos(X.q[1]));
  }
  // Velocities of the virtual motion w.
  const Vec3<double> xd01 = k.J01 * w[0], xd02 = k.J02 * w.segment<2>(1);
  const Vec3<double> omega_s = c.R * w.tail<3>();
  const Vec3<double> vo1 = w.segment<3>(3) + omega_s.cross(c.xc1 - X.x);
  const Vec3<double> vo2 = w.segment<3>(3) + omega_s.cross(c.xc2 - X.x);
  double P = f1 * rX.dot(vo1 - xd01) - f2 * rX.dot(vo2 - xd02);
  P += p.M * p.g * w[4];                                    // object gravity, +g e_y
  // Finger gravity: power of m g e_y on each link's centre of mass (l/2) a_i.
  P += p.m11 * p.g * 0.5 * xd01[1] + p.m21 * p.g * 0.5 * xd02[1];
  P += tau_spin.dot(omega_s);
  P += u1_total * w[0] + u2.dot(w.segment<2>(1));
  return P;
}

TEST(Dynamics, AppliedForcesHaveTheVirtualPowerOfTheModelForces) {
  test::for_random_states(43, kStates, [](const test::RandomState& s, std::mt19937_64& rng) {
    const Configuration<double> X = configuration_of(s.y);
    Workspace<double> ws;
    compute_positions(s.model, X, ws);
    const Vec9<double> v = test::random_v(rng);
    compute_forward_dynamics(s.model, X, v, ws);
    Vec9<double> tau;
    double scale = 0;
    for (int j = 0; j < kNv; ++j) {
      tau[j] = virtual_power(s.model, X, v, Vec9<double>::Unit(j));
      scale = std::max(scale, std::abs(tau[j]));
    }
    EXPECT_LT((ws.force - tau).cwiseAbs().maxCoeff(), kRelRoundTol * scale) << "force " << ws.force.transpose();
  });
}

TEST(Dynamics, MultiplierSolveSatisfiesBothEquations) {
  test::for_random_states(44, kStates, [](const test::RandomState& s, std::mt19937_64&) {
    Workspace<double> ws;
    evaluate_state(s.model, s.y, ws);
    const Vec9<double> reaction = ws.A.transpose() * ws.lambda;
    const Vec9<double> lhs = ws.mass.cwiseProduct(ws.vdot) + ws.bias;
    const double fscale = std::max({ws.force.cwiseAbs().maxCoeff(), reaction.cwiseAbs().maxCoeff(),
                                    ws.bias.cwiseAbs().maxCoeff()});
    EXPECT_LT((lhs - ws.force - reaction).cwiseAbs().maxCoeff(), kRelRoundTol * fscale);
    const Vec4<double> c = ws.A * ws.vdot + ws.rates.Adot_v;
    const double ascale = (ws.A.cwiseAbs() * ws.vdot.cwiseAbs()).maxCoeff() + ws.rates.Adot_v.cwiseAbs().maxCoeff();
    EXPECT_LT(c.cwiseAbs().maxCoeff(), kRelRoundTol * ascale);
    EXPECT_GT(ws.lambda.cwiseAbs().maxCoeff(), 1e-3) << "the rolling reactions are not trivial [N]";
  });
}

// The structured solve (schur_complement, rows_times, rows_transpose_times, solve_ldlt4)
// against the dense products of the 4×9 rows and a dense solve.
TEST(Dynamics, StructuredSchurComplementIsTheDenseProduct) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  test::for_random_states(45, kStates, [&](const test::RandomState& s, std::mt19937_64& rng) {
    Workspace<double> ws;
    evaluate_state(s.model, s.y, ws);
    const Vec9<double> minv = ws.mass.cwiseInverse();
    const Mat4<double> dense = ws.A * minv.asDiagonal() * ws.A.transpose();
    Mat4<double> K;
    schur_complement(s.model, ws.A, ws.geo, minv[1], K);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j <= i; ++j)
        EXPECT_NEAR(K(i, j), dense(i, j), kRelRoundTol * dense.cwiseAbs().maxCoeff()) << i << "," << j;
    Vec9<double> a;
    Vec4<double> l;
    for (int j = 0; j < 9; ++j) a[j] = u(rng);
    for (int j = 0; j < 4; ++j) l[j] = u(rng);
    EXPECT_LT((rows_times(ws.A, a) - ws.A * a).cwiseAbs().maxCoeff(), kRelRoundTol * ws.A.cwiseAbs().maxCoeff());
    EXPECT_LT((rows_transpose_times(ws.A, l) - ws.A.transpose() * l).cwiseAbs().maxCoeff(),
              kRelRoundTol * ws.A.cwiseAbs().maxCoeff());
    const Vec4<double> x = solve_ldlt4(dense, l);
    const Vec4<double> x_dense = dense.ldlt().solve(l);
    EXPECT_LT((x - x_dense).cwiseAbs().maxCoeff(), 1e-12 * x_dense.cwiseAbs().maxCoeff());
  });
}

// closed_loop_rhs: q̇, ẋ and the quaternion rate come from v = N(X) ν, and ν̇ is such that
// d/dt [N(X) ν] (exact, with duals along ẏ) is the constrained acceleration v̇.
TEST(Dynamics, ReducedRightHandSideIsConsistentWithTheFullAcceleration) {
  test::for_random_states(45, kStates, [](const test::RandomState& s, std::mt19937_64&) {
    Workspace<double> ws;
    StateVector<double> yd;
    closed_loop_rhs(s.model, s.y, ws, yd);
    const Vec9<double>& v = ws.v;
    EXPECT_EQ(yd.segment<3>(StateIndex::q), v.head<3>());
    EXPECT_EQ(yd.segment<3>(StateIndex::x), v.segment<3>(3));
    EXPECT_EQ(yd.segment<4>(StateIndex::quat),
              quaternion_rate(Vec4<double>(s.y.segment<4>(StateIndex::quat)), Vec3<double>(v.tail<3>())));
    EXPECT_LT((free_velocity(ws.geo, v) - s.y.segment<5>(StateIndex::nu)).cwiseAbs().maxCoeff(), kRelRoundTol)
        << "ν is O(1) (rad/s) or O(0.01) (m/s)";

    const StateVector<D> y2 = test::dual_state(s.y, yd);
    Workspace<D> wd;
    const Configuration<D> X2 = configuration_of(y2);
    compute_positions(s.model, X2, wd);
    const Vec9<D> v2 = admissible_velocity(s.p, wd.kin, wd.geo, Vec5<D>(y2.segment<5>(StateIndex::nu)));
    const Vec9<double> vdot = test::derivatives<9>(v2);
    EXPECT_LT((vdot - ws.vdot).cwiseAbs().maxCoeff(), kRelRoundTol * ws.vdot.cwiseAbs().maxCoeff());
  });
}

// A free, torque-free body keeps its frame angular momentum R H ω. The body rotates under
// the library's own gyroscopic term (the ω × Hω of compute_mass_and_bias), ω̇ = −H⁻¹ b_ω.
struct FreeBodyRhs {
  const Model* m;
  double sign;  // +1: the library's term; −1: the same term with the wrong sign (control)
  void operator()(double, const Eigen::Matrix<double, 7, 1>& y, Eigen::Matrix<double, 7, 1>& dy) const {
    Workspace<double> ws;
    compute_finger_kinematics(m->p, Vec3<double>(Vec3<double>::Zero()), ws.kin);
    Vec9<double> v = Vec9<double>::Zero();
    v.tail<3>() = y.tail<3>();
    Vec9<double> mass, bias;
    compute_mass_and_bias(*m, ws, v, mass, bias);
    dy.head<4>() = quaternion_rate(Vec4<double>(y.head<4>()), Vec3<double>(y.tail<3>()));
    dy.tail<3>() = -sign * bias.tail<3>().cwiseQuotient(mass.tail<3>());
  }
};
struct NormalizeFreeBody {
  void operator()(Eigen::Matrix<double, 7, 1>& y) const { y.head<4>().normalize(); }
};

double free_body_momentum_drift(const Model& m, double sign, double t_end) {
  StepControl ctl;
  ctl.rtol = 1e-12;
  ctl.atol = 1e-14;
  DormandPrince5<7, FreeBodyRhs, NormalizeFreeBody> stepper(FreeBodyRhs{&m, sign}, {}, ctl);
  Eigen::Matrix<double, 7, 1> y;
  y << quaternion_exp(Vec3<double>(0.3, -0.2, 0.5)), 2.0, 0.3, -1.5;  // tumbling: all axes excited
  const Vec3<double> H(m.p.I_XX, m.p.I_YY, m.p.I_ZZ);
  auto momentum = [&](const Eigen::Matrix<double, 7, 1>& s) {
    return Vec3<double>(rotation_matrix(Vec4<double>(s.head<4>())) * H.cwiseProduct(s.tail<3>()));
  };
  const Vec3<double> L0 = momentum(y);
  stepper.reset(0.0, y);
  double drift = 0;
  while (stepper.t() < t_end) {
    if (!stepper.step(t_end)) return 1.0;
    drift = std::max(drift, (momentum(stepper.y()) - L0).norm() / L0.norm());
  }
  return drift;
}

TEST(Dynamics, FreeBodyKeepsItsFrameAngularMomentum) {
  Parameters p;
  p.I_XX = 1.133e-5; p.I_YY = 6.0e-6; p.I_ZZ = 1.6e-5;  // three distinct moments
  const Model m(p);
  // rtol 1e-12 over ~10 tumbling periods: the momentum drifts by ~1e-13 relative (its
  // error is the integrator's only); 1e-11 leaves 100×. The wrong-signed term (a control
  // run, below) changes it at order 1.
  constexpr double kMomentumTol = 1e-11;
  EXPECT_LT(free_body_momentum_drift(m, +1.0, 10.0), kMomentumTol);
  EXPECT_GT(free_body_momentum_drift(m, -1.0, 10.0), 1e-2) << "the check discriminates";
}

}  // namespace
}  // namespace softpinch
