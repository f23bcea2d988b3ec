// Classical fourth-order Runge–Kutta with a fixed step and cubic Hermite dense output.
#pragma once

#include "softpinch/runge_kutta_stepper.hpp"

namespace softpinch {

template <int N, class Rhs, class Project>
class RungeKutta4 : public RungeKuttaStepper<N, Rhs, Project> {
  using Base = RungeKuttaStepper<N, Rhs, Project>;
  using Base::advance, Base::eval, Base::project_, Base::start_at, Base::t_, Base::t_prev_, Base::y_, Base::y_prev_;

 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  RungeKutta4(Rhs rhs, Project project, double dt) : Base(rhs, project), dt_(dt) {}

  void reset(double t0, const Vec& y0) {
    start_at(t0, y0);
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
    f_prev_ = f_;
    advance(last ? t_limit : t_ + h, y_ + (h / 6.0) * (f_ + 2.0 * k2_ + 2.0 * k3_ + k4_));
    project_(y_);
    eval(t_, y_, f_);
    ++this->accepted_;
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

 private:
  double dt_;
  Vec f_, f_prev_, k2_, k3_, k4_, tmp_;
};

}  // namespace softpinch
