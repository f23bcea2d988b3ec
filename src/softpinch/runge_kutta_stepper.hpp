// What every Runge–Kutta stepper of the core shares (integrator.hpp lists them): the state
// and its previous value, the right-hand side and the projection, the counters, and for the
// embedded pairs the adaptive step loop. Each method keeps its tableau, its error estimate,
// its step-size rule and its dense output (dopri5.hpp, dop853.hpp, rk4.hpp).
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

// Hairer's starting step for a pair of order ORDER (HNW I, §II.4; dop853's HINIT): balance
// the first and second derivative estimates at (T, Y), F0 = f(T, Y). TMP and F1 are scratch;
// EVAL(t, y, f) evaluates the right-hand side.
template <int N, class Eval>
double starting_step(const StepControl& ctl, int order, double t, const Eigen::Matrix<double, N, 1>& y,
                     const Eigen::Matrix<double, N, 1>& f0, Eigen::Matrix<double, N, 1>& tmp,
                     Eigen::Matrix<double, N, 1>& f1, Eval&& eval) {
  auto scaled_norm = [&](const Eigen::Matrix<double, N, 1>& v) {
    double s = 0;
    for (int i = 0; i < N; ++i) {
      const double sc = ctl.atol + ctl.rtol * std::abs(y[i]);
      if (sc > 0) s += (v[i] / sc) * (v[i] / sc);
    }
    return std::sqrt(s / N);
  };
  const double d0 = scaled_norm(y), d1 = scaled_norm(f0);
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  h0 = std::min(h0, ctl.h_max);
  tmp = y + h0 * f0;
  eval(t + h0, tmp, f1);
  const double d2 = scaled_norm(Eigen::Matrix<double, N, 1>(f1 - f0)) / h0;
  const double h1 = std::max(d1, d2) <= 1e-15 ? std::max(1e-6, h0 * 1e-3)
                                              : std::pow(0.01 / std::max(d1, d2), 1.0 / order);
  const double h = std::min({100 * h0, h1, ctl.h_max});
  return std::isfinite(h) && h > 0 ? h : std::min(1e-6, ctl.h_max);
}

// The mixed error norm sqrt(mean_i (e_i / (atol + rtol max(|y0_i|, |y1_i|)))²) of an error
// estimate E over the step from Y0 to Y1; the largest double where it is not finite, or
// where a component with no tolerance at all (atol = rtol = 0 there) has an error.
template <int N>
double mixed_error_norm(const StepControl& ctl, const Eigen::Matrix<double, N, 1>& e,
                        const Eigen::Matrix<double, N, 1>& y0, const Eigen::Matrix<double, N, 1>& y1) {
  double sum = 0;
  for (int i = 0; i < N; ++i) {
    const double sc = ctl.atol + ctl.rtol * std::max(std::abs(y0[i]), std::abs(y1[i]));
    if (sc > 0) sum += (e[i] / sc) * (e[i] / sc);
    else if (e[i] != 0) return std::numeric_limits<double>::max();
  }
  const double err = std::sqrt(sum / N);
  return std::isfinite(err) ? err : std::numeric_limits<double>::max();
}

// The step-size control of the Rosenbrock methods (rodas4.hpp, ros34pw2.hpp), as Hairer's
// rodas.f: h_new = h / fac with fac = err^(1/q) / 0.9 within [1/6, 5], q the order of the
// error estimate's leading term (EXPONENT = 1/q), and after the first accepted step the
// larger fac of Gustafsson's predictive controller (HNW II, §IV.8, (8.21)).
class PredictiveStepControl {
 public:
  explicit PredictiveStepControl(double exponent) : exponent_(exponent) {}

  void restart() {
    h_accepted_ = 0;
    err_accepted_ = 1e-2;
  }
  // The step after an accepted step H of error ERR (≤ 1).
  double after_accepted(double h, double err, bool after_rejection) {
    double fac = shrink_factor(err);
    if (h_accepted_ > 0) {
      const double e = std::max(err, 1e-10);
      const double gus =
          std::clamp(h_accepted_ / h * std::pow(e * e / err_accepted_, exponent_) / kSafety, 1.0 / 6.0, 5.0);
      fac = std::max(fac, gus);
    }
    h_accepted_ = h;
    err_accepted_ = std::max(1e-2, err);
    const double h_new = h / fac;
    return after_rejection ? std::min(h_new, h) : h_new;
  }
  // The retry after a rejected step H of error ERR; the run's first step, which was only a
  // guess, is shrunk tenfold (rodas.f).
  double after_rejected(double h, double err, bool first) const { return first ? 0.1 * h : h / shrink_factor(err); }
  double last_accepted() const { return h_accepted_; }

