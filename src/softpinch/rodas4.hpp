// RODAS4: Hairer and Wanner's stiffly accurate, L-stable Rosenbrock method of order 4 with
// an embedded method of order 3 and a continuous extension of order 3 (Hairer & Wanner,
// Solving ODEs II, 2nd ed., §IV.7, the coefficients of their code rodas.f, METH = 1). For an
// autonomous y' = f(y) with Jacobian J = f'(y₀), one step of size h solves, with
// E = I/(γh) − J factored once,
//   E u_i = f(y₀ + Σ_{j<i} a_ij u_j) + Σ_{j<i} (c_ij / h) u_j,   i = 1..6,
//   y₁ = y₀ + Σ_j m_j u_j = (y₀ + Σ_{j≤5} a_6j u_j) + u₆,
// and u₆ (the difference from the embedded solution) is the error estimate. The method is
// exact for the stiff limit (L-stable, stiffly accurate), so a spin viscosity of any size
// costs no more steps than the slow motion needs. Its order needs the exact Jacobian: J is
// evaluated once per step start (kept across rejections, where only h changes) and E
// refactored when h changes. Step sizes follow rodas.f: the error's fourth root with
// Gustafsson's predictive controller. The method is for autonomous systems: the time
// derivative ∂f/∂t that a non-autonomous Rosenbrock step needs is taken as zero.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>

#include "softpinch/runge_kutta_stepper.hpp"

namespace softpinch {

// JACOBIAN(t, y, J) writes ∂f/∂y at y into the N×N matrix J.
template <int N, class Rhs, class Jacobian, class Project>
class Rodas4 : public EmbeddedRungeKutta<Rodas4<N, Rhs, Jacobian, Project>, N, Rhs, Project> {
  using Base = EmbeddedRungeKutta<Rodas4<N, Rhs, Jacobian, Project>, N, Rhs, Project>;
  friend Base;
  using Base::advance, Base::ctl_, Base::eval, Base::h_, Base::project_, Base::start_at, Base::t_, Base::t_prev_,
      Base::y_;

 public:
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;

  Rodas4(Rhs rhs, Jacobian jacobian, Project project, const StepControl& ctl)
      : Base(rhs, project, ctl), jacobian_(jacobian) {}

  void reset(double t0, const Vec& y0) { restart(t0, y0, 0); }

  // Starts again at (t0, y0) with the step h (0: h_initial, or else Hairer's starting step),
  // the counters kept: how method = "auto" hands a run over.
  void restart(double t0, const Vec& y0, double h) {
    start_at(t0, y0);
    eval(t_, y_, f0_);
    h_ = h > 0 ? h : ctl_.h_initial > 0 ? ctl_.h_initial : initial_step();
    jacobian_current_ = false;
    factored_h_ = 0;
    control_.restart();
    dense_valid_ = false;
  }

  // State at t in [t_prev, t] of the last accepted step (order 3).
  Vec interpolate(double t) const {
    if (!dense_valid_ || t >= t_) return y_;
    const double s = (t - t_prev_) / (t_ - t_prev_);
    return (1.0 - s) * rcont_[0] + s * (rcont_[1] + (1.0 - s) * (rcont_[2] + s * rcont_[3]));
  }

  long jacobians() const { return jacobians_; }
  // The Jacobian of the last step taken (at its start) and that step's size.
  const Mat& last_jacobian() const { return jac_; }
  double last_step() const { return control_.last_accepted(); }
  long decompositions() const { return decompositions_; }

 private:
  // Coefficients of rodas.f (METH = 1), in its transformed variables u_i.
  static constexpr double kGamma = 0.25;
  static constexpr double a21 = 1.544, a31 = 0.9466785280815826, a32 = 0.2557011698983284,
                          a41 = 3.314825187068521, a42 = 2.896124015972201, a43 = 0.9986419139977817,
                          a51 = 1.221224509226641, a52 = 6.019134481288629, a53 = 12.53708332932087,
                          a54 = -0.6878860361058950;
  static constexpr double c21 = -5.6688, c31 = -2.430093356833875, c32 = -0.2063599157091915,
                          c41 = -0.1073529058151375, c42 = -9.594562251023355, c43 = -20.47028614809616,
                          c51 = 7.496443313967647, c52 = -10.24680431464352, c53 = -33.99990352819905,
                          c54 = 11.70890893206160, c61 = 8.083246795921522, c62 = -7.981132988064893,
                          c63 = -31.52159432874371, c64 = 16.31930543123136, c65 = -6.058818238834054;
  static constexpr double d21 = 10.12623508344586, d22 = -7.487995877610167, d23 = -34.80091861555747,
                          d24 = -7.992771707568823, d25 = 1.025137723295662, d31 = -0.6762803392801253,
                          d32 = 6.087714651680015, d33 = 16.43084320892478, d34 = 24.76722511418386,
                          d35 = -6.594389125716872;

