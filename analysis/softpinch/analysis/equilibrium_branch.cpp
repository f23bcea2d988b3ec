#include "softpinch/analysis/equilibrium_branch.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "softpinch/analysis/equilibrium_internal.hpp"
#include "softpinch/analysis/stability.hpp"
#include "softpinch/number_text.hpp"
#include "softpinch/simulator.hpp"

namespace softpinch::analysis {

namespace {

std::string allowed_names() {
  std::string s = "k (k1 = k2)";
  for (const ParameterInfo& info : parameter_table()) s += ", " + std::string(info.name);
  return s;
}

}  // namespace

BranchParameter parse_branch_parameter(std::string_view name) {
  if (name == "k") return {"k", {"k1", "k2"}, "N/m^2"};
  for (const ParameterInfo& info : parameter_table())
    if (info.name == name) return {std::string(name), {std::string(name)}, std::string(info.unit)};
  throw InvalidValue("--param", std::string(name), "one of " + allowed_names());
}

double parameter_value(const Model& m, const BranchParameter& param) {
  double value = 0;
  bool first = true;
  for (const std::string& f : param.fields) {
    double v = 0;
    for_each_parameter(m.p, [&](std::string_view n, const double& x) {
      if (n == f) v = x;
    });
    if (!first && v != value)
      throw InvalidValue(param.name, param.fields.front() + " = " + format_digits(value, 17) + ", " + f + " = " + format_digits(v, 17),
                         "equal values (" + param.name + " sets them together)");
    value = v;
    first = false;
  }
  return value;
}

std::string_view branch_phase_name(BranchPhase p) {
  return p == BranchPhase::rolling ? "rolling" : "family-normal";
}

BranchPhase parse_branch_phase(std::string_view name) {
  if (name == "family-normal") return BranchPhase::family_normal;
  if (name == "rolling") return BranchPhase::rolling;
  throw InvalidValue("--phase", std::string(name), "family-normal or rolling");
}

EquilibriumBranchProblem::EquilibriumBranchProblem(const Model& base, BranchParameter param, double length_scale,
                                                   BranchPhase phase)
    : base_(base), param_(std::move(param)), length_scale_(length_scale), phase_(phase) {}

Eigen::MatrixXd EquilibriumBranchProblem::phase_rows(const Point& X, double p) const {
  if (phase_ != BranchPhase::rolling) return Eigen::MatrixXd(0, kNv);
  Workspace<double> ws;
  compute_positions(model_at(p), X, ws);
  return ws.A;
}

Configuration<double> EquilibriumBranchProblem::retract(const Point& base, const Eigen::VectorXd& w) const {
  Configuration<double> X = analysis::retract(base, Vec9<double>(w.head<kNv>()));
  X.quat.normalize();
  return X;
}

Eigen::VectorXd EquilibriumBranchProblem::difference(const Point& base, const Point& X) const {
  return Eigen::VectorXd(local_difference(base, X));
}

Eigen::VectorXd EquilibriumBranchProblem::scales() const {
  Eigen::VectorXd s = Eigen::VectorXd::Ones(kNv);
  s.segment<3>(3).setConstant(length_scale_);
  return s;
}

Model EquilibriumBranchProblem::model_at(double p) const {
  return Model(parameters_at<double>(base_.p, param_, p), base_.q0);
}

Eigen::VectorXcd EquilibriumBranchProblem::spectrum(const Point& X, double p) const {
  const Matrix14 J = closed_loop_jacobian(model_at(p), X);
  return Eigen::EigenSolver<Matrix14>(J, false).eigenvalues();
}

std::string EquilibriumBranchProblem::stop_reason(const Point& X, double p) const {
  try {
    const Model m = model_at(p);
    Workspace<double> ws;
    compute_positions(m, X, ws);
    return std::string(detail::failed_condition(physical_margins(m, ws.geo)));
  } catch (const InvalidValue& e) {
    return e.what();
  }
}

double EquilibriumBranchProblem::residual_norm(const Point& X, double p) const {
  return balance_residual(model_at(p), X);
}

bool parameter_moves_equilibrium(const EquilibriumBranchProblem& problem, const Configuration<double>& X,
                                 double value) {
  using D = Dual<double>;
  const Eigen::Matrix<D, Eigen::Dynamic, 1> w = Eigen::Matrix<D, Eigen::Dynamic, 1>::Zero(kNv);
  const Eigen::Matrix<D, Eigen::Dynamic, 1> r = problem.residual<D>(X, w, D(value, 1.0));
  for (int a = 0; a < r.size(); ++a)
    if (r[a].der != 0) return true;
  return false;
}

std::vector<std::string> settings_at_fixed_equilibrium(const Model& m, const Configuration<double>& X) {
  std::vector<std::string> out;
  const Matrix14 J = closed_loop_jacobian(m, X);
  for (const ParameterInfo& info : parameter_table()) {
    const EquilibriumBranchProblem problem(m, parse_branch_parameter(info.name));
    const double value = parameter_value(m, problem.parameter());
    if (parameter_moves_equilibrium(problem, X, value)) continue;
    const Model changed = problem.model_at(value != 0 ? 2 * value : 1.0);
    if (closed_loop_jacobian(changed, X) != J) out.emplace_back(info.name);
  }
  return out;
}

}  // namespace softpinch::analysis
