#include "softpinch/analysis/spin_envelope.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "softpinch/enum_names.hpp"

namespace softpinch::analysis {

constexpr Named<EnvelopeStatus> kEnvelopeStatusNames[] = {{EnvelopeStatus::reached_end, "reached_end"},
                                                          {EnvelopeStatus::spin_stopped, "spin_stopped"},
                                                          {EnvelopeStatus::grasp_failed, "grasp_failed"},
                                                          {EnvelopeStatus::no_return, "no_return"},
                                                          {EnvelopeStatus::step_failed, "step_failed"}};

std::string_view envelope_status_name(EnvelopeStatus s) { return name_in(kEnvelopeStatusNames, s); }

namespace {

using Vec = StateVector<double>;

// The weights of the envelope's norm: angles in rad, positions in cm, velocities times
// T/2π (so a swing's velocity and its angle weigh alike); the dissipated energy left out.
Vec norm_weights(double period) {
  Vec w = Vec::Ones();
  w.segment<3>(StateIndex::x).setConstant(100.0);
  const double tw = period / (2 * std::numbers::pi);
  w.segment<5>(StateIndex::nu).setConstant(tw);
  w[StateIndex::nu + 3] = 100.0 * tw;
  w[StateIndex::dissipated] = 0;
  return w;
}

// One period integrated: the return, with the bookkeeping of RES and the status it ends with.
struct Integrated {
  SectionReturn r;
  bool ok = false;
};

// Two periods agree when they differ by at most this fraction.
constexpr double kPeriodAgreement = 0.05;

Integrated integrate_period(const Model& m, const Vec& z, const ReturnOptions& opt, const SampleSink& samples,
                            double t0, EnvelopeResult& res) {
  Integrated out;
  out.r = next_return(m, z, opt, samples, t0);
  ++res.periods_integrated;
  res.rhs_evaluations += out.r.rhs_evaluations;
  res.max_energy_identity_error = std::max(res.max_energy_identity_error, out.r.energy_identity_error);
  switch (out.r.status) {
    case ReturnStatus::returned: out.ok = true; break;
    case ReturnStatus::grasp_failed:
      res.status = EnvelopeStatus::grasp_failed;
      res.message = "the grasp failed (" + std::string(status_name(out.r.grasp)) + ") at t = " + std::to_string(t0);
      break;
    case ReturnStatus::no_return:
      res.status = EnvelopeStatus::no_return;
      res.message = "no return to the spin section within " + std::to_string(opt.max_time) + " s from t = " +
                    std::to_string(t0) + " s (the swing has stopped or turned over)";
      break;
    case ReturnStatus::step_failed:
      res.status = EnvelopeStatus::step_failed;
      res.message = "the integrator could not meet its tolerance from t = " + std::to_string(t0);
      break;
  }
  return out;
}

// The slope's change per period, DG and DT, from the previous slope DN periods before, and
// the step's length: at most the second-order term's share ε of the first (step 4).
double step_length(const EnvelopeOptions& opt, double H, const Vec& g, const Vec& g_prev, double T, double T_prev,
                   double dn, Vec& dg, double& dT) {
  const Vec w = norm_weights(T);
  dg = (g - g_prev) / dn;
  dT = (T - T_prev) / dn;
  const double ng = g.cwiseProduct(w).norm(), ndg = dg.cwiseProduct(w).norm();
  const double h_error = ndg > 0 ? 2 * opt.tolerance * ng / ndg : static_cast<double>(opt.max_stride);
  return std::min({static_cast<double>(opt.max_stride), opt.growth * H, h_error});
}

}  // namespace

EnvelopeResult follow_envelope(const Model& m, const StateVector<double>& y0, const EnvelopeOptions& opt,
                               const TrackSink& sink) {
  EnvelopeResult res;
  // The first return, and the bottom of the swing on the way: the first window's chart base.
  Configuration<double> base = configuration_of(y0);
  double bottom = -1;
  const SectionReturn land = land_on_section(m, y0, opt.ret);
  res.rhs_evaluations += land.rhs_evaluations;
  if (land.status != ReturnStatus::returned) {
    res.status = land.status == ReturnStatus::grasp_failed ? EnvelopeStatus::grasp_failed : EnvelopeStatus::no_return;
    res.message = "no first return to the spin section (" + std::string(return_status_name(land.status)) + ")";
    res.y_end = land.y;
    return res;
  }
  double t = land.period;
  Vec z = land.y;
  Vec g_prev = Vec::Zero();
  double T_prev = 0, n_prev = 0, n = 0;  // n: periods since the first return
  bool have_prev = false;
  double H = static_cast<double>(opt.first_stride);
  const SampleSink find_bottom = [&](double, const Vec& y) {
    if (std::abs(y[StateIndex::nu + 4]) > bottom) {
      bottom = std::abs(y[StateIndex::nu + 4]);
      base = configuration_of(y);
      base.quat.normalize();
    }
  };
  while (t < opt.t_end) {
    // 1. Heal, 2. slope.
    bottom = -1;
    double T_heal = 0;
    for (int k = 0; k < opt.heal_periods; ++k) {
      const Integrated h = integrate_period(m, z, opt.ret, k == opt.heal_periods - 1 ? find_bottom : SampleSink{}, t, res);
      if (!h.ok) { res.t_end = t; res.y_end = h.r.y; return res; }
      z = h.r.y;
      t += h.r.period;
      T_heal = h.r.period;
      n += 1;
    }
    SpinWindows windows(m, 0.0);
    windows.set_base(base);
    const Integrated s = integrate_period(m, z, opt.ret, [&](double ts, const Vec& y) { windows.add(ts, y); }, t, res);
    if (!s.ok) { res.t_end = t; res.y_end = s.r.y; return res; }
    const Vec g = s.r.y - z;
    const double T = s.r.period;
    const double t_slope = t;
    z = s.r.y;
    t += T;
    n += 1;
    ++res.steps;
    // 3. The step, 4. its length.
    Vec dg = Vec::Zero();
    double dT = 0;
    if (have_prev) H = step_length(opt, H, g, g_prev, T, T_prev, n - n_prev, dg, dT);
    H = std::max(1.0, std::floor(H));
    // A slope is trusted only when its period is the healing period's: a return caught by a
    // ripple of a start's transient (a small slow swing under fast contact modes, the centred
    // scenario) is half a swing, and extrapolating it would leave the motion's track. Such a
    // slope is integrated over, not extrapolated, and the differences start again.
    const bool consistent = opt.heal_periods == 0 || std::abs(T - T_heal) <= kPeriodAgreement * T;
    if (!consistent) H = 0;
    // Land on t_end rather than past it.
    const double remaining = (opt.t_end - t) / T;
    if (remaining < H + opt.heal_periods + 1) H = std::max(0.0, std::floor(remaining - opt.heal_periods - 1));
    if (sink) {
      TrackRow row = track_row(m, windows.last(), opt.member);
      row.window.t_begin = t_slope;
      row.stride = static_cast<long>(H) + opt.heal_periods + 1;
      sink(row);
    }
    base = windows.last().X_mean;
    if (windows.last().spin_peak < opt.spin_floor) {
      res.status = EnvelopeStatus::spin_stopped;
      char buf[96];
      std::snprintf(buf, sizeof buf, "the spin stopped (peak spin rate %.3g rad/s, below %.3g)",
                    windows.last().spin_peak, opt.spin_floor);
      res.message = buf;
      break;
    }
    g_prev = g;
    T_prev = T;
    n_prev = n;
    have_prev = consistent;
    if (H >= 1) {
      z += H * g + 0.5 * H * H * dg;
      z[StateIndex::nu + 4] = 0;
      z.segment<4>(StateIndex::quat).normalize();
      t += H * T + 0.5 * H * H * dT;
      n += H;
    }
    res.periods_covered = static_cast<long>(n);
    if (H < 1 && (opt.t_end - t) < (opt.heal_periods + 1) * T) break;
  }
  res.t_end = t;
  res.y_end = z;
  res.periods_covered = static_cast<long>(n);
  return res;
}

}  // namespace softpinch::analysis