  void stages(double h) {
    if (!jacobian_current_) {
      jacobian_(t_, y_, jac_);
      ++jacobians_;
      jacobian_current_ = true;
      factored_h_ = 0;
    }
    if (h != factored_h_) {
      lu_.compute(Mat(Mat::Identity() / (kGamma * h) - jac_));
      ++decompositions_;
      factored_h_ = h;
    }
    const double t = t_, ih = 1.0 / h;
    u_[0] = lu_.solve(f0_);
    stage(t, Vec(y_ + a21 * u_[0]), Vec(ih * (c21 * u_[0])), u_[1]);
    stage(t, Vec(y_ + a31 * u_[0] + a32 * u_[1]), Vec(ih * (c31 * u_[0] + c32 * u_[1])), u_[2]);
    stage(t, Vec(y_ + a41 * u_[0] + a42 * u_[1] + a43 * u_[2]),
          Vec(ih * (c41 * u_[0] + c42 * u_[1] + c43 * u_[2])), u_[3]);
    stage(t, Vec(y_ + a51 * u_[0] + a52 * u_[1] + a53 * u_[2] + a54 * u_[3]),
          Vec(ih * (c51 * u_[0] + c52 * u_[1] + c53 * u_[2] + c54 * u_[3])), u_[4]);
    // Stage 6 starts from the embedded solution y₀ + Σ_{j≤5} a_6j u_j (a_6j = m_j).
    y_embedded_ = y_ + a51 * u_[0] + a52 * u_[1] + a53 * u_[2] + a54 * u_[3] + u_[4];
    stage(t, y_embedded_, Vec(ih * (c61 * u_[0] + c62 * u_[1] + c63 * u_[2] + c64 * u_[3] + c65 * u_[4])), u_[5]);
    y_new_ = y_embedded_ + u_[5];
  }

  // u = E⁻¹ (f(t, y) + correction).
  void stage(double t, const Vec& y, const Vec& correction, Vec& u) {
    eval(t, y, f_);
    u = lu_.solve(Vec(f_ + correction));
  }

  double error_norm(double /*h*/) const { return mixed_error_norm<N>(ctl_, u_[5], y_, y_new_); }

  void accept(double h, double err, double t_new, bool after_rejection) {
    rcont_[0] = y_;
    rcont_[1] = y_new_;
    rcont_[2] = d21 * u_[0] + d22 * u_[1] + d23 * u_[2] + d24 * u_[3] + d25 * u_[4];
    rcont_[3] = d31 * u_[0] + d32 * u_[1] + d33 * u_[2] + d34 * u_[3] + d35 * u_[4];
    dense_valid_ = true;
    advance(t_new, y_new_);
    project_(y_);
    eval(t_, y_, f0_);  // the next step's first stage, at the state the caller reads
    jacobian_current_ = false;
    h_ = control_.after_accepted(h, err, after_rejection);
  }

  void reject(double h, double err) {
    // A first step that fails is shrunk tenfold (rodas.f): its size was only a guess.
    h_ = control_.after_rejected(h, err, this->accepted_ == 0 && this->rejected_ == 0);
  }

  // Hairer's starting step for the method's order.
  double initial_step() { return this->starting_step_of_order(4, f0_, y_new_, f_); }

  Jacobian jacobian_;
  Mat jac_;
  Eigen::PartialPivLU<Mat> lu_;
  bool jacobian_current_ = false;
  double factored_h_ = 0;
  long jacobians_ = 0, decompositions_ = 0;
  PredictiveStepControl control_{0.25};
  Vec f0_, f_, y_new_, y_embedded_;
  Vec u_[6];
  Vec rcont_[4];
  bool dense_valid_ = false;
};

}  // namespace softpinch
