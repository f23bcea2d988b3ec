// Dormand–Prince 5(4) with FSAL, PI step-size control on the mixed error norm
//   err = sqrt(mean_i (e_i / (atol + rtol max(|y_i|, |y_new_i|)))²)
// and Hairer's fourth-order dense output (Hairer, Nørsett & Wanner, I, §II.4–II.6).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "softpinch/runge_kutta_stepper.hpp"

namespace softpinch {

template <int N, class Rhs, class Project>
class DormandPrince5 : public EmbeddedRungeKutta<DormandPrince5<N, Rhs, Project>, N, Rhs, Project> {
  using Base = EmbeddedRungeKutta<DormandPrince5<N, Rhs, Project>, N, Rhs, Project>;
  friend Base;
  using Base::advance, Base::ctl_, Base::eval, Base::h_, Base::project_, Base::start_at, Base::t_, Base::t_prev_,
      Base::y_;

 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  DormandPrince5(Rhs rhs, Project project, const StepControl& ctl) : Base(rhs, project, ctl) {}

  void reset(double t0, const Vec& y0) { restart(t0, y0, 0); }

  // Starts again at (t0, y0) with the step h (0: h_initial, or else Hairer's starting step),
  // the counters kept: how method = "auto" hands a run over.
  void restart(double t0, const Vec& y0, double h) {
    start_at(t0, y0);
    eval(t_, y_, k_[0]);
    h_ = h > 0 ? h : ctl_.h_initial > 0 ? ctl_.h_initial : initial_step();
    err_prev_ = 1e-4;
    dense_valid_ = false;
    stiff_steps_ = non_stiff_steps_ = 0;
  }

  // Hairer's stiffness test (dopri5.f; HNW II, §IV.2): h ρ, ρ = |f(y₁) − f(Y₆)| / |y₁ − Y₆|
  // estimating the dominant eigenvalue, beyond 3.25 (the method's stability boundary) at 15
  // accepted steps with no run of 6 steps below it between them. It only reads the stages,
  // so the steps are the same whether anyone asks.
  bool stiffness_detected() const { return stiff_steps_ >= kStiffSteps; }

  // State at t in [t_prev, t] of the last accepted step.
  Vec interpolate(double t) const {
    if (!dense_valid_ || t >= t_) return y_;
    const double th = (t - t_prev_) / (t_ - t_prev_), th1 = 1.0 - th;
    return rcont_[0] + th * (rcont_[1] + th1 * (rcont_[2] + th * (rcont_[3] + th1 * rcont_[4])));
  }

 private:
  void stages(double h) {
    constexpr double a21 = 1.0 / 5.0;
    constexpr double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
    constexpr double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
    constexpr double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0, a53 = 64448.0 / 6561.0, a54 = -212.0 / 729.0;
    constexpr double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0, a64 = 49.0 / 176.0,
                     a65 = -5103.0 / 18656.0;
    constexpr double b1 = 35.0 / 384.0, b3 = 500.0 / 1113.0, b4 = 125.0 / 192.0, b5 = -2187.0 / 6784.0,
                     b6 = 11.0 / 84.0;
    const double t = t_;
    Vec& k1 = k_[0];
    tmp_ = y_ + h * a21 * k1;
    eval(t + h / 5.0, tmp_, k_[1]);
    tmp_ = y_ + h * (a31 * k1 + a32 * k_[1]);
    eval(t + 0.3 * h, tmp_, k_[2]);
    tmp_ = y_ + h * (a41 * k1 + a42 * k_[1] + a43 * k_[2]);
    eval(t + 0.8 * h, tmp_, k_[3]);
    tmp_ = y_ + h * (a51 * k1 + a52 * k_[1] + a53 * k_[2] + a54 * k_[3]);
    eval(t + h * 8.0 / 9.0, tmp_, k_[4]);
    tmp_ = y_ + h * (a61 * k1 + a62 * k_[1] + a63 * k_[2] + a64 * k_[3] + a65 * k_[4]);
    eval(t + h, tmp_, k_[5]);
    y_new_ = y_ + h * (b1 * k1 + b3 * k_[2] + b4 * k_[3] + b5 * k_[4] + b6 * k_[5]);
    eval(t + h, y_new_, k_[6]);
  }

  double error_norm(double h) const {
    constexpr double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0, e5 = -17253.0 / 339200.0,
                     e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
    double sum = 0;
    for (int i = 0; i < N; ++i) {
      const double e = h * (e1 * k_[0][i] + e3 * k_[2][i] + e4 * k_[3][i] + e5 * k_[4][i] + e6 * k_[5][i] +
                            e7 * k_[6][i]);
      const double sc = ctl_.atol + ctl_.rtol * std::max(std::abs(y_[i]), std::abs(y_new_[i]));
      if (sc > 0) sum += (e / sc) * (e / sc);
      else if (e != 0) return std::numeric_limits<double>::max();  // no tolerance at all here
    }
    const double err = std::sqrt(sum / N);
    return std::isfinite(err) ? err : std::numeric_limits<double>::max();
  }

  // Dense output of the step about to be taken, FSAL, and the PI control of the next step.
  void accept(double h, double err, double t_new, bool /*after_rejection*/) {
    test_stiffness(h);
    build_dense(h);
    advance(t_new, y_new_);
    project_(y_);
    k_[0] = k_[6];  // FSAL
    const double e = std::max(err, 1e-10);
    double fac = 0.9 * std::pow(e, -0.7 / 5.0) * std::pow(err_prev_, 0.4 / 5.0);
    fac = std::clamp(fac, 0.2, 5.0);
    err_prev_ = e;
    h_ = h * fac;
  }

  void reject(double h, double err) { h_ = h * std::max(0.2, 0.9 * std::pow(err, -0.2)); }

  void build_dense(double h) {
    constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                     d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                     d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;
    rcont_[0] = y_;
    rcont_[1] = y_new_ - y_;
    rcont_[2] = h * k_[0] - rcont_[1];
    rcont_[3] = rcont_[1] - h * k_[6] - rcont_[2];
    rcont_[4] = h * (d1 * k_[0] + d3 * k_[2] + d4 * k_[3] + d5 * k_[4] + d6 * k_[5] + d7 * k_[6]);
    dense_valid_ = true;
  }

  // tmp_ holds the last stage's argument Y₆, k_[5] = f(Y₆), k_[6] = f(y₁).
  void test_stiffness(double h) {
    const double num = (k_[6] - k_[5]).squaredNorm(), den = (y_new_ - tmp_).squaredNorm();
    if (!(den > 0)) return;
    if (h * std::sqrt(num / den) > 3.25) {
      non_stiff_steps_ = 0;
      ++stiff_steps_;
    } else if (++non_stiff_steps_ == 6) {
      stiff_steps_ = 0;
    }
  }

  // Hairer's starting step for the method's order.
  double initial_step() { return this->starting_step_of_order(5, k_[0], tmp_, k_[1]); }

  double err_prev_ = 1e-4;
  Vec y_new_, tmp_;
  Vec k_[7];
  Vec rcont_[5];
  bool dense_valid_ = false;
  static constexpr int kStiffSteps = 15;
  int stiff_steps_ = 0, non_stiff_steps_ = 0;
};

}  // namespace softpinch