 private:
  static constexpr double kSafety = 0.9;
  double shrink_factor(double err) const { return std::clamp(std::pow(err, exponent_) / kSafety, 1.0 / 6.0, 5.0); }

  double exponent_;
  double h_accepted_ = 0, err_accepted_ = 1e-2;
};

// The state of a one-step method on y' = f(t, y), y ∈ R^N: RHS(t, y, dy) evaluates f,
// PROJECT(y) maps an accepted state back onto its manifold.
template <int N, class Rhs, class Project>
class RungeKuttaStepper {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  double t() const { return t_; }
  double t_prev() const { return t_prev_; }
  const Vec& y() const { return y_; }
  const Vec& y_prev() const { return y_prev_; }
  long accepted() const { return accepted_; }
  long rejected() const { return rejected_; }
  long evaluations() const { return evaluations_; }

 protected:
  RungeKuttaStepper(Rhs rhs, Project project) : rhs_(rhs), project_(project) {}

  void eval(double t, const Vec& y, Vec& dy) {
    rhs_(t, y, dy);
    ++evaluations_;
  }
  void start_at(double t0, const Vec& y0) {
    t_ = t_prev_ = t0;
    y_ = y_prev_ = y0;
  }
  // The step from (t, y) to (T_NEW, Y_NEW) is taken: the old state becomes the previous one.
  // The caller projects y() afterwards, when what it still needs from Y_NEW is done.
  void advance(double t_new, const Vec& y_new) {
    t_prev_ = t_;
    y_prev_ = y_;
    t_ = t_new;
    y_ = y_new;
  }

  Rhs rhs_;
  Project project_;
  double t_ = 0, t_prev_ = 0;
  Vec y_, y_prev_;
  long accepted_ = 0, rejected_ = 0, evaluations_ = 0;
};

// The step loop of an embedded pair DERIVED, which provides
//   stages(h)                                 the stages and y_new_ from (t, y),
//   error_norm(h)                             the scaled error of that trial step,
//   accept(h, err, t_new, after_rejection)    take it: advance, project, next h_,
//   reject(h, err)                            a smaller h_ for the retry.
template <class Derived, int N, class Rhs, class Project>
class EmbeddedRungeKutta : public RungeKuttaStepper<N, Rhs, Project> {
  using Base = RungeKuttaStepper<N, Rhs, Project>;

 public:
  using typename Base::Vec;

  double next_step() const { return h_; }  // the step the controller proposes next

  // One accepted step, no further than t_limit. False on step-size underflow.
  bool step(double t_limit) {
    Derived& d = static_cast<Derived&>(*this);
    bool after_rejection = false;
    for (;;) {
      double h = std::min(h_, ctl_.h_max);
      bool last = false;
      // Stretch a step that would end within 1 % of its length before t_limit, so the run
      // never ends a rounding error short of it.
      if (this->t_ + 1.01 * h >= t_limit) {
        h = t_limit - this->t_;
        last = true;
      }
      if (!(h >= ctl_.h_min)) return false;  // also catches NaN
      d.stages(h);
      const double err = d.error_norm(h);
      if (err <= 1.0) {
        d.accept(h, err, last ? t_limit : this->t_ + h, after_rejection);
        ++this->accepted_;
        return true;
      }
      d.reject(h, err);
      after_rejection = true;
      ++this->rejected_;
    }
  }

 protected:
  EmbeddedRungeKutta(Rhs rhs, Project project, const StepControl& ctl) : Base(rhs, project), ctl_(ctl) {}

  // Hairer's starting step (starting_step) for a pair of order ORDER at the current state,
  // F0 = f(t, y) there; TMP and F1 are scratch.
  double starting_step_of_order(int order, const Vec& f0, Vec& tmp, Vec& f1) {
    return starting_step<N>(ctl_, order, this->t_, this->y_, f0, tmp, f1,
                            [this](double t, const Vec& y, Vec& f) { this->eval(t, y, f); });
  }

  StepControl ctl_;
  double h_ = 0;
};

}  // namespace softpinch
