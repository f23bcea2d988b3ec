#include "softpinch/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <utility>

#include "softpinch/bracketed_root.hpp"
#include "softpinch/enum_names.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/stop_request.hpp"

namespace softpinch {

constexpr Named<Status> kStatusNames[] = {
    {Status::held, "held"}, {Status::contact_lost, "contact_lost"}, {Status::tip_crushed, "tip_crushed"},
    {Status::off_face, "off_face"}, {Status::past_rim, "past_rim"},
    {Status::integration_failed, "integration_failed"}};

std::string_view status_name(Status s) { return name_in(kStatusNames, s); }

constexpr Named<Method> kMethodNames[] = {
    {Method::dopri5, "dopri5"}, {Method::rk4, "rk4"}, {Method::dop853, "dop853"}, {Method::rodas4, "rodas4"}, {Method::ros34pw2, "ros34pw2"},
    {Method::automatic, "auto"}};

std::string_view method_name(Method m) { return name_in(kMethodNames, m); }

constexpr Named<Check> kCheckNames[] = {
    {Check::none, "none"}, {Check::step_size_underflow, "step_size_underflow"},
    {Check::non_finite_state, "non_finite_state"}, {Check::energy_identity, "energy_identity"},
    {Check::energy_increase, "energy_increase"}, {Check::constraint_residual, "constraint_residual"}};

std::string_view check_name(Check c) { return name_in(kCheckNames, c); }

// Order: Δx_i > 0, r_i − Δx_i > 0, h/2 ∓ Y_i > 0, d/2 ∓ Z_i > 0, cos θ_i > 0.
Status Margins::status_of(int index) {
  if (index < 2) return Status::contact_lost;
  if (index < 4) return Status::tip_crushed;
  if (index < 12) return Status::off_face;
  return Status::past_rim;
}

Margins physical_margins(const Model& m, const ContactGeometry<double>& c) {
  Margins out;
  const Eigen::Matrix<double, kNumMargins, 1> g = contact_margins(m.p, c);
  for (int j = 0; j < kNumMargins; ++j) out.value[j] = g[j];
  return out;
}

Check first_failed_check(const StateCheck& s, double energy_initial, double energy_min, double energy_tolerance,
                         double constraint_tolerance, bool check_increase) {
  // Written as !(x <= tol) so that a NaN fails.
  if (!s.finite) return Check::non_finite_state;
  if (!(std::abs(s.energy - energy_initial + s.dissipated) <= energy_tolerance)) return Check::energy_identity;
  if (check_increase && !(s.energy - energy_min <= energy_tolerance)) return Check::energy_increase;
  if (!(s.constraint_ratio <= constraint_tolerance)) return Check::constraint_residual;
  return Check::none;
}

namespace {

using Vec = StateVector<double>;

// Defaults of the checks (docs/model-notes.md, "A run's own checks").
constexpr double kEnergyTolFactor = 100;    // × the integrator's relative accuracy a
constexpr double kEnergyTolGrowth = 1.0;    // [1/s]: the global error grows about linearly with t
constexpr double kEnergyTolFloor = 1e-11;   // × S: far above E's rounding over long runs
constexpr double kEnergyTolCap = 1e-2;      // × S: an error of 1 % of E's terms is a failure at any a
constexpr double kRk4ErrorConstant = 1e-3;  // RK4: a = c (ω h)⁴
constexpr double kConstraintTol = 1e-10;    // |A v|_i relative to Σ_j |A_ij v_j| (rounding: ≲ 3e-14)

// S: the sum of the magnitudes of the terms of E (MODEL.md §10) at an evaluated state; E's
// rounding and the integrator's relative errors scale with it, not with E, whose terms
// partly cancel.
double energy_magnitude(const Model& m, const Vec& y, const Workspace<double>& ws) {
  const Parameters& p = m.p;
  const ContactGeometry<double>& c = ws.geo;
  const FingerKinematics<double>& k = ws.kin;
  ControllerOutput<double> est;
  compute_estimates(m, k, Vec3<double>(y.segment<3>(StateIndex::q)), est);
  double s = kinetic_energy(ws.mass, ws.v);
  s += std::abs(p.k1 / 3.0 * c.dx1 * c.dx1 * c.dx1) + std::abs(p.k2 / 3.0 * c.dx2 * c.dx2 * c.dx2);
  s += 0.5 * m.fd_over_r * (k.x01 - k.x02).squaredNorm();
  s += std::abs(p.M * p.g * (0.5 * (k.x01[1] + k.x02[1]) - y[StateIndex::x + 1]));
  if (!p.gravity_compensation)
    s += std::abs(p.m11 * p.g * 0.5 * p.l11 * k.c11) + std::abs(p.m21 * p.g * 0.5 * p.l21 * k.c21 * k.c20);
  const double dM = est.M_hat - p.M;
  s += 0.5 * p.gamma_M * dM * dM + 0.5 * p.gamma_N1 * est.N_hat1 * est.N_hat1 +
       0.5 * p.gamma_N2 * est.N_hat2 * est.N_hat2 + 0.5 * p.gamma_N02 * est.N_hat02 * est.N_hat02;
  return s;
}

// ω: the fastest rate of the tips' contact dynamics, max over the fingers and the object of
// √(k_eff/m), k_eff = 2 k_i Δx_i the tip's contact stiffness at the larger of Δx_i(0) and
// Δx_di, m the finger's inertia at its tip (H/l²) or the object's mass. RK4's error per
// unit time is ∝ ω (ω h)⁴.
double contact_rate(const Model& m, const ContactGeometry<double>& c) {
  const Parameters& p = m.p;
  const double k1 = 2 * p.k1 * std::max(c.dx1, m.dxd.dx1), k2 = 2 * p.k2 * std::max(c.dx2, m.dxd.dx2);
  const double m1 = m.H1 / (p.l11 * p.l11), m2 = m.Ip / (p.l21 * p.l21);
  const double w2 = std::max({k1 / m1, k2 / m2, (k1 + k2) / p.M});
  return std::sqrt(w2);
}

StateCheck state_check(const Model& m, const Vec& y, const Workspace<double>& ws, double dissipated0) {
  StateCheck s;
  s.energy = kinetic_energy(ws.mass, ws.v) + potential_energy(m, configuration_of(y), ws);
  s.dissipated = y[StateIndex::dissipated] - dissipated0;
  const Vec4<double> r = ws.A * ws.v;
  const Vec4<double> size = ws.A.cwiseAbs() * ws.v.cwiseAbs();
  s.constraint_residual = r.cwiseAbs().maxCoeff();
  double ratio = 0;
  for (int i = 0; i < kNc; ++i) {
    const double a = std::abs(r[i]);
    if (a > 0) ratio = std::max(ratio, size[i] > 0 ? a / size[i] : std::numeric_limits<double>::infinity());
  }
  s.constraint_ratio = ratio;
  s.finite = y.allFinite() && std::isfinite(s.energy) && std::isfinite(s.constraint_residual) &&
             std::isfinite(size.sum());
  return s;
}

// max that keeps a NaN: once NaN, a maximum stays NaN.
double max_keep_nan(double a, double b) { return std::isnan(a) || std::isnan(b) ? std::nan("") : std::max(a, b); }

// The maxima of the summary over the states of the run.
struct RunRecord {
  double energy_initial = 0, energy_min = 0, dissipated0 = 0;
  double max_identity = 0, max_increase = 0, max_residual = 0;
  double min_cos_rim = 1;

