// ROS34PW2: Rang and Angermann's Rosenbrock-W method of order 3 with an embedded method of
// order 2, four stages, stiffly accurate and L-stable (J. Rang & L. Angermann, "New
// Rosenbrock W-methods of order 3 for partial differential algebraic equations of index 1",
// BIT 45 (2005) 761–787, the method ROS34PW2). A W-method keeps its order for any matrix W
// in place of the Jacobian (HNW II, §IV.7, "W-methods"), so the step reuses its Jacobian:
// J is evaluated after a rejection, after kJacobianAge accepted steps and at a restart
// (unless handed one), and E = I/(γh) − J is refactored when J is new or h changes. A step
// at an unchanged h (a run held at h_max) then costs four right-hand sides and four
// products with E⁻¹: no Jacobian, no LU. (Keeping E across a change of h would also be a
// W-method, W = J + (1/h_E − 1/h)/γ · I, but the shift upsets the modes with h|λ| ≈ 1: on
// the closed loop it cost a rejection every four steps.)
// In the transformed variables u_i (HNW II, (7.4')), with the published tables A = (α_ij),
// Γ = (γ_ij), b and b̂ transformed at compile time,
//   E u_i = f(y₀ + Σ_{j<i} a_ij u_j) + Σ_{j<i} (c_ij / h) u_j,
//   a = A Γ⁻¹, c = diag(1/γ) − Γ⁻¹, y₁ = y₀ + Σ m_j u_j, m = bᵀ Γ⁻¹, m̂ = b̂ᵀ Γ⁻¹,
// and y₁ − ŷ₁ = Σ (m_j − m̂_j) u_j is the error estimate. The dense output is the cubic
// Hermite interpolant of y₀, y₁, f(y₀), f(y₁) (order 3, the method's own). The method is for
// autonomous systems: the ∂f/∂t that a non-autonomous Rosenbrock step needs is taken as zero.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "softpinch/runge_kutta_stepper.hpp"

namespace softpinch {

namespace ros34pw2 {

inline constexpr int kStages = 4;
using Table = std::array<std::array<double, kStages>, kStages>;
using Row = std::array<double, kStages>;

// The published coefficients (Rang & Angermann 2005, Table ROS34PW2).
inline constexpr double kGamma = 4.3586652150845900e-01;
inline constexpr Table kAlpha = {{{0, 0, 0, 0},
                                  {8.7173304301691801e-01, 0, 0, 0},
                                  {8.4457060015369423e-01, -1.1299064236484185e-01, 0, 0},
                                  {0, 0, 1, 0}}};
inline constexpr Table kGammaTable = {{{kGamma, 0, 0, 0},
                                       {-8.7173304301691801e-01, kGamma, 0, 0},
                                       {-9.0338057013044082e-01, 5.4180672388095326e-02, kGamma, 0},
                                       {2.4212380706095346e-01, -1.2232505839045147e+00, 5.4526025533510214e-01,
                                        kGamma}}};
inline constexpr Row kB = {2.4212380706095346e-01, -1.2232505839045147e+00, 1.5452602553351020e+00, kGamma};
inline constexpr Row kBHat = {3.7810903145819369e-01, -9.6042292212423178e-02, 0.5, 2.1793326075422950e-01};

// Γ⁻¹ of the lower triangular Γ, by forward substitution.
constexpr Table inverse_lower(const Table& g) {
  Table inv{};
  for (int j = 0; j < kStages; ++j) {
    inv[j][j] = 1.0 / g[j][j];
    for (int i = j + 1; i < kStages; ++i) {
      double s = 0;
      for (int k = j; k < i; ++k) s += g[i][k] * inv[k][j];
      inv[i][j] = -s / g[i][i];
    }
  }
  return inv;
}

constexpr Table times(const Table& a, const Table& b) {
  Table out{};
  for (int i = 0; i < kStages; ++i)
    for (int j = 0; j < kStages; ++j)
      for (int k = 0; k < kStages; ++k) out[i][j] += a[i][k] * b[k][j];
  return out;
}

constexpr Row row_times(const Row& r, const Table& b) {
  Row out{};
  for (int j = 0; j < kStages; ++j)
    for (int k = 0; k < kStages; ++k) out[j] += r[k] * b[k][j];
  return out;
}

inline constexpr Table kGammaInverse = inverse_lower(kGammaTable);
inline constexpr Table kA = times(kAlpha, kGammaInverse);  // a = A Γ⁻¹
inline constexpr Table kC = [] {                            // c = diag(1/γ) − Γ⁻¹
  Table c{};
  for (int i = 0; i < kStages; ++i)
    for (int j = 0; j < i; ++j) c[i][j] = -kGammaInverse[i][j];
  return c;
}();
inline constexpr Row kM = row_times(kB, kGammaInverse);
inline constexpr Row kMHat = row_times(kBHat, kGammaInverse);

}  // namespace ros34pw2

// JACOBIAN(t, y, J) writes ∂f/∂y at y into the N×N matrix J.
template <int N, class Rhs, class Jacobian, class Project>
class Ros34pw2 : public EmbeddedRungeKutta<Ros34pw2<N, Rhs, Jacobian, Project>, N, Rhs, Project> {
  using Base = EmbeddedRungeKutta<Ros34pw2<N, Rhs, Jacobian, Project>, N, Rhs, Project>;
  friend Base;
  using Base::advance, Base::ctl_, Base::eval, Base::h_, Base::project_, Base::start_at, Base::t_, Base::t_prev_,
      Base::y_, Base::y_prev_;

 public:
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;

