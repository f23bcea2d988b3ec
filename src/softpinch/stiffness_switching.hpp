// method = "auto": each part of a run with the method that is cheapest there.
//  - dopri5 while the run is not stiff;
//  - RODAS4 while it is stiff and accuracy sets the step: four orders with the exact
//    Jacobian, each step about ten dopri5 steps' cost (kStiffStepCost: 11.0 µs against
//    1.35 µs on the closed loop, the Jacobian most of it);
//  - ROS34PW2 while the step is held at h_max rather than by accuracy or stability (the slow
//    motion after a transient): a W-method, so it keeps one Jacobian over many steps and, at
//    an unchanged step, its factorisation too; such a step costs about one dopri5 step.
// The choice weighs step sizes, not stiffness alone. After each accepted step:
//  - dopri5 → RODAS4 when dopri5's own stiffness test fires (its steps are held by its
//    stability boundary, dopri5.hpp) and h_max allows kStiffStepCost times its step;
//    dopri5 → ROS34PW2 when the test fires and h_max allows only kCappedGain times it;
//  - RODAS4 → ROS34PW2 when RODAS4 has proposed at least kCappedRoom × h_max for
//    kCappedSteps accepted steps in a row (taking over RODAS4's last Jacobian);
//  - RODAS4 → dopri5 when, at a check every kCheckEvery accepted RODAS4 steps after at least
//    kDwellSteps of them, dopri5's stable step 3.25/ρ(J) (ρ the spectral radius of the exact
//    Jacobian of the step) would be more than 1/(kStiffStepCost/2) of RODAS4's;
//  - ROS34PW2 → RODAS4, or → dopri5 by the same stable-step rule, when ROS34PW2 proposes a
//    step below h_max (accuracy sets the step again).
// The gaps between the thresholds keep the choice from chattering. A switch restarts the new
// method at the state reached with the step the old one proposed, and takes effect at the
// next step(), so the dense output of the step just taken stays that of the method that took
// it. Deterministic: it depends only on the states, never on timing.
#pragma once

#include <array>
#include <cmath>

#include "softpinch/dopri5.hpp"
#include "softpinch/rodas4.hpp"
#include "softpinch/ros34pw2.hpp"
#include "softpinch/stable_step.hpp"

namespace softpinch {

// The methods method = "auto" runs, in the order summary.json names them.
enum class AutoMethod { dopri5, rodas4, ros34pw2 };

// A switch between the methods: at time t, to the method TO.
struct MethodSwitch {
  double t = 0;
  AutoMethod to = AutoMethod::rodas4;
};
inline constexpr int kRecordedSwitches = 16;  // the first switches of a run, kept with their times

template <int N, class Rhs, class Jacobian, class Project>
class StiffnessSwitching {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  StiffnessSwitching(Rhs rhs, Jacobian jacobian, Project project, const StepControl& ctl)
      : explicit_(rhs, project, ctl), stiff_(rhs, jacobian, project, ctl), capped_(rhs, jacobian, project, ctl),
        h_max_(ctl.h_max) {}

  void reset(double t0, const Vec& y0) {
    explicit_.reset(t0, y0);
    active_ = pending_ = AutoMethod::dopri5;
    switches_ = 0;
    stiff_since_ = 0;
    roomy_steps_ = 0;
  }

  bool step(double t_limit) {
    if (pending_ != active_) switch_method();
    const bool ok = on_active([t_limit](auto& s) { return s.step(t_limit); });
    if (ok) pending_ = next_method();
    return ok;
  }

  Vec interpolate(double t) const { return on_active([t](const auto& s) { return Vec(s.interpolate(t)); }); }
  double t() const { return on_active([](const auto& s) { return s.t(); }); }
  double t_prev() const { return on_active([](const auto& s) { return s.t_prev(); }); }
  const Vec& y() const { return on_active([](const auto& s) -> const Vec& { return s.y(); }); }
  const Vec& y_prev() const { return on_active([](const auto& s) -> const Vec& { return s.y_prev(); }); }
  // Over the run: the methods' counters, which their restarts keep.
  long accepted() const { return explicit_.accepted() + stiff_.accepted() + capped_.accepted(); }
  long rejected() const { return explicit_.rejected() + stiff_.rejected() + capped_.rejected(); }
  long evaluations() const { return explicit_.evaluations() + stiff_.evaluations() + capped_.evaluations(); }
  long stiff_steps() const { return stiff_.accepted(); }
  long ros34pw2_steps() const { return capped_.accepted(); }