  void add(const StateCheck& s, const ContactGeometry<double>& c) {
    if (!s.finite) {  // a maximum over a run that went non-finite is not a number
      max_identity = max_increase = max_residual = min_cos_rim = std::nan("");
      return;
    }
    max_identity = max_keep_nan(max_identity, std::abs(s.energy - energy_initial + s.dissipated));
    energy_min = std::min(energy_min, s.energy);
    max_increase = max_keep_nan(max_increase, s.energy - energy_min);
    max_residual = max_keep_nan(max_residual, s.constraint_residual);
    min_cos_rim = std::isnan(min_cos_rim) ? min_cos_rim : std::min({min_cos_rim, c.cos_rim1, c.cos_rim2});
  }
};

std::string describe_failure(Check c, const StateCheck& s, const Vec& y, double t, const RunRecord& rec,
                             const CheckTolerances& tol, const SimulationOptions& opt) {
  char buf[256];
  switch (c) {
    case Check::step_size_underflow:
      std::snprintf(buf, sizeof buf, "no step of at least h_min = %.3g s meets rtol = %.3g, atol = %.3g at t = %.9g s",
                    opt.control.h_min, opt.control.rtol, opt.control.atol, t);
      break;
    case Check::non_finite_state: {
      int i = 0;
      while (i < kNy && std::isfinite(y[i])) ++i;
      if (i < kNy)
        std::snprintf(buf, sizeof buf, "state component %d is %g at t = %.9g s", i, y[i], t);
      else
        std::snprintf(buf, sizeof buf, "E = %g J, |A v| = %g m/s at t = %.9g s", s.energy, s.constraint_residual, t);
      break;
    }
    case Check::energy_identity:
      std::snprintf(buf, sizeof buf, "|E - E(0) + int D| = %.3g J > tolerance %.3g J at t = %.9g s (E = %.9g J)",
                    std::abs(s.energy - rec.energy_initial + s.dissipated), tol.energy_at(t), t, s.energy);
      break;
    case Check::energy_increase:
      std::snprintf(buf, sizeof buf, "E rose %.3g J above its running minimum > tolerance %.3g J at t = %.9g s",
                    s.energy - rec.energy_min, tol.energy_at(t), t);
      break;
    case Check::constraint_residual:
      std::snprintf(buf, sizeof buf, "|A v| = %.3g m/s, %.3g of its terms' size > tolerance %.3g at t = %.9g s",
                    s.constraint_residual, s.constraint_ratio, tol.constraint, t);
      break;
    case Check::none: return {};
  }
  return buf;
}

double margin_at(const Model& m, const Vec& y, int index, Workspace<double>& probe) {
  compute_positions(m, configuration_of(y), probe);
  return physical_margins(m, probe.geo).value[index];
}

int first_failed_margin(const Margins& mg) {
  for (int j = 0; j < kNumMargins; ++j)
    if (!(mg.value[j] > 0)) return j;
  return -1;
}

// The margin that crossed zero first within the last step (MG: the margins at its end, at
// least one ≤ 0), and when: each crossing located on the dense output to TOL.
template <class Stepper>
std::pair<int, double> earliest_crossing(const Model& m, Stepper& stepper, const Margins& mg, double tol,
                                         Workspace<double>& probe) {
  int first = -1;
  double t_event = stepper.t();
  for (int j = 0; j < kNumMargins; ++j) {
    if (mg.value[j] > 0) continue;
    auto g = [&](double t) { return margin_at(m, stepper.interpolate(t), j, probe); };
    const double ga = margin_at(m, stepper.y_prev(), j, probe);
    const double tj = ga > 0 ? root_past(g, stepper.t_prev(), stepper.t(), ga, mg.value[j], tol) : stepper.t_prev();
    if (first < 0 || tj < t_event) {
      first = j;
      t_event = tj;
    }
  }
  return {first, t_event};
}

// The state at an event time T (on the last step's dense output, the quaternion normalised),
// evaluated into PROBE.
template <class Stepper>
Vec state_at_event(const Model& m, Stepper& stepper, double t, Workspace<double>& probe) {
  Vec y = stepper.interpolate(t);
  y.segment<4>(StateIndex::quat).normalize();
  evaluate_state(m, y, probe);
  return y;
}

// The summary's energies, residuals, tolerances and counts at the run's end (T_FINAL, Y_FINAL).
template <class Stepper>
void summarise(const Model& m, double t_final, const Vec& y_final, const RunRecord& rec, const CheckTolerances& tol,
               const Stepper& stepper, Workspace<double>& probe, SimulationResult& res) {
  const Observables of = observe(m, y_final, probe);
  res.t_end = t_final;
  res.final_state = y_final;
  res.energy_initial = rec.energy_initial;
  res.energy_final = of.energy;
  res.dissipated = y_final[StateIndex::dissipated] - rec.dissipated0;
  res.energy_identity_error = std::abs(of.energy - res.energy_initial + res.dissipated);
  res.max_energy_identity_error = rec.max_identity;
  res.max_energy_increase = rec.max_increase;
  res.max_constraint_residual = rec.max_residual;
  res.max_rim_angle_deg = rim_angle_deg(rec.min_cos_rim);
  res.energy_tolerance = tol.energy_at(t_final);
  res.constraint_tolerance = tol.constraint;
  res.steps = stepper.accepted();
  res.rejected_steps = stepper.rejected();
  res.rhs_evaluations = stepper.evaluations();
  if constexpr (requires { stepper.switches(); }) {
    res.stiff_steps = stepper.stiff_steps();
    res.ros34pw2_steps = stepper.ros34pw2_steps();
    res.method_switches = stepper.switches();
    res.recorded_switches = stepper.recorded_switches();
  } else if constexpr (std::is_same_v<Stepper, Rodas4<kNy, ClosedLoopOde, ClosedLoopJacobian, NormaliseQuaternion>>) {
    res.stiff_steps = stepper.accepted();
  } else if constexpr (std::is_same_v<Stepper, Ros34pw2<kNy, ClosedLoopOde, ClosedLoopJacobian, NormaliseQuaternion>>) {
    res.ros34pw2_steps = stepper.accepted();
  }
}

template <class Stepper>
SimulationResult run(const Model& m, const Vec& y0, const SimulationOptions& opt, const SampleSink& sink,
                     Stepper& stepper, Workspace<double>& ws) {
  const auto wall0 = std::chrono::steady_clock::now();
  SimulationResult res;
  Workspace<double> probe;
  RunRecord rec;
  rec.dissipated0 = y0[StateIndex::dissipated];
  Vec y_final = y0;
  double t_final = 0;
  CheckTolerances tol;

  auto fail = [&](Check c, double t, const Vec& y, const StateCheck& s) {
    res.status = Status::integration_failed;
    res.failed_check = c;
    res.failure_message = describe_failure(c, s, y, t, rec, tol, opt);
    t_final = t;
    y_final = y;
  };

  const bool sampling = opt.dt_out > 0 && static_cast<bool>(sink);
  long next_sample = 0;
  auto emit_until = [&](double t_hi, bool inclusive) {
    if (!sampling) return;
    for (;;) {
      const double ts = static_cast<double>(next_sample) * opt.dt_out;
      if (ts > t_hi || (!inclusive && ts == t_hi) || ts > opt.t_end) break;
      sink(ts, ts == stepper.t() ? stepper.y() : stepper.interpolate(ts));
      ++next_sample;
    }
  };

  // t = 0: the state must be finite before anything is integrated.
  evaluate_state(m, y0, probe);
  const StateCheck s0 = state_check(m, y0, probe, rec.dissipated0);
  rec.energy_initial = rec.energy_min = s0.energy;
  if (!s0.finite) {
    rec.add(s0, probe.geo);
    fail(Check::non_finite_state, 0.0, y0, s0);
  } else {
    tol = check_tolerances(m, y0, opt);
    const Check c0 = first_failed_check(s0, rec.energy_initial, rec.energy_min, tol.energy_at(0.0), tol.constraint, true);
    rec.add(s0, probe.geo);
    if (c0 != Check::none) {
      fail(c0, 0.0, y0, s0);
    } else {
      stepper.reset(0.0, y0);
      emit_until(0.0, true);
      const int j0 = first_failed_margin(physical_margins(m, probe.geo));
      if (j0 >= 0) res.status = Margins::status_of(j0);
    }
  }

  while (res.status == Status::held && stepper.t() < opt.t_end) {
    throw_if_stop_requested();  // a relaxed load per step: a stiff run stops within a step
    if (!stepper.step(opt.t_end)) {
      fail(Check::step_size_underflow, stepper.t(), stepper.y(), StateCheck{});
      break;
    }
    // The stepper's last evaluation was at the new state: read its workspace.
    const Margins mg = physical_margins(m, ws.geo);
    const bool physical = first_failed_margin(mg) < 0;
    // Every check at the new state; the rise of E only where the state is physical (past a
    // boundary D may be negative: Δx_i < 0 makes c_Δi Δx_i Δẋ_i² < 0).
    const StateCheck s = state_check(m, stepper.y(), ws, rec.dissipated0);
    const Check c = first_failed_check(s, rec.energy_initial, rec.energy_min, tol.energy_at(stepper.t()), tol.constraint,
                                         physical);
    if (c != Check::none) {
      rec.add(s, ws.geo);
      fail(c, stepper.t(), stepper.y(), s);
      break;
    }
    if (!physical) {
      const auto [first, t_event] = earliest_crossing(m, stepper, mg, opt.event_time_tol, probe);
      const Vec y_event = state_at_event(m, stepper, t_event, probe);
      const StateCheck se = state_check(m, y_event, probe, rec.dissipated0);
      const Check ce = first_failed_check(se, rec.energy_initial, rec.energy_min, tol.energy_at(t_event), tol.constraint, true);
      rec.add(se, probe.geo);
      if (ce != Check::none) {
        fail(ce, t_event, y_event, se);
        break;
      }
      res.status = Margins::status_of(first);
      emit_until(t_event, false);
      t_final = t_event;
      y_final = y_event;
      if (sampling) sink(t_final, y_final);
      break;
    }
    rec.add(s, ws.geo);
    emit_until(stepper.t(), true);
    t_final = stepper.t();
    y_final = stepper.y();
  }
  if (res.status == Status::held && sampling && t_final > static_cast<double>(next_sample - 1) * opt.dt_out)
    sink(t_final, y_final);  // the end, when it is not on the sample grid

  summarise(m, t_final, y_final, rec, tol, stepper, probe, res);
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace

CheckTolerances check_tolerances(const Model& m, const StateVector<double>& y0, const SimulationOptions& opt) {
  Workspace<double> ws;
  evaluate_state(m, y0, ws);
  const double S = energy_magnitude(m, y0, ws);
  double accuracy;  // the integrator's relative accuracy
  if (opt.method == Method::rk4) {
    const double wh = contact_rate(m, ws.geo) * opt.dt_fixed;
    accuracy = kRk4ErrorConstant * wh * wh * wh * wh;
  } else {
    accuracy = opt.control.rtol + opt.control.atol / (m.p.l1 + m.p.l2);
  }
  CheckTolerances tol;
  if (opt.energy_tolerance > 0) {
    tol.energy = tol.energy_cap = opt.energy_tolerance;
  } else {
    tol.energy = S * std::min(kEnergyTolCap, std::max(kEnergyTolFloor, kEnergyTolFactor * accuracy));
    tol.energy_growth = kEnergyTolGrowth;
    tol.energy_cap = S * kEnergyTolCap;
  }
  tol.constraint = opt.constraint_tolerance > 0 ? opt.constraint_tolerance : kConstraintTol;
  return tol;
}

SimulationResult simulate(const Model& m, const StateVector<double>& y0, const SimulationOptions& opt,
                          const SampleSink& sink) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("simulate: ") + what);
  };
  require(std::isfinite(opt.t_end) && opt.t_end > 0, "t_end must be a finite number > 0");
  require(std::isfinite(opt.dt_out) && opt.dt_out >= 0, "dt_out must be a finite number >= 0");
  require(!(opt.energy_tolerance < 0) && !(opt.constraint_tolerance < 0),
          "the check tolerances must be >= 0 (0: default, inf: off)");
  if (opt.method == Method::rk4) {
    require(std::isfinite(opt.dt_fixed) && opt.dt_fixed > 0, "dt (rk4) must be a finite number > 0");
  } else {
    require(opt.control.rtol >= 0 && opt.control.atol > 0 && std::isfinite(opt.control.rtol) &&
                std::isfinite(opt.control.atol),
            "rtol must be >= 0 and atol > 0 (dopri5, dop853, rodas4, ros34pw2, auto)");
    require(opt.control.h_max > 0 && opt.control.h_min > 0,
            "h_max and h_min must be > 0 (dopri5, dop853, rodas4, ros34pw2, auto)");
  }
  Workspace<double> ws;
  const ClosedLoopOde rhs{&m, &ws};
  if (opt.method == Method::rk4) {
    RungeKutta4<kNy, ClosedLoopOde, NormaliseQuaternion> stepper(rhs, {}, opt.dt_fixed);
    return run(m, y0, opt, sink, stepper, ws);
  }
  if (opt.method == Method::dop853) {
    DormandPrince853<kNy, ClosedLoopOde, NormaliseQuaternion> stepper(rhs, {}, opt.control);
    return run(m, y0, opt, sink, stepper, ws);
  }
  JacobianWorkspace dual_ws;
  if (opt.method == Method::rodas4) {
    Rodas4<kNy, ClosedLoopOde, ClosedLoopJacobian, NormaliseQuaternion> stepper(rhs, {&m, &dual_ws}, {}, opt.control);
    return run(m, y0, opt, sink, stepper, ws);
  }
  if (opt.method == Method::ros34pw2) {
    Ros34pw2<kNy, ClosedLoopOde, ClosedLoopJacobian, NormaliseQuaternion> stepper(rhs, {&m, &dual_ws}, {}, opt.control);
    return run(m, y0, opt, sink, stepper, ws);
  }
  if (opt.method == Method::automatic) {
    StiffnessSwitching<kNy, ClosedLoopOde, ClosedLoopJacobian, NormaliseQuaternion> stepper(rhs, {&m, &dual_ws}, {},
                                                                                          opt.control);
    return run(m, y0, opt, sink, stepper, ws);
  }
  DormandPrince5<kNy, ClosedLoopOde, NormaliseQuaternion> stepper(rhs, {}, opt.control);
  return run(m, y0, opt, sink, stepper, ws);
}

}  // namespace softpinch
