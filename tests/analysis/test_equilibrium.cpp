// Equilibria (MODEL.md §12): the minimising movement with Ipopt and with NLopt, the Newton
// polish, the balance residual, the rolling reactions, and every exact derivative they use.
//
// Tolerances, stated once:
//   kBalance        balance_residual at an equilibrium (relative; rounding is ~1e-15)
//   kSolversAgree   Ipopt vs NLopt rest points: joint angles [rad], positions [m], rotation [rad]
//   kSimAngle       find_equilibrium vs the polished end of a 30 s simulation: joint angles and
//                   the object's rotation [rad]
//   kSimPosition    the same for the object's position [m]
//   kDerivative     exact derivative vs central differences, relative to the largest entry
//   kSamePath       Newton steps vs the reference steps (every step by the solver): the same
//                   X_d, joint angles and rotation [rad], positions [m]
//   kSameDerivative two exact ways to one derivative, relative to the largest entry (rounding)
#include <cmath>
#include <random>
#include <string>
#include <utility>

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/jet.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"

namespace softpinch::analysis {
namespace {

constexpr double kBalance = 1e-10;
constexpr double kSolversAgree = 1e-8;
constexpr double kSimAngle = 1e-4;
constexpr double kSimPosition = 1e-5;
constexpr double kDerivative = 1e-6;
constexpr double kSamePath = 1e-9;
constexpr double kSameDerivative = 1e-12;

// A shipped scenario's model and initial pose, from the core: "paper" is Parameters{} and
// PoseSpec{} (MODEL.md §14–15, studies/scenarios/paper.toml), "centred" the same with the
// contacts centred on the faces (mean_Z0 = 0, studies/scenarios/centred.toml). That the
// scenario files read as these is io's test (io/test_scenario.cpp).
PoseSpec pose_of(const std::string& name) {
  PoseSpec spec;
  if (name == "centred") spec.mean_Z = 0.0;
  else if (name != "paper") throw std::invalid_argument("no test scenario " + name);
  return spec;
}

struct ScenarioSetup {
  Parameters params;
  Pose pose;
  Model model;
  SimulationOptions sim;  // the scenarios' [simulation]: the defaults
  explicit ScenarioSetup(const std::string& name)
      : pose(build_initial_pose(params, pose_of(name))), model(params, pose.X.q) {}
};

struct Distance {
  double joint_angle, position, rotation;
};

Distance distance(const Configuration<double>& a, const Configuration<double>& b) {
  const Vec9<double> d = local_difference(a, b);
  return {d.head<3>().cwiseAbs().maxCoeff(), d.segment<3>(3).cwiseAbs().maxCoeff(), d.tail<3>().norm()};
}

Configuration<double> polished_simulation_end(const ScenarioSetup& st, double t_end) {
  SimulationOptions so = st.sim;
  so.t_end = t_end;
  so.dt_out = 0;
  const SimulationResult r = simulate(st.model, make_state(st.pose.X, Vec5<double>(Vec5<double>::Zero())), so);
  EXPECT_EQ(r.status, Status::held);
  const Equilibrium e = polish_equilibrium(st.model, configuration_of(r.final_state));
  EXPECT_LE(e.balance_residual, kBalance);
  return e.X;
}

// At rest at an equilibrium the dynamics themselves must give v̇ = 0, with the rolling
// multipliers of the constrained solve equal to rolling_reactions.
void expect_at_rest(const Model& m, const Configuration<double>& X) {
  Workspace<double> ws;
  compute_positions(m, X, ws);
  compute_forward_dynamics(m, X, Vec9<double>(Vec9<double>::Zero()), ws);
  // v̇ [rad/s², m/s²] from a balance of forces ~1 N on masses ~0.04 kg and inertias ~1e-5
  // kg m²: rounding leaves ~1e-11.
  EXPECT_LE(ws.vdot.cwiseAbs().maxCoeff(), 1e-8);
  const Vec4<double> lambda = rolling_reactions(m, X);
  EXPECT_LE((lambda - ws.lambda).cwiseAbs().maxCoeff(), 1e-10 * ws.lambda.cwiseAbs().maxCoeff());
  // ∇V = Aᵀλ holds exactly at rest.
  const Vec9<double> g = potential_gradient(m, X);
  EXPECT_LE((g - ws.A.transpose() * lambda).cwiseAbs().maxCoeff(), 1e-12 * g.cwiseAbs().maxCoeff());
}

void check_scenario(const std::string& name, bool compare_rotation) {
  const ScenarioSetup st(name);
  EquilibriumOptions opt;
  opt.solver = EquilibriumSolver::ipopt;
  const Equilibrium ip = find_equilibrium(st.model, st.pose.X, opt);
  opt.solver = EquilibriumSolver::nlopt;
  const Equilibrium nl = find_equilibrium(st.model, st.pose.X, opt);
  for (const Equilibrium* e : {&ip, &nl}) {
    SCOPED_TRACE(name + " " + e->solver + ": " + e->message);
    EXPECT_TRUE(e->converged);
    EXPECT_EQ(e->status, EquilibriumStatus::converged);
    EXPECT_EQ(e->failure, EquilibriumFailure::none);
    EXPECT_EQ(e->newton_steps + e->solver_steps, e->iterations);
    EXPECT_LE(e->balance_residual, kBalance);
    EXPECT_LE(balance_residual(st.model, e->X), kBalance);
    EXPECT_GT(e->iterations, 0);
    expect_at_rest(st.model, e->X);
    // The rest point is physical.
    Workspace<double> ws;
    compute_positions(st.model, e->X, ws);
    for (double v : physical_margins(st.model, ws.geo).value) EXPECT_GT(v, 0);
  }
  const Distance solvers = distance(ip.X, nl.X);
  EXPECT_LE(solvers.joint_angle, kSolversAgree) << name;
  EXPECT_LE(solvers.position, kSolversAgree) << name;
  EXPECT_LE(solvers.rotation, kSolversAgree) << name;

  const Distance sim = distance(ip.X, polished_simulation_end(st, 30.0));
  EXPECT_LE(sim.joint_angle, kSimAngle) << name;
  EXPECT_LE(sim.position, kSimPosition) << name;
  if (compare_rotation) {
    EXPECT_LE(sim.rotation, kSimAngle) << name;
  }
  // The equilibrium is not the starting point: the family member depends on the path.
  EXPECT_GT(distance(ip.X, st.pose.X).joint_angle, 1e-4) << name;
}

TEST(equilibrium, PaperScenario) { check_scenario("paper", true); }

// In `centred` the spin about the opposition axis is nearly neutral, so only joint angles
// and positions are compared with the simulation.
TEST(equilibrium, CentredScenario) { check_scenario("centred", false); }

TEST(equilibrium, PolishReachesRoundingFromAPerturbedRestPoint) {
  const ScenarioSetup st("paper");
  const Configuration<double> X0 = polished_simulation_end(st, 30.0);
  Vec9<double> kick;
  kick << 1e-4, -2e-4, 1e-4, 1e-6, -1e-6, 2e-6, 1e-4, -1e-4, 2e-4;
  const Equilibrium e = polish_equilibrium(st.model, retract(X0, kick));
  EXPECT_TRUE(e.converged) << e.message;
  EXPECT_LE(e.balance_residual, kBalance);
  EXPECT_GT(e.polish_iterations, 0);
  EXPECT_EQ(e.iterations, 0);
  // Newton lands on the family near the kicked point, not back at X0 (the family is 4-dim).
  EXPECT_LT(distance(e.X, X0).joint_angle, 1e-3);
}

TEST(equilibrium, BalanceResidualIsRelative) {
  const ScenarioSetup st("paper");
  // At the starting point the object's weight is unbalanced: the residual is O(1).
  EXPECT_GT(balance_residual(st.model, st.pose.X), 0.1);
  // Its numerator is chart.hpp's balance force.
  const BalanceLinearisation lin = balance_linearisation(st.model, st.pose.X);
  const Vec5<double> r = balance_force(st.model, st.pose.X);
  EXPECT_LE((lin.r - r).cwiseAbs().maxCoeff(), 1e-13 * r.cwiseAbs().maxCoeff());
}

TEST(equilibrium, PotentialTermsAndMarginsMatchTheLibrary) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const ScenarioSetup st("paper");
  for (int k = 0; k < 5; ++k) {
    Vec9<double> d;
    for (int i = 0; i < 9; ++i) d[i] = (i >= 3 && i < 6 ? 1e-3 : 0.05) * u(rng);
    const Configuration<double> X = retract(st.pose.X, d);
    const double V = potential_at(st.model, X);
    EXPECT_NEAR(potential_terms(st.model, X).sum(), V, 1e-14 * std::abs(V));
    Workspace<double> ws;
    compute_positions(st.model, X, ws);
    const Margins mg = physical_margins(st.model, ws.geo);
    const auto g = margins_of(st.model, ws.geo);
    for (int j = 0; j < kNumMargins; ++j) EXPECT_EQ(g[j], mg.value[j]) << j;
  }
}

// The Newton steps change how the steps are solved, not which steps are taken: X_d is the
// reference's (every step by the solver from η = 0, every quantity recomputed per step). The
// reference for `paper` with Ipopt takes seconds; NLopt's reference takes the same steps
// (Ipopt's and NLopt's references agree to ~1e-14 there).
void expect_same_as_reference(const std::string& name, EquilibriumSolver solver) {
  const ScenarioSetup st(name);
  EquilibriumOptions opt;
  opt.solver = solver;
  const Equilibrium fast = find_equilibrium(st.model, st.pose.X, opt);
  opt.step_solve = StepSolve::solver;
  const Equilibrium ref = find_equilibrium(st.model, st.pose.X, opt);
  SCOPED_TRACE(name + " " + fast.solver + ": " + fast.message + " | reference: " + ref.message);
  ASSERT_TRUE(fast.converged);
  ASSERT_TRUE(ref.converged);
  EXPECT_EQ(fast.iterations, ref.iterations);
  EXPECT_GT(fast.newton_steps, 0);
  EXPECT_EQ(ref.newton_steps, 0);
  EXPECT_EQ(ref.solver_steps, ref.iterations);
  const Distance d = distance(fast.X, ref.X);
  EXPECT_LE(d.joint_angle, kSamePath);
  EXPECT_LE(d.position, kSamePath);
  EXPECT_LE(d.rotation, kSamePath);
}

TEST(equilibrium, NewtonStepsGiveTheReferenceRestPointPaper) {
  expect_same_as_reference("paper", EquilibriumSolver::nlopt);
}

TEST(equilibrium, NewtonStepsGiveTheReferenceRestPointCentred) {
  expect_same_as_reference("centred", EquilibriumSolver::ipopt);
  expect_same_as_reference("centred", EquilibriumSolver::nlopt);
}

// The trace travels in the result, one line a step (rejected tries have their own), and the
// library writes nothing itself; without opt.trace it stays empty and nothing else changes.
TEST(equilibrium, TraceComesBackInTheResult) {
  const ScenarioSetup st("paper");
  EquilibriumOptions opt;
  const Equilibrium plain = find_equilibrium(st.model, st.pose.X, opt);
  opt.trace = true;
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  const Equilibrium traced = find_equilibrium(st.model, st.pose.X, opt);
  EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
  EXPECT_TRUE(plain.trace.empty());
  int steps = 0;
  for (const std::string& line : traced.trace) {
    EXPECT_EQ(line.rfind("step ", 0), 0u) << line;
    if (line.find("rejected") == std::string::npos) ++steps;
  }
  EXPECT_EQ(steps, traced.iterations);
  EXPECT_EQ(traced.iterations, plain.iterations);
  EXPECT_TRUE(traced.X.q == plain.X.q && traced.X.x == plain.X.x && traced.X.quat == plain.X.quat);
}

TEST(equilibrium, ParseSolverAndStatusNames) {
  EXPECT_EQ(parse_solver("ipopt"), EquilibriumSolver::ipopt);
  EXPECT_EQ(parse_solver("nlopt"), EquilibriumSolver::nlopt);
  EXPECT_THROW(parse_solver("simplex"), std::invalid_argument);
  EXPECT_EQ(equilibrium_status_name(EquilibriumStatus::not_converged), "not_converged");
  EXPECT_EQ(equilibrium_failure_name(EquilibriumFailure::starting_point_not_physical), "starting_point_not_physical");
  EXPECT_EQ(equilibrium_failure_name(EquilibriumFailure::metric_not_positive_definite), "metric_not_positive_definite");
}

// Outcomes come back as a status; nothing is thrown.
static_assert(noexcept(find_equilibrium(std::declval<const Model&>(), std::declval<const Configuration<double>&>())));
static_assert(noexcept(polish_equilibrium(std::declval<const Model&>(), std::declval<const Configuration<double>&>())));

TEST(equilibrium_status, StartingPointNotPhysical) {
  const ScenarioSetup st("paper");
  Configuration<double> X = st.pose.X;
  X.x[0] += 0.02;  // pulls the object off finger 1: contact lost
  for (const Equilibrium& e : {find_equilibrium(st.model, X), polish_equilibrium(st.model, X)}) {
    SCOPED_TRACE(e.message);
    EXPECT_EQ(e.status, EquilibriumStatus::failed);
    EXPECT_EQ(e.failure, EquilibriumFailure::starting_point_not_physical);
    EXPECT_FALSE(e.converged);
    EXPECT_NE(e.message.find("not physical (contact_lost)"), std::string::npos);
  }
}

// X_d of the paper scenario with OPT, by Newton steps and by the solver alone: CHECK on each.
template <class Check>
void for_both_step_solves(EquilibriumOptions opt, Check&& check) {
  const ScenarioSetup st("paper");
  for (StepSolve how : {StepSolve::newton, StepSolve::solver}) {
    opt.step_solve = how;
    const Equilibrium e = find_equilibrium(st.model, st.pose.X, opt);
    SCOPED_TRACE(e.message);
    check(e);
  }
}

TEST(equilibrium_status, MovementOutOfStepsIsNotConverged) {
  EquilibriumOptions opt;
  opt.solver = EquilibriumSolver::nlopt;
  opt.max_steps = 3;
  for_both_step_solves(opt, [](const Equilibrium& e) {
    EXPECT_EQ(e.status, EquilibriumStatus::not_converged);
    EXPECT_EQ(e.failure, EquilibriumFailure::none);
    EXPECT_FALSE(e.converged);
    EXPECT_EQ(e.iterations, 3);
    EXPECT_NE(e.message.find("stopped after 3 movement steps"), std::string::npos);
  });
}

TEST(equilibrium_status, MetricNotPositiveDefinite) {
  EquilibriumOptions opt;
  opt.solver = EquilibriumSolver::nlopt;
  opt.mass_shift = -1e3;  // G = damping − 1e3/s · mass: negative definite
  for_both_step_solves(opt, [](const Equilibrium& e) {
    EXPECT_EQ(e.status, EquilibriumStatus::failed);
    EXPECT_EQ(e.failure, EquilibriumFailure::metric_not_positive_definite);
    EXPECT_FALSE(e.converged);
    EXPECT_EQ(e.iterations, 0);
  });
}

// ---- Derivatives ------------------------------------------------------------------------

// A non-equilibrium configuration near the starting point, the orientation turned off the identity.
Configuration<double> test_point(const ScenarioSetup& st) {
  Vec9<double> d;
  d << 0.01, -0.02, 0.015, 2e-4, -1e-4, 3e-4, 0.05, -0.03, 0.08;
  return retract(st.pose.X, d);
}

template <class M>
double relative_error(const M& exact, const M& fd) {
  return (exact - fd).cwiseAbs().maxCoeff() / exact.cwiseAbs().maxCoeff();
}

TEST(equilibrium_derivatives, PotentialGradientOnSO3) {
  const ScenarioSetup st("paper");
  const Configuration<double> X = test_point(st);
  const Vec9<double> g = potential_gradient(st.model, X);
  Vec9<double> fd;
  const double h = 1e-6;
  for (int j = 0; j < 9; ++j) {
    const Vec9<double> e = h * Vec9<double>::Unit(j);
    fd[j] = (potential_at(st.model, retract(X, e)) - potential_at(st.model, retract(X, Vec9<double>(-e)))) / (2 * h);
  }
  EXPECT_LE(relative_error(g, fd), kDerivative);
}

TEST(equilibrium_derivatives, PolishJacobianOnSO3) {
  const ScenarioSetup st("paper");
  for (const Configuration<double>& X : {test_point(st), polished_simulation_end(st, 30.0)}) {
    const BalanceLinearisation lin = balance_linearisation(st.model, X);
    Eigen::Matrix<double, 5, 9> fd;
    const double h = 1e-6;
    for (int k = 0; k < 9; ++k) {
      const Vec9<double> e = h * Vec9<double>::Unit(k);
      fd.col(k) = (balance_force(st.model, retract(X, e)) - balance_force(st.model, retract(X, Vec9<double>(-e)))) /
                  (2 * h);
    }
    EXPECT_LE(relative_error(lin.J, fd), kDerivative);
  }
}

// admissible_linearisation's identity for J N against balance_linearisation's nested duals, and
// its Nᵀ H N against the step objective's Hessian at η = 0 (I + Wᵀ Nᵀ H N W / E).
TEST(equilibrium_derivatives, AdmissibleLinearisationMatchesTheNestedDuals) {
  const ScenarioSetup st("paper");
  for (const Configuration<double>& X : {test_point(st), polished_simulation_end(st, 30.0)}) {
    const AdmissibleLinearisation al = admissible_linearisation(st.model, X);
    const BalanceLinearisation lin = balance_linearisation(st.model, X);
    const Mat95<double> N = null_space_at(st.model, X);
    const Eigen::Matrix<double, 5, 5> JN = lin.J * N;
    EXPECT_LE(relative_error(al.JN, JN), kSameDerivative);
    // r vanishes at the rest point: compared on the scale of the forces that make it up.
    const double force_scale = (potential_gradient(st.model, X).cwiseAbs().maxCoeff() * N.cwiseAbs().maxCoeff());
    EXPECT_LE((al.r - lin.r).cwiseAbs().maxCoeff(), kSameDerivative * force_scale);
    // The ½ ∇_θV · (N_θb × N_θa) term matters: J N is not symmetric, Nᵀ H N is.
    EXPECT_GT((JN - JN.transpose()).cwiseAbs().maxCoeff(), 1e-6 * JN.cwiseAbs().maxCoeff());
    const MovementStep step = make_movement_step(st.model, X, 2e-3, EquilibriumOptions{});
    const Eigen::Matrix<double, 5, 5> H0 =
        step.lagrangian_hessian(MovementStep::Vec::Zero(), 1.0, MovementStep::Con::Zero());
    const Eigen::Matrix<double, 5, 5> H0_from_NHN =
        Eigen::Matrix<double, 5, 5>::Identity() + step.W.transpose() * al.NHN * step.W / step.energy_scale;
    EXPECT_LE(relative_error(H0_from_NHN, H0), kSameDerivative);
  }
}

// Jet<9> does Dual's arithmetic direction by direction: the same bits. Jet2<5> gives the
// second derivatives of nested duals (to rounding).
TEST(equilibrium_derivatives, JetsMatchDualNumbers) {
  const ScenarioSetup st("paper");
  const Configuration<double> X = test_point(st);
  using J = Jet<9>;
  Vec9<J> delta;
  for (int j = 0; j < 9; ++j) delta[j].der[j] = 1;
  const auto t = potential_terms(st.model, retract(X, delta));
  for (int j = 0; j < 9; ++j) {
    Vec9<Dual<double>> d = Vec9<Dual<double>>::Zero();
    d[j].der = 1;
    const auto td = potential_terms(st.model, retract(X, d));
    for (int i = 0; i < kNumTerms; ++i) EXPECT_EQ(t[i].der[j], td[i].der) << i << " " << j;
  }
  Eigen::Matrix<double, 9, 5> dirs;
  for (int j = 0; j < 9; ++j)
    for (int a = 0; a < 5; ++a) dirs(j, a) = std::sin(1.0 + j + 3.0 * a);
  using J2 = Jet2<5>;
  Vec9<J2> d2;
  for (int j = 0; j < 9; ++j)
    for (int a = 0; a < 5; ++a) d2[j].g[a] = dirs(j, a);
  const J2 V = potential_at(st.model, retract(X, d2));
  Eigen::Matrix<double, 5, 5> H, Hd;
  Vec5<double> g, gd;
  for (int a = 0; a < 5; ++a) {
    g[a] = V.g[a];
    for (int b = 0; b <= a; ++b) {
      H(a, b) = H(b, a) = V.h[J2::index(a, b)];
      Vec9<Dual<Dual<double>>> dd;
      for (int j = 0; j < 9; ++j) {
        dd[j] = Dual<Dual<double>>(0.0);
        dd[j].val.der = dirs(j, a);
        dd[j].der.val = dirs(j, b);
      }
      const Dual<Dual<double>> Vd = potential_at(st.model, retract(X, dd));
      Hd(a, b) = Hd(b, a) = Vd.der.der;
      if (b == 0) gd[a] = Vd.val.der;
    }
  }
  EXPECT_LE(relative_error(g, gd), kSameDerivative);
  EXPECT_LE(relative_error(H, Hd), kSameDerivative);
  EXPECT_NEAR(V.val, potential_at(st.model, X), 1e-15 * std::abs(V.val));
}

class equilibrium_step : public ::testing::Test {
 protected:
  equilibrium_step() : st_("paper") {
    step_ = make_movement_step(st_.model, test_point(st_), 2e-3, EquilibriumOptions{});
    eta_ << 0.3, -0.7, 0.2, 0.5, -0.4;
  }
  ScenarioSetup st_;
  MovementStep step_;
  MovementStep::Vec eta_;
  static constexpr double h = 1e-5;  // η is O(1)
};

TEST_F(equilibrium_step, ObjectiveGradientAndConstraintJacobian) {
  MovementStep::Vec grad, fd_grad;
  Eigen::Matrix<double, 14, 5> jac, fd_jac;
  step_.first_derivatives(eta_, grad, jac);
  for (int j = 0; j < 5; ++j) {
    const MovementStep::Vec e = h * MovementStep::Vec::Unit(j);
    fd_grad[j] = (step_.objective(eta_ + e) - step_.objective(eta_ - e)) / (2 * h);
    fd_jac.col(j) = (step_.constraints(eta_ + e) - step_.constraints(eta_ - e)) / (2 * h);
  }
  EXPECT_LE(relative_error(grad, fd_grad), kDerivative);
  EXPECT_LE(relative_error(jac, fd_jac), kDerivative);
  // The step moves the configuration: a rotation part is in play.
  EXPECT_GT(Vec9<double>(step_.B * eta_).tail<3>().norm(), 1e-6);
}

TEST_F(equilibrium_step, LagrangianHessian) {
  MovementStep::Con mu;
  for (int j = 0; j < 14; ++j) mu[j] = 0.1 * (j + 1) * (j % 2 ? -1 : 1);
  const double sigma = 0.7;
  const Eigen::Matrix<double, 5, 5> H = step_.lagrangian_hessian(eta_, sigma, mu);
  EXPECT_LE((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-14 * H.cwiseAbs().maxCoeff());
  Eigen::Matrix<double, 5, 5> fd;
  for (int j = 0; j < 5; ++j) {
    const MovementStep::Vec e = h * MovementStep::Vec::Unit(j);
    MovementStep::Vec gp, gm;
    Eigen::Matrix<double, 14, 5> jp, jm;
    step_.first_derivatives(eta_ + e, gp, jp);
    step_.first_derivatives(eta_ - e, gm, jm);
    fd.col(j) = (sigma * (gp - gm) + (jp - jm).transpose() * mu) / (2 * h);
  }
  EXPECT_LE(relative_error(H, fd), kDerivative);
}

// For a short step the minimising movement is the explicit gradient step of the flow:
// ξ = −τ (NᵀGN)⁻¹ Nᵀ∇V + O(τ²).
TEST(equilibrium, ShortStepIsTheGradientFlowStep) {
  const ScenarioSetup st("paper");
  const Configuration<double> X = test_point(st);
  EquilibriumOptions opt;
  const double tau = 1e-7;
  const MovementStep step = make_movement_step(st.model, X, tau, opt);
  for (EquilibriumSolver s : {EquilibriumSolver::ipopt, EquilibriumSolver::nlopt}) {
    opt.solver = s;
    const StepSolution sol = make_step_solver(opt)->solve(step);
    ASSERT_TRUE(sol.ok) << sol.message;
    const Mat95<double> N = null_space_at(st.model, X);
    Eigen::Matrix<double, 9, 9> G = damping_metric(st.model, X);
    G.diagonal() += opt.mass_shift * mass_diagonal_at(st.model, X);
    const Vec5<double> xi_flow = -tau * (N.transpose() * G * N).ldlt().solve(balance_force(st.model, X));
    const Vec9<double> moved = step.B * sol.eta, expected = N * xi_flow;
    EXPECT_LE((moved - expected).cwiseAbs().maxCoeff(), 1e-4 * expected.cwiseAbs().maxCoeff()) << solver_name(s);
  }
}

}  // namespace
}  // namespace softpinch::analysis