  AutoMethod active() const { return active_; }
  bool stiff_active() const { return active_ != AutoMethod::dopri5; }
  int switches() const { return switches_; }
  // The first min(switches(), kRecordedSwitches) switches.
  const std::array<MethodSwitch, kRecordedSwitches>& recorded_switches() const { return recorded_; }

 private:
  static constexpr long kDwellSteps = 100, kCheckEvery = 20, kCappedSteps = 5;
  static constexpr double kStiffStepCost = 10;  // a RODAS4 step's cost in dopri5 steps
  static constexpr double kCappedGain = 1.25;   // h_max over dopri5's step worth a ROS34PW2 run
  static constexpr double kCappedRoom = 1.5;    // RODAS4's proposal over h_max that hands over

  // F applied to the method that takes the steps now.
  template <class F>
  decltype(auto) on_active(F&& f) {
    return active_ == AutoMethod::dopri5 ? f(explicit_) : active_ == AutoMethod::rodas4 ? f(stiff_) : f(capped_);
  }
  template <class F>
  decltype(auto) on_active(F&& f) const {
    return active_ == AutoMethod::dopri5 ? f(explicit_) : active_ == AutoMethod::rodas4 ? f(stiff_) : f(capped_);
  }

  // Where the step just accepted leaves the choice.
  AutoMethod next_method() {
    switch (active_) {
      case AutoMethod::dopri5: {
        if (!explicit_.stiffness_detected()) return active_;
        const double h = explicit_.t() - explicit_.t_prev();
        return h_max_ >= kStiffStepCost * h ? AutoMethod::rodas4
               : h_max_ >= kCappedGain * h  ? AutoMethod::ros34pw2
                                            : active_;
      }
      case AutoMethod::rodas4: {
        roomy_steps_ = stiff_.next_step() >= kCappedRoom * h_max_ ? roomy_steps_ + 1 : 0;
        if (roomy_steps_ >= kCappedSteps) return AutoMethod::ros34pw2;
        const long n = stiff_.accepted() - stiff_since_;
        if (n >= kDwellSteps && n % kCheckEvery == 0 && explicit_would_do(stiff_.last_jacobian(), stiff_.last_step()))
          return AutoMethod::dopri5;
        return active_;
      }
      case AutoMethod::ros34pw2: {
        const double h = capped_.next_step();
        if (h >= h_max_) return active_;
        return explicit_would_do(capped_.last_jacobian(), h) ? AutoMethod::dopri5 : AutoMethod::rodas4;
      }
    }
    return active_;
  }

  // Whether dopri5's stable step on J, less the factor of two, would be within the cost of
  // an implicit step of size H.
  static bool explicit_would_do(const typename Rodas4<N, Rhs, Jacobian, Project>::Mat& J, double h) {
    return 0.5 * kStiffStepCost * kDopri5StabilityBoundary / spectral_radius(J) > h;
  }

  // The new method starts where the old one is, with the step the old one proposed.
  void switch_method() {
    const double t = this->t();
    const double h = on_active([](const auto& s) { return s.next_step(); });
    const Vec y = this->y();
    if (switches_ < kRecordedSwitches) recorded_[static_cast<size_t>(switches_)] = {t, pending_};
    ++switches_;
    const AutoMethod from = active_;
    active_ = pending_;
    roomy_steps_ = 0;
    switch (active_) {
      case AutoMethod::dopri5: explicit_.restart(t, y, h); break;
      case AutoMethod::rodas4:
        stiff_.restart(t, y, h);
        stiff_since_ = stiff_.accepted();
        break;
      case AutoMethod::ros34pw2:
        capped_.restart(t, y, h, from == AutoMethod::rodas4 ? &stiff_.last_jacobian() : nullptr);
        break;
    }
  }

  DormandPrince5<N, Rhs, Project> explicit_;
  Rodas4<N, Rhs, Jacobian, Project> stiff_;
  Ros34pw2<N, Rhs, Jacobian, Project> capped_;
  double h_max_;
  AutoMethod active_ = AutoMethod::dopri5, pending_ = AutoMethod::dopri5;
  int switches_ = 0;
  long stiff_since_ = 0, roomy_steps_ = 0;
  std::array<MethodSwitch, kRecordedSwitches> recorded_{};
};

}  // namespace softpinch
