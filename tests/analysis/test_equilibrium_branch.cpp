// The pinch's balance as a continuation problem (equilibrium_branch.hpp): its residual is the
// balance N(X)ᵀ∇V(X) of the model at p, its derivatives in the chart are the exact balance
// linearisation, ∂F/∂p agrees with central differences for settings of every kind, and a
// setting that does not enter the balance is recognised.
#include <cmath>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/analysis/equilibrium_branch.hpp"
#include "test_support.hpp"

namespace softpinch::analysis {
namespace {

using D = Dual<double>;
using VecD = Eigen::Matrix<D, Eigen::Dynamic, 1>;

struct Fixture {
  test::Scenario sc;
  Configuration<double> X = sc.pose.X;  // a physical configuration off equilibrium
  Fixture() { X.q += Vec3<double>(1e-3, -2e-3, 1.5e-3); }
};

TEST(EquilibriumBranch, ResidualIsTheBalanceOfTheModelAtP) {
  const Fixture f;
  for (const char* name : {"k", "f_d", "l1", "M"}) {
    const EquilibriumBranchProblem problem(f.sc.model, parse_branch_parameter(name));
    const double p = 1.1 * parameter_value(f.sc.model, problem.parameter());
    const Eigen::VectorXd r = problem.residual<double>(f.X, Eigen::VectorXd::Zero(kNv), p);
    const Vec5<double> ref = balance_force(problem.model_at(p), f.X);
    EXPECT_LT((r - ref).cwiseAbs().maxCoeff(), 1e-12 * ref.cwiseAbs().maxCoeff()) << name;
  }
}

TEST(EquilibriumBranch, ChartJacobianIsTheBalanceLinearisation) {
  const Fixture f;
  const EquilibriumBranchProblem problem(f.sc.model, parse_branch_parameter("k"));
  const double p = parameter_value(f.sc.model, problem.parameter());
  const BalanceLinearisation lin = balance_linearisation(f.sc.model, f.X);
  for (int k = 0; k < kNv; ++k) {
    VecD w = VecD::Zero(kNv);
    w[k].der = 1;
    const VecD r = problem.residual<D>(f.X, w, D(p));
    for (int a = 0; a < kNfree; ++a)
      EXPECT_NEAR(r[a].der, lin.J(a, k), 1e-12 * lin.J.cwiseAbs().maxCoeff()) << "row " << a << " col " << k;
  }
}

TEST(EquilibriumBranch, ParameterDerivativeAgainstCentralDifferences) {
  const Fixture f;
  for (const char* name : {"k", "k1", "f_d", "l1", "r2", "M", "g", "L", "gamma_M", "M_hat0"}) {
    const EquilibriumBranchProblem problem(f.sc.model, parse_branch_parameter(name));
    const double p = parameter_value(f.sc.model, problem.parameter());
    const VecD r = problem.residual<D>(f.X, VecD::Zero(kNv), D(p, 1.0));
    const double h = 1e-5 * std::abs(p);
    const Eigen::VectorXd rp = problem.residual<double>(f.X, Eigen::VectorXd::Zero(kNv), p + h);
    const Eigen::VectorXd rm = problem.residual<double>(f.X, Eigen::VectorXd::Zero(kNv), p - h);
    double scale = 0, err = 0;
    for (int a = 0; a < kNfree; ++a) {
      scale = std::max(scale, std::abs(r[a].der));
      err = std::max(err, std::abs(r[a].der - (rp[a] - rm[a]) / (2 * h)));
    }
    EXPECT_GT(scale, 0) << name;
    // O(h²) truncation and O(ε|F|/h) rounding: ~1e-7 of the derivative at this step.
    EXPECT_LT(err, 1e-6 * scale) << name;
    EXPECT_TRUE(parameter_moves_equilibrium(problem, f.X, p)) << name;
  }
}

TEST(EquilibriumBranch, SettingsOutsideTheBalanceAreRecognised) {
  const Fixture f;
  for (const char* name : {"c_phi", "c1", "c_delta2", "I_XX", "h", "d"}) {
    const EquilibriumBranchProblem problem(f.sc.model, parse_branch_parameter(name));
    EXPECT_FALSE(parameter_moves_equilibrium(problem, f.X, parameter_value(f.sc.model, problem.parameter()))) << name;
  }
}

// The list the stability command's sweeps have used so far ("parameters that enter the
// dynamics but not V"), as a set: the settings analysis derives must be exactly these.
TEST(EquilibriumBranch, SettingsAtFixedEquilibriumAreTheSweepableOnes) {
  const Fixture f;
  const std::vector<std::string> got = settings_at_fixed_equilibrium(f.sc.model, f.X);
  const std::set<std::string> expected = {"c_phi", "c1",     "c2",     "c20",    "c_delta1", "c_delta2",
                                          "I_XX",  "I_YY",   "I_ZZ",   "I_XX21", "I_YY11",   "I_YY21"};
  EXPECT_EQ(std::set<std::string>(got.begin(), got.end()), expected);
  EXPECT_EQ(got.size(), expected.size());  // no name twice
  // In the order of parameter_table().
  std::vector<std::string> table_order;
  for (const ParameterInfo& info : parameter_table())
    if (expected.count(std::string(info.name))) table_order.emplace_back(info.name);
  EXPECT_EQ(got, table_order);
}

TEST(EquilibriumBranch, NamesAndRangesAreChecked) {
  EXPECT_THROW(parse_branch_parameter("stiffness"), InvalidValue);
  try {
    parse_branch_parameter("stiffness");
  } catch (const InvalidValue& e) {
    EXPECT_NE(std::string(e.what()).find("--param = stiffness"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("k (k1 = k2)"), std::string::npos) << e.what();
  }
  test::Scenario sc;
  Parameters p = sc.p;
  p.k2 = 2 * p.k1;
  EXPECT_THROW(parameter_value(Model(p, sc.pose.X.q), parse_branch_parameter("k")), InvalidValue);
  const EquilibriumBranchProblem problem(sc.model, parse_branch_parameter("k"));
  EXPECT_EQ(problem.stop_reason(sc.pose.X, parameter_value(sc.model, problem.parameter())), "");
  EXPECT_NE(problem.stop_reason(sc.pose.X, -1.0).find("k1"), std::string::npos);
}

}  // namespace
}  // namespace softpinch::analysis
