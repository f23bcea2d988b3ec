#include "softpinch/analysis/section_return.hpp"

#include <cmath>

#include "softpinch/bracketed_root.hpp"
#include "softpinch/enum_names.hpp"
#include "softpinch/stop_request.hpp"

namespace softpinch::analysis {

constexpr Named<ReturnStatus> kReturnStatusNames[] = {{ReturnStatus::returned, "returned"},
                                                      {ReturnStatus::no_return, "no_return"},
                                                      {ReturnStatus::grasp_failed, "grasp_failed"},
                                                      {ReturnStatus::step_failed, "step_failed"}};

std::string_view return_status_name(ReturnStatus s) { return name_in(kReturnStatusNames, s); }

double state_energy(const Model& m, const StateVector<double>& y) {
  Workspace<double> ws;
  evaluate_state(m, y, ws);
  return kinetic_energy(ws.mass, ws.v) + potential_energy(m, configuration_of(y), ws);
}

namespace {

constexpr int kOmegaX = StateIndex::nu + 4;

// The integration to the next upward crossing of ω_X = 0; NEED_DOWN: a downward crossing
// must come first (y0 on Σ itself).
SectionReturn integrate_to_section(const Model& m, const StateVector<double>& y0, const ReturnOptions& opt,
                                   bool need_down, const SampleSink& samples, double t0) {
  SectionReturn res;
  Workspace<double> ws;
  StepControl ctl;
  ctl.rtol = opt.rtol;
  ctl.atol = opt.atol;
  ctl.h_max = opt.h_max;
  const ClosedLoopOde rhs{&m, &ws};
  DormandPrince853<kNy, ClosedLoopOde, NormaliseQuaternion> stepper(rhs, {}, ctl);
  stepper.reset(0.0, y0);
  const double e0 = state_energy(m, y0);
  if (samples) samples(t0, y0);
  bool down = !need_down;
  res.y = y0;
  while (stepper.t() < opt.max_time) {
    throw_if_stop_requested();
    const double w_prev = stepper.y()[kOmegaX];
    if (!stepper.step(opt.max_time)) {
      res.status = ReturnStatus::step_failed;
      break;
    }
    res.y = stepper.y();
    const Margins mg = physical_margins(m, ws.geo);
    for (int j = 0; j < kNumMargins; ++j)
      if (!(mg.value[j] > 0)) {
        res.status = ReturnStatus::grasp_failed;
        res.grasp = Margins::status_of(j);
        break;
      }
    if (res.status == ReturnStatus::grasp_failed) break;
    const double w = stepper.y()[kOmegaX];
    if (!down) {
      down = w_prev > 0 && w <= 0;
      if (samples) samples(t0 + stepper.t(), stepper.y());
      continue;
    }
    if (!(w_prev <= 0 && w > 0)) {
      if (samples) samples(t0 + stepper.t(), stepper.y());
      continue;
    }
    // g > 0 before the crossing: g = −ω_X.
    auto g = [&](double t) { return -stepper.interpolate(t)[kOmegaX]; };
    const double tc = w_prev == 0 ? stepper.t_prev()
                                  : root_past(g, stepper.t_prev(), stepper.t(), -w_prev, -w, opt.time_tol);
    StateVector<double> yc = tc == stepper.t() ? stepper.y() : stepper.interpolate(tc);
    yc[kOmegaX] = 0;
    yc.segment<4>(StateIndex::quat).normalize();
    if (samples) {
      samples(t0 + tc, yc);
      samples(t0 + stepper.t(), stepper.y());  // closes the window at the crossing
    }
    res.status = ReturnStatus::returned;
    res.period = tc;
    res.y = yc;
    break;
  }
  if (res.status == ReturnStatus::step_failed && stepper.t() >= opt.max_time) res.status = ReturnStatus::no_return;
  res.steps = stepper.accepted();
  res.rhs_evaluations = stepper.evaluations();
  res.energy_identity_error = std::abs(state_energy(m, res.y) - e0 + res.y[StateIndex::dissipated] -
                                       y0[StateIndex::dissipated]);
  return res;
}

}  // namespace

SectionReturn next_return(const Model& m, const StateVector<double>& y0, const ReturnOptions& opt,
                          const SampleSink& samples, double t0) {
  StateVector<double> y = y0;
  y[kOmegaX] = 0;
  return integrate_to_section(m, y, opt, true, samples, t0);
}

SectionReturn land_on_section(const Model& m, const StateVector<double>& y, const ReturnOptions& opt) {
  return integrate_to_section(m, y, opt, !(y[kOmegaX] < 0), {}, 0);
}

}  // namespace softpinch::analysis