  // A Jacobian is kept for at most this many accepted steps.
  static constexpr long kJacobianAge = 50;

  Ros34pw2(Rhs rhs, Jacobian jacobian, Project project, const StepControl& ctl)
      : Base(rhs, project, ctl), jacobian_(jacobian) {}

  void reset(double t0, const Vec& y0) { restart(t0, y0, 0); }

  // Starts again at (t0, y0) with the step h (0: h_initial, or else Hairer's starting step),
  // the counters kept: how method = "auto" hands a run over. A JACOBIAN given (any recent
  // one: the method's order does not depend on it) saves evaluating one at the start.
  void restart(double t0, const Vec& y0, double h, const Mat* jacobian = nullptr) {
    start_at(t0, y0);
    eval(t_, y_, f0_);
    h_ = h > 0 ? h : ctl_.h_initial > 0 ? ctl_.h_initial : initial_step();
    jacobian_valid_ = jacobian != nullptr;
    if (jacobian) jac_ = *jacobian;
    jacobian_at_step_start_ = false;
    jacobian_age_ = 0;
    factored_h_ = 0;
    inverse_ready_ = false;
    control_.restart();
    dense_valid_ = false;
  }

  // State at t in [t_prev, t] of the last accepted step: the cubic Hermite interpolant.
  Vec interpolate(double t) const {
    if (!dense_valid_ || t >= t_) return y_;
    const double h = t_ - t_prev_, s = (t - t_prev_) / h, s1 = 1.0 - s;
    return s1 * y_prev_ + s * y_ + (s * s1) * ((s1 * h) * f_prev_ - (s * h) * f0_ + (s - s1) * (y_ - y_prev_));
  }

  long jacobians() const { return jacobians_; }
  long decompositions() const { return decompositions_; }
  // The Jacobian the last step used (evaluated at its start or before) and that step's size.
  const Mat& last_jacobian() const { return jac_; }
  double last_step() const { return control_.last_accepted(); }

 private:
  void stages(double h) {
    if (!jacobian_valid_) {
      jacobian_(t_, y_, jac_);
      ++jacobians_;
      jacobian_valid_ = true;
      jacobian_at_step_start_ = true;
      jacobian_age_ = 0;
      factored_h_ = 0;
    }
    if (h != factored_h_) {
      factored_h_ = h;
      lu_.compute(Mat(Mat::Identity() / (ros34pw2::kGamma * h) - jac_));
      ++decompositions_;
      inverse_ready_ = false;
    } else if (!inverse_ready_) {
      // E used a second time: its inverse (1.4 µs once) makes each solve a product (0.03 µs
      // against the LU's 0.2), which a run held at h_max repays within two steps.
      inverse_ = lu_.inverse();
      inverse_ready_ = true;
    }
    using namespace ros34pw2;
    const double ih = 1.0 / h;
    solve(f0_, u_[0]);
    for (int i = 1; i < kStages; ++i) {
      arg_ = y_;
      corr_.setZero();
      for (int j = 0; j < i; ++j) {
        if (kA[i][j] != 0) arg_ += kA[i][j] * u_[j];
        corr_ += (kC[i][j] * ih) * u_[j];
      }
      eval(t_, arg_, f_);
      corr_ += f_;
      solve(corr_, u_[i]);
    }
    y_new_ = y_;
    err_vec_.setZero();
    for (int j = 0; j < kStages; ++j) {
      y_new_ += kM[j] * u_[j];
      err_vec_ += (kM[j] - kMHat[j]) * u_[j];
    }
  }

  // u = E⁻¹ r. The product with the inverse is not the LU's solve to the bit, but a W-method
  // takes any u = X r with X invertible as the step of W = I/(γh) − X⁻¹, so the order holds.
  void solve(const Vec& r, Vec& u) const {
    if (inverse_ready_) u.noalias() = inverse_ * r;
    else u = lu_.solve(r);
  }

  double error_norm(double /*h*/) const { return mixed_error_norm<N>(ctl_, err_vec_, y_, y_new_); }

  void accept(double h, double err, double t_new, bool after_rejection) {
    f_prev_ = f0_;
    advance(t_new, y_new_);
    project_(y_);
    eval(t_, y_, f0_);  // the next step's first stage, at the state the caller reads
    dense_valid_ = true;
    jacobian_at_step_start_ = false;
    if (++jacobian_age_ >= kJacobianAge) jacobian_valid_ = false;
    h_ = control_.after_accepted(h, err, after_rejection);
  }

  // A rejected step takes a new Jacobian at its start, unless it already had one.
  void reject(double h, double err) {
    h_ = control_.after_rejected(h, err, this->accepted_ == 0 && this->rejected_ == 0);
    if (!jacobian_at_step_start_) jacobian_valid_ = false;
  }

  // Hairer's starting step for the method's order.
  double initial_step() { return this->starting_step_of_order(3, f0_, y_new_, f_); }

  Jacobian jacobian_;
  Mat jac_;
  Eigen::PartialPivLU<Mat> lu_;
  Mat inverse_;
  bool inverse_ready_ = false;
  bool jacobian_valid_ = false, jacobian_at_step_start_ = false;
  long jacobian_age_ = 0;
  double factored_h_ = 0;
  long jacobians_ = 0, decompositions_ = 0;
  PredictiveStepControl control_{1.0 / 3.0};
  Vec f0_, f_, f_prev_, y_new_, arg_, corr_, err_vec_;
  Vec u_[ros34pw2::kStages];
  bool dense_valid_ = false;
};

}  // namespace softpinch
