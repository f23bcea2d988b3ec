#include "softpinch/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "softpinch/observables.hpp"

namespace softpinch {

std::string_view status_name(Status s) {
  switch (s) {
    case Status::held: return "held";
    case Status::contact_lost: return "contact_lost";
    case Status::tip_crushed: return "tip_crushed";
    case Status::off_face: return "off_face";
    case Status::past_rim: return "past_rim";
    case Status::integration_failed: return "integration_failed";
  }
  return "unknown";
}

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

namespace {

using Vec = StateVector<double>;

double margin_at(const Model& m, const Vec& y, int index, Workspace<double>& probe) {
  compute_positions(m, configuration_of(y), probe);
  return physical_margins(m, probe.geo).value[index];
}

// Root of g(t) on [a, b] with g(a) > 0 ≥ g(b), by the Illinois variant of regula falsi.
template <class G>
double locate_root(G g, double a, double b, double ga, double gb, double tol) {
  int side = 0;
  for (int it = 0; it < 200 && b - a > tol; ++it) {
    const double c = std::clamp((a * gb - b * ga) / (gb - ga), a, b);
    const double gc = g(c);
    if (gc > 0) {
      a = c; ga = gc;
      if (side == -1) gb *= 0.5;
      side = -1;
    } else {
      b = c; gb = gc;
      if (side == 1) ga *= 0.5;
      side = 1;
    }
  }
  return b;  // the first time known to be past the boundary (g ≤ 0)
}

template <class Stepper>
SimulationResult run(const Model& m, const Vec& y0, const SimulationOptions& opt, const SampleSink& sink,
                     Stepper& stepper, Workspace<double>& ws) {
  const auto wall0 = std::chrono::steady_clock::now();
  SimulationResult res;
  Workspace<double> probe;

  const Observables o0 = observe(m, y0, probe);
  res.energy_initial = o0.energy;
  double energy_min = o0.energy;
  res.max_constraint_residual = o0.constraint_residual;
  res.max_rim_angle_deg = std::max(o0.rim_angle1_deg, o0.rim_angle2_deg);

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

  stepper.reset(0.0, y0);
  emit_until(0.0, true);
  Vec y_final = y0;
  double t_final = 0;
  const Margins m0 = physical_margins(m, probe.geo);
  for (int j = 0; j < kNumMargins; ++j) {
    if (!(m0.value[j] > 0)) { res.status = Margins::status_of(j); break; }
  }
  while (res.status == Status::held && stepper.t() < opt.t_end) {
    if (!stepper.step(opt.t_end)) { res.status = Status::integration_failed; break; }
    // The stepper's last evaluation was at the new state: read its workspace.
    const Margins mg = physical_margins(m, ws.geo);
    int first = -1;
    double t_event = stepper.t();
    for (int j = 0; j < kNumMargins; ++j) {
      if (mg.value[j] > 0) continue;
      auto g = [&](double t) { return margin_at(m, stepper.interpolate(t), j, probe); };
      const double ga = margin_at(m, stepper.y_prev(), j, probe);
      const double tj = ga > 0 ? locate_root(g, stepper.t_prev(), stepper.t(), ga, mg.value[j], opt.event_time_tol)
                               : stepper.t_prev();
      if (first < 0 || tj < t_event) { first = j; t_event = tj; }
    }
    if (first >= 0) {
      res.status = Margins::status_of(first);
      emit_until(t_event, false);
      t_final = t_event;
      y_final = stepper.interpolate(t_event);
      y_final.segment<4>(StateIndex::quat).normalize();
      if (sampling) sink(t_final, y_final);
      break;
    }
    emit_until(stepper.t(), true);
    const Observables o = observe_evaluated(m, stepper.y(), ws);
    energy_min = std::min(energy_min, o.energy);
    res.max_energy_increase = std::max(res.max_energy_increase, o.energy - energy_min);
    res.max_constraint_residual = std::max(res.max_constraint_residual, o.constraint_residual);
    res.max_rim_angle_deg = std::max({res.max_rim_angle_deg, o.rim_angle1_deg, o.rim_angle2_deg});
    t_final = stepper.t();
    y_final = stepper.y();
  }
  if (res.status == Status::held && sampling && t_final > static_cast<double>(next_sample - 1) * opt.dt_out)
    sink(t_final, y_final);  // the end, when it is not on the sample grid

  const Observables of = observe(m, y_final, probe);
  res.t_end = t_final;
  res.final_state = y_final;
  res.energy_final = of.energy;
  res.dissipated = y_final[StateIndex::dissipated];
  res.energy_identity_error = std::abs(of.energy - res.energy_initial + res.dissipated);
  res.max_rim_angle_deg = std::max({res.max_rim_angle_deg, of.rim_angle1_deg, of.rim_angle2_deg});
  res.steps = stepper.accepted();
  res.rejected_steps = stepper.rejected();
  res.rhs_evaluations = stepper.evaluations();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace

SimulationResult simulate(const Model& m, const StateVector<double>& y0, const SimulationOptions& opt,
                          const SampleSink& sink) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("simulate: ") + what);
  };
  require(std::isfinite(opt.t_end) && opt.t_end > 0, "t_end must be a finite number > 0");
  require(std::isfinite(opt.dt_out) && opt.dt_out >= 0, "dt_out must be a finite number >= 0");
  require(y0.allFinite(), "the initial state must be finite");
  if (opt.method == Method::rk4) {
    require(std::isfinite(opt.dt_fixed) && opt.dt_fixed > 0, "dt (rk4) must be a finite number > 0");
  } else {
    require(opt.control.rtol >= 0 && opt.control.atol > 0 && std::isfinite(opt.control.rtol) &&
                std::isfinite(opt.control.atol),
            "rtol must be >= 0 and atol > 0 (dopri5)");
    require(opt.control.h_max > 0 && opt.control.h_min > 0, "h_max and h_min must be > 0 (dopri5)");
  }
  Workspace<double> ws;
  const ClosedLoopOde rhs{&m, &ws};
  if (opt.method == Method::rk4) {
    RungeKutta4<kNy, ClosedLoopOde, NormaliseQuaternion> stepper(rhs, {}, opt.dt_fixed);
    return run(m, y0, opt, sink, stepper, ws);
  }
  DormandPrince5<kNy, ClosedLoopOde, NormaliseQuaternion> stepper(rhs, {}, opt.control);
  return run(m, y0, opt, sink, stepper, ws);
}

}  // namespace softpinch
