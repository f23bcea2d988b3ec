// The pinch's equilibria as a continuation problem (continuation.hpp): the balance
//   F(X, p) = N(X; p)ᵀ ∇V(X; p) = 0      (MODEL.md §12; 5 equations on the 9-dimensional X)
// followed along one setting p of the model. At fixed p the equilibria form a 4-dimensional
// family; the continuation's phase conditions make the branch a curve.
//
// What changes with p. The model at p is the scenario's model with that setting replaced
// and every derived constant (f_d/(r1+r2), y01(0) + y02(0), Δx_di, the inertias about the
// joints) recomputed; the controller's reference joint angles q(0) stay those of the
// scenario's initial pose, so along the branch the closed loop is one fixed controller in a
// changing plant. F_p is exact: the model is built in dual numbers with p seeded
// (cast_parameters, set_parameter), so any setting that enters V or N can be followed.
//
// The settings: every real parameter of parameter_table() by name, and `k` for k1 = k2 = k.
// One that does not enter F (a damping, an inertia, the face sizes h and d) leaves X_d where
// it is: following it is refused (parameter_moves_equilibrium).
#pragma once

#include <complex>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "softpinch/analysis/chart.hpp"
#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/model.hpp"

namespace softpinch::analysis {

// A setting to follow: a parameter of the table, or `k` (both tip stiffnesses).
struct BranchParameter {
  std::string name;                 // as the user wrote it
  std::vector<std::string> fields;  // the parameters it sets (k: k1 and k2)
  std::string unit;
};

// The setting called NAME; throws InvalidValue (key "--param", the name, the allowed names)
// for an unknown one.
BranchParameter parse_branch_parameter(std::string_view name);

// The setting's value in M (k: k1, which must then equal k2; throws InvalidValue otherwise).
double parameter_value(const Model& m, const BranchParameter& param);

// The parameters P with the setting at VALUE, in any scalar.
template <class S>
BasicParameters<S> parameters_at(const Parameters& base, const BranchParameter& param, const S& value) {
  BasicParameters<S> p = cast_parameters<S>(base);
  for (const std::string& f : param.fields) set_parameter(p, f, value);
  return p;
}

// Which family member the branch follows (docs/continuation.md): steps orthogonal to the
// family's tangent (the continuation's default phase conditions), or steps that satisfy the
// rolling constraints A(X_k) δ = 0 — admissible, as the closed loop's own motion is: to first
// order the member the closed loop settles to when the setting changes slowly.
enum class BranchPhase { family_normal, rolling };
std::string_view branch_phase_name(BranchPhase p);
// "family-normal" or "rolling"; throws InvalidValue (key "--phase") otherwise.
BranchPhase parse_branch_phase(std::string_view name);

class EquilibriumBranchProblem {
 public:
  using Point = Configuration<double>;

  // BASE: the scenario's model (its q0 is kept along the branch).
  EquilibriumBranchProblem(const Model& base, BranchParameter param, double length_scale = 0.01,
                           BranchPhase phase = BranchPhase::rolling);

  int dimension() const { return kNv; }
  int equations() const { return kNfree; }

  // F(base ⊞ w, p): r_a = d/ds V(Y ⊞ s N_a(Y)) at s = 0 with Y = base ⊞ w (the form of
  // balance_linearisation), in one dual layer more than S.
  template <class S>
  Eigen::Matrix<S, Eigen::Dynamic, 1> residual(const Point& base, const Eigen::Matrix<S, Eigen::Dynamic, 1>& w,
                                               const S& p) const {
    using S2 = Dual<S>;
    const BasicModel<S> m1(parameters_at<S>(base_.p, param_, p), base_.q0);
    const BasicModel<S2> m2(parameters_at<S2>(base_.p, param_, S2(p)), base_.q0);
    const Vec9<S> delta = w.template head<kNv>();
    const Configuration<S> Y = analysis::retract(base, delta);
    Workspace<S> ws;
    compute_finger_kinematics(m1.p, Y.q, ws.kin);
    compute_contact_geometry(m1.p, ws.kin, Y, ws.geo);
    const Mat95<S> N = null_space_basis(m1.p, ws.kin, ws.geo);
    const Configuration<S2> Y2{Y.q.template cast<S2>(), Y.x.template cast<S2>(), Y.quat.template cast<S2>()};
    S2 s;
    s.der = S(1);
    Eigen::Matrix<S, Eigen::Dynamic, 1> r(kNfree);
    for (int a = 0; a < kNfree; ++a) {
      const Vec9<S2> step = N.col(a).template cast<S2>() * s;
      const Configuration<S2> Z = plus_configuration(Y2, step);
      Workspace<S2> w2;
      compute_finger_kinematics(m2.p, Z.q, w2.kin);
      compute_contact_geometry(m2.p, w2.kin, Z, w2.geo);
      r[a] = potential_energy(m2, Z, w2).der;
    }
    return r;
  }

  Point retract(const Point& base, const Eigen::VectorXd& w) const;
  // w with base ⊞ w = X (chart.hpp's local_difference): the continuation's path-error estimate.
  Eigen::VectorXd difference(const Point& base, const Point& X) const;
  // Natural sizes of the local coordinates: 1 rad for angles, length_scale for positions.
  Eigen::VectorXd scales() const;
  // The 14 eigenvalues of the closed loop linearised at (X, p) (stability.hpp).
  Eigen::VectorXcd spectrum(const Point& X, double p) const;
  // "" when the model at p is valid and X satisfies every §4 condition; else the setting's
  // range or the failed condition (its status name, e.g. past_rim).
  std::string stop_reason(const Point& X, double p) const;
  // balance_residual of the model at p.
  double residual_norm(const Point& X, double p) const;
  // The phase conditions: A(X) (4 × 9, the rolling rows) for BranchPhase::rolling, none
  // (0 × 9: the family's normal) otherwise.
  Eigen::MatrixXd phase_rows(const Point& X, double p) const;

  // The model at p (validated: throws InvalidValue out of range).
  Model model_at(double p) const;
  const BranchParameter& parameter() const { return param_; }
  const Model& base() const { return base_; }

 private:
  Model base_;
  BranchParameter param_;
  double length_scale_;
  BranchPhase phase_;
};

// Whether the setting enters F at (X, value): some component of ∂F/∂p is non-zero.
bool parameter_moves_equilibrium(const EquilibriumBranchProblem& problem, const Configuration<double>& X,
                                 double value);

// The settings that a stability sweep may vary at X without moving the equilibrium: the
// parameters of parameter_table(), in its order, that leave F unchanged
// (parameter_moves_equilibrium is false at M's value: ∂F/∂p = 0 exactly) and change the closed
// loop linearised at X (closed_loop_jacobian of the model with the setting doubled, or set to 1
// where it is 0, differs from M's). For the paper scenario: the dampings c_phi, c1, c2, c20,
// c_delta1, c_delta2 and the inertias I_XX, I_YY, I_ZZ, I_XX21, I_YY11, I_YY21 (not h, d: they
// enter only the conditions of §4; not r0, I_XX11: they enter nothing).
std::vector<std::string> settings_at_fixed_equilibrium(const Model& m, const Configuration<double>& X);

}  // namespace softpinch::analysis
