// Explicit Runge–Kutta steppers on fixed-size states, each with a continuous extension
// (dense output) for sampling and event location:
//  - Dormand–Prince 5(4) with FSAL, PI step-size control on the mixed error norm
//      err = sqrt(mean_i (e_i / (atol + rtol max(|y_i|, |y_new_i|)))²)
//    and Hairer's fourth-order dense output (Hairer, Nørsett & Wanner, I, §II.6);
//  - classical RK4 with a fixed step and cubic Hermite dense output.
// After each accepted step the caller's `project` maps the state back onto its manifold
// (the quaternion onto the unit sphere).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>

namespace softpinch {

struct StepControl {
  double rtol = 1e-8;
  double atol = 1e-10;
  double h_initial = 0;   // 0: chosen from the problem (Hairer's heuristic)
  double h_max = 0.01;    // largest step [s]
  double h_min = 1e-14;   // the step-size underflow limit [s]
};

template <int N, class Rhs, class Project>
class DormandPrince5 {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  DormandPrince5(Rhs rhs, Project project, const StepControl& ctl) : rhs_(rhs), project_(project), ctl_(ctl) {}

  void reset(double t0, const Vec& y0) {
    t_ = t_prev_ = t0;
    y_ = y_prev_ = y0;
    eval(t_, y_, k_[0]);
    h_ = ctl_.h_initial > 0 ? ctl_.h_initial : initial_step();
    err_prev_ = 1e-4;
    dense_valid_ = false;
  }

  // One accepted step, no further than t_limit. False on step-size underflow.
  bool step(double t_limit) {
    for (;;) {
      double h = std::min(h_, ctl_.h_max);
      bool last = false;
      // Stretch a step that would end within 1 % of its length before t_limit, so the run
      // never ends a rounding error short of it.
      if (t_ + 1.01 * h >= t_limit) { h = t_limit - t_; last = true; }
      if (!(h >= ctl_.h_min)) return false;  // also catches NaN
      stages(h);
      const double err = error_norm(h);
      if (err <= 1.0) {
        build_dense(h);
        t_prev_ = t_;
        y_prev_ = y_;
        t_ = last ? t_limit : t_ + h;
        y_ = y_new_;
        project_(y_);
        k_[0] = k_[6];  // FSAL
        const double e = std::max(err, 1e-10);
        double fac = 0.9 * std::pow(e, -0.7 / 5.0) * std::pow(err_prev_, 0.4 / 5.0);
        fac = std::clamp(fac, 0.2, 5.0);
        err_prev_ = e;
        h_ = h * fac;
        ++accepted_;
        return true;
      }
      h_ = h * std::max(0.2, 0.9 * std::pow(err, -0.2));
      ++rejected_;
    }
  }

  // State at t in [t_prev, t] of the last accepted step.
  Vec interpolate(double t) const {
    if (!dense_valid_ || t >= t_) return y_;
    const double th = (t - t_prev_) / (t_ - t_prev_), th1 = 1.0 - th;
    return rcont_[0] + th * (rcont_[1] + th1 * (rcont_[2] + th * (rcont_[3] + th1 * rcont_[4])));
  }

  double t() const { return t_; }
  double t_prev() const { return t_prev_; }
  const Vec& y() const { return y_; }
  const Vec& y_prev() const { return y_prev_; }
  long accepted() const { return accepted_; }
  long rejected() const { return rejected_; }
  long evaluations() const { return evaluations_; }

 private:
  void eval(double t, const Vec& y, Vec& dy) { rhs_(t, y, dy); ++evaluations_; }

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

  // Hairer's starting step: balance the first and second derivative estimates.
  double initial_step() {
    auto scaled_norm = [&](const Vec& v) {
      double s = 0;
      for (int i = 0; i < N; ++i) {
        const double sc = ctl_.atol + ctl_.rtol * std::abs(y_[i]);
        if (sc > 0) s += (v[i] / sc) * (v[i] / sc);
      }
      return std::sqrt(s / N);
    };
    const double d0 = scaled_norm(y_), d1 = scaled_norm(k_[0]);
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    h0 = std::min(h0, ctl_.h_max);
    tmp_ = y_ + h0 * k_[0];
    eval(t_ + h0, tmp_, k_[1]);
    const double d2 = scaled_norm(Vec(k_[1] - k_[0])) / h0;
    const double h1 = std::max(d1, d2) <= 1e-15 ? std::max(1e-6, h0 * 1e-3)
                                                : std::pow(0.01 / std::max(d1, d2), 1.0 / 5.0);
    const double h = std::min({100 * h0, h1, ctl_.h_max});
    return std::isfinite(h) && h > 0 ? h : std::min(1e-6, ctl_.h_max);
  }

  Rhs rhs_;
  Project project_;
  StepControl ctl_;
  double t_ = 0, t_prev_ = 0, h_ = 0, err_prev_ = 1e-4;
  Vec y_, y_prev_, y_new_, tmp_;
  Vec k_[7];
  Vec rcont_[5];
  bool dense_valid_ = false;
  long accepted_ = 0, rejected_ = 0, evaluations_ = 0;
};

template <int N, class Rhs, class Project>
class RungeKutta4 {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  RungeKutta4(Rhs rhs, Project project, double dt) : rhs_(rhs), project_(project), dt_(dt) {}

  void reset(double t0, const Vec& y0) {
    t_ = t_prev_ = t0;
    y_ = y_prev_ = y0;
    eval(t_, y_, f_);
    f_prev_ = f_;
  }

  bool step(double t_limit) {
    double h = dt_;
    bool last = false;
    if (t_ + h * (1 + 1e-9) >= t_limit) { h = t_limit - t_; last = true; }  // no sliver of a last step
    if (h <= 0) return false;
    eval(t_ + 0.5 * h, tmp_ = y_ + 0.5 * h * f_, k2_);
    eval(t_ + 0.5 * h, tmp_ = y_ + 0.5 * h * k2_, k3_);
    eval(t_ + h, tmp_ = y_ + h * k3_, k4_);
    y_prev_ = y_;
    f_prev_ = f_;
    t_prev_ = t_;
    y_ = y_ + (h / 6.0) * (f_ + 2.0 * k2_ + 2.0 * k3_ + k4_);
    t_ = last ? t_limit : t_ + h;
    project_(y_);
    eval(t_, y_, f_);
    ++accepted_;
    return true;
  }

  // Cubic Hermite between the last two steps.
  Vec interpolate(double t) const {
    const double h = t_ - t_prev_;
    if (h <= 0 || t >= t_) return y_;
    const double s = (t - t_prev_) / h;
    const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
    const double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
    return h00 * y_prev_ + h10 * h * f_prev_ + h01 * y_ + h11 * h * f_;
  }

  double t() const { return t_; }
  double t_prev() const { return t_prev_; }
  const Vec& y() const { return y_; }
  const Vec& y_prev() const { return y_prev_; }
  long accepted() const { return accepted_; }
  long rejected() const { return 0; }
  long evaluations() const { return evaluations_; }

 private:
  void eval(double t, const Vec& y, Vec& dy) { rhs_(t, y, dy); ++evaluations_; }

  Rhs rhs_;
  Project project_;
  double dt_;
  double t_ = 0, t_prev_ = 0;
  Vec y_, y_prev_, f_, f_prev_, k2_, k3_, k4_, tmp_;
  long accepted_ = 0, evaluations_ = 0;
};

}  // namespace softpinch
