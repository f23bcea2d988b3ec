// Private to the equilibrium's .cpp files: the per-point quantities of the movement, the
// step's whitening, and the small physical checks that balance.cpp, movement_step.cpp and
// equilibrium.cpp share. Not installed for other layers to use.
#pragma once

#include <limits>
#include <string>
#include <string_view>

#include <Eigen/Cholesky>

#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/dual.hpp"

namespace softpinch::analysis::detail {

using D1 = Dual<double>;
using D2 = Dual<Dual<double>>;
using Mat5 = Eigen::Matrix<double, 5, 5>;
using MarginVector = Eigen::Matrix<double, kNumMargins, 1>;
using TermGradients = Eigen::Matrix<double, kNv, kNumTerms>;  // ∇V_t, one column per term

template <class S>
S potential_of(const Model& m, const Configuration<S>& Y) {
  Workspace<S> ws;
  compute_finger_kinematics(m.p, Y.q, ws.kin);
  compute_contact_geometry(m.p, ws.kin, Y, ws.geo);
  return potential_energy(m, Y, ws);
}

template <class S>
void potential_and_margins(const Model& m, const Configuration<S>& Y, S& V, Eigen::Matrix<S, kNumMargins, 1>& g) {
  Workspace<S> ws;
  compute_finger_kinematics(m.p, Y.q, ws.kin);
  compute_contact_geometry(m.p, ws.kin, Y, ws.geo);
  V = potential_energy(m, Y, ws);
  g = margins_of(m, ws.geo);
}

inline Configuration<double> normalised(Configuration<double> X) {
  X.quat.normalize();
  return X;
}

// ---- Physical checks (balance.cpp) --------------------------------------------------------

// The smallest margin of the physical conditions of §4 (≤ 0: some condition fails).
double smallest_margin(const Model& m, const Configuration<double>& X);
// The status name of the first condition of §4 that MG fails (e.g. past_rim); "" when none.
std::string_view failed_condition(const Margins& mg);
// failed_condition at X, "none" when every condition holds.
std::string first_failed_condition(const Model& m, const Configuration<double>& X);
// The natural sizes of the margins (r_i, h/2, d/2, 1): the step's constraints are the
// margins divided by them.
MarginVector margin_scales(const Parameters& p);

// ---- Pieces of the balance (balance.cpp) -------------------------------------------------

// ∇V_t of every term in velocity coordinates at X: one pass of Jet<9>, equal to the bit to
// one Dual<double> pass per coordinate.
TermGradients term_gradients(const Model& m, const Configuration<double>& X);
// balance_residual (balance.hpp) from the term gradients and N at X.
double balance_residual_of(const TermGradients& grad, const Mat95<double>& N);
// admissible_linearisation's r and Nᵀ H N, from V(X ⊞ N ξ) to second order in ξ.
void potential_along_admissible(const Model& m, const Configuration<double>& X, const Mat95<double>& N,
                                AdmissibleLinearisation& out);
// admissible_linearisation's J N from its Nᵀ H N, with N and ∇V at X given.
void balance_along_admissible(const Model& m, const Configuration<double>& X, const Mat95<double>& N,
                              const Vec9<double>& gradient, AdmissibleLinearisation& out);

// ---- A point of the movement and its steps (movement_step.cpp) ----------------------------

// A point X_k of the movement with what every step from it needs, whatever τ: computed once
// per X_k, kept through the retries.
struct MovementPoint {
  Configuration<double> X;                      // quaternion normalised
  Mat95<double> N = Mat95<double>::Zero();      // N(X)
  Vec9<double> gradient = Vec9<double>::Zero(); // ∇V(X)
  double residual = 0;                          // balance_residual(m, X) (make_point only)
  // From prepare_point:
  bool prepared = false;
  bool metric_ok = false;
  // NᵀGN = L Lᵀ. Built factorised (of I): a default LLT leaves its info unset, and copying
  // the point would read it.
  Eigen::LLT<Mat5> metric{Mat5(Mat5::Identity())};
  Vec5<double> r = Vec5<double>::Zero();        // Nᵀ∇V
  double e = 0;                                 // rᵀ(NᵀGN)⁻¹r: E_k = τ e
  Mat5 LinvT = Mat5::Zero();                    // L⁻ᵀ
  AdmissibleLinearisation lin;                  // Nᵀ H N, and J N once have_JN
  bool have_JN = false;                         // J N is needed only by the contraction limit
};

// The point at X with N, ∇V (the sum of the term gradients) and the balance residual.
MovementPoint make_point(const Model& m, const Configuration<double>& X);
// The metric's factor, r, e and L⁻ᵀ (metric_ok false when NᵀGN is not positive definite).
void prepare_metric(const Model& m, MovementPoint& pt, const EquilibriumOptions& opt);
// prepare_metric, then Nᵀ H N: what the Newton steps need.
void prepare_point(const Model& m, MovementPoint& pt, const EquilibriumOptions& opt);

// The whitening of one step (equilibrium.hpp): ξ = W η, δ = B η.
struct StepScaling {
  double energy = 1;                       // E_k [J]
  Mat5 W = Mat5::Zero();
  Mat95<double> B = Mat95<double>::Zero();
};
StepScaling scaling(const MovementPoint& pt, double tau);
// The step problem at τ from the point and its whitening: what make_movement_step returns,
// and what the solvers get from the Newton path.
MovementStep movement_step_at(const Model& m, const MovementPoint& pt, double tau, const StepScaling& sc);

// The largest τ' ≤ τ that keeps the step well-posed (EquilibriumOptions::min_curvature and
// contraction_onset): from the step problem's own Hessian and balance_linearisation (the
// reference), or from the point's Nᵀ H N and J N.
double limit_tau(const Model& m, const MovementStep& st, const EquilibriumOptions& opt, bool contraction);
double limit_tau_at(const Model& m, MovementPoint& pt, double tau, const EquilibriumOptions& opt, bool contraction);

// An interior step solution refined by at most two Newton steps on ∇f(η) = 0 with the
// exact Hessian, while |∇f| > tol and the steps reduce it. Returns the final |∇f|.
double refine_interior(const MovementStep& st, MovementStep::Vec& eta, double tol);

struct NewtonSolution {
  Vec5<double> eta = Vec5<double>::Zero();
  double grad_norm = std::numeric_limits<double>::infinity();
  int evaluations = 0;  // gradient passes
  int hessians = 0;     // Hessian passes after the one at η = 0
  bool ok = false;      // converged, with every scaled margin ≥ newton_margin
};
// Newton on ∇f(η) = 0 from η = 0 (equilibrium.hpp, "Solving the steps").
NewtonSolution newton_step(const Model& m, const MovementPoint& pt, const StepScaling& sc,
                           const EquilibriumOptions& opt);

// Scaled size of δ: radians for angles, metres / length_scale for positions.
double scaled_size(const Vec9<double>& delta, double length_scale);

}  // namespace softpinch::analysis::detail
