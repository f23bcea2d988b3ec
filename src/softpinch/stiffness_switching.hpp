// method = "auto": Dormand–Prince 5(4) while the problem is not stiff, RODAS4 while it is.
//
// A RODAS4 step costs about ten dopri5 steps (kStiffStepCost: 11.0 µs against 1.35 µs on the
// closed loop, its Jacobian most of it), so the choice weighs step sizes, not stiffness alone:
//  - to RODAS4 when dopri5's own stiffness test fires (its steps are held by its stability
//    boundary, dopri5.hpp) and h_max allows steps at least kStiffStepCost times its own;
//  - back to dopri5 when, at a check every kCheckEvery accepted RODAS4 steps after at least
//    kDwellSteps of them, dopri5's stable step 3.25/ρ(J) (ρ the spectral radius of the exact
//    Jacobian of the step) would be more than 1/(kStiffStepCost/2) of RODAS4's.
// The factor of two between the thresholds keeps the choice from chattering. A switch
// restarts the new method at the state reached with the step the old one proposed, and
// takes effect at the next step(), so the dense output of the step just taken stays that of
// the method that took it. Deterministic: it depends only on the states, never on timing.
#pragma once

#include <array>
#include <cmath>

#include "softpinch/dopri5.hpp"
#include "softpinch/rodas4.hpp"
#include "softpinch/stable_step.hpp"

namespace softpinch {

// A switch between the two methods: at time t, to the stiff method or back.
struct MethodSwitch {
  double t = 0;
  bool to_stiff = true;
};
inline constexpr int kRecordedSwitches = 16;  // the first switches of a run, kept with their times

template <int N, class Rhs, class Jacobian, class Project>
class StiffnessSwitching {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;

  StiffnessSwitching(Rhs rhs, Jacobian jacobian, Project project, const StepControl& ctl)
      : explicit_(rhs, project, ctl), stiff_(rhs, jacobian, project, ctl), h_max_(ctl.h_max) {}

  void reset(double t0, const Vec& y0) {
    explicit_.reset(t0, y0);
    stiff_active_ = pending_ = false;
    switches_ = 0;
    stiff_since_ = 0;
  }

  bool step(double t_limit) {
    if (pending_) switch_method();
    const bool ok = stiff_active_ ? stiff_.step(t_limit) : explicit_.step(t_limit);
    if (!ok) return false;
    if (!stiff_active_) {
      pending_ = explicit_.stiffness_detected() && h_max_ >= kStiffStepCost * (explicit_.t() - explicit_.t_prev());
    } else if (const long n = stiff_.accepted() - stiff_since_; n >= kDwellSteps && n % kCheckEvery == 0) {
      const double h_stable = kDopri5StabilityBoundary / spectral_radius(stiff_.last_jacobian());
      pending_ = 0.5 * kStiffStepCost * h_stable > stiff_.last_step();
    }
    return true;
  }

  Vec interpolate(double t) const { return stiff_active_ ? stiff_.interpolate(t) : explicit_.interpolate(t); }
  double t() const { return stiff_active_ ? stiff_.t() : explicit_.t(); }
  double t_prev() const { return stiff_active_ ? stiff_.t_prev() : explicit_.t_prev(); }
  const Vec& y() const { return stiff_active_ ? stiff_.y() : explicit_.y(); }
  const Vec& y_prev() const { return stiff_active_ ? stiff_.y_prev() : explicit_.y_prev(); }
  // Over the run: both methods' counters, which their restarts keep.
  long accepted() const { return explicit_.accepted() + stiff_.accepted(); }
  long rejected() const { return explicit_.rejected() + stiff_.rejected(); }
  long evaluations() const { return explicit_.evaluations() + stiff_.evaluations(); }
  long stiff_steps() const { return stiff_.accepted(); }

  bool stiff_active() const { return stiff_active_; }
  int switches() const { return switches_; }
  // The first min(switches(), kRecordedSwitches) switches.
  const std::array<MethodSwitch, kRecordedSwitches>& recorded_switches() const { return recorded_; }

 private:
  static constexpr long kDwellSteps = 100, kCheckEvery = 20;
  static constexpr double kStiffStepCost = 10;  // a RODAS4 step's cost in dopri5 steps

  // The new method starts where the old one is, with the step the old one proposed.
  void switch_method() {
    pending_ = false;
    const double t = this->t(), h = stiff_active_ ? stiff_.next_step() : explicit_.next_step();
    const Vec y = this->y();
    if (switches_ < kRecordedSwitches) recorded_[static_cast<size_t>(switches_)] = {t, !stiff_active_};
    ++switches_;
    stiff_active_ = !stiff_active_;
    if (stiff_active_) {
      stiff_.restart(t, y, h);
      stiff_since_ = stiff_.accepted();
    } else {
      explicit_.restart(t, y, h);
    }
  }

  DormandPrince5<N, Rhs, Project> explicit_;
  Rodas4<N, Rhs, Jacobian, Project> stiff_;
  double h_max_;
  bool stiff_active_ = false, pending_ = false;
  int switches_ = 0;
  long stiff_since_ = 0;
  std::array<MethodSwitch, kRecordedSwitches> recorded_{};
};

}  // namespace softpinch
