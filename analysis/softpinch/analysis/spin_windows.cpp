#include "softpinch/analysis/spin_windows.hpp"

#include <cmath>
#include <numbers>

#include "softpinch/analysis/chart.hpp"
#include "softpinch/analysis/family_member.hpp"

namespace softpinch::analysis {

SpinWindows::SpinWindows(const Model& m, double min_duration) : model_(&m), min_duration_(min_duration) {}

SpinWindows::Sample SpinWindows::sample_of(double t, const StateVector<double>& y) {
  Sample s;
  s.t = t;
  s.X = configuration_of(y);
  s.X.quat.normalize();
  evaluate_state(*model_, y, ws_);
  s.omega_X = y[StateIndex::nu + 4];
  s.w = ws_.rates.omega_s[0];
  s.energy = kinetic_energy(ws_.mass, ws_.v) + potential_energy(*model_, s.X, ws_);
  s.angle = spin_angle_of(s.X);
  s.dissipated = y[StateIndex::dissipated];
  return s;
}

void SpinWindows::open(const Sample& at, const Configuration<double>& base) {
  base_ = base;
  base_angle_ = spin_angle_of(base);
  t_begin_ = at.t;
  duration_ = 0;
  periods_ = 0;
  sum_delta_.setZero();
  sum_w2_ = sum_energy_ = peak_ = 0;
  angle_lo_ = angle_hi_ = std::remainder(at.angle - base_angle_, 2 * std::numbers::pi);
}

void SpinWindows::accumulate(const Sample& a, const Sample& b) {
  const double h = b.t - a.t;
  if (!(h > 0)) return;
  sum_delta_ += 0.5 * h * (local_difference(base_, a.X) + local_difference(base_, b.X));
  sum_w2_ += 0.5 * h * (a.w * a.w + b.w * b.w);
  sum_energy_ += 0.5 * h * (a.energy + b.energy);
  duration_ += h;
  peak_ = std::max({peak_, std::abs(a.w), std::abs(b.w)});
  for (const double angle : {a.angle, b.angle}) {
    const double d = std::remainder(angle - base_angle_, 2 * std::numbers::pi);
    angle_lo_ = std::min(angle_lo_, d);
    angle_hi_ = std::max(angle_hi_, d);
  }
}

void SpinWindows::close(const Sample& at) {
  WindowStats& w = last_;
  w.t_begin = t_begin_;
  w.t_end = at.t;
  w.periods = periods_;
  w.X_mean = retract(base_, Vec9<double>(sum_delta_ / duration_));
  w.X_mean.quat.normalize();
  w.spin_rms = std::sqrt(sum_w2_ / duration_);
  w.spin_peak = peak_;
  w.angle_amplitude = 0.5 * (angle_hi_ - angle_lo_);
  w.energy_mean = sum_energy_ / duration_;
  w.energy_end = at.energy;
  w.dissipated_end = at.dissipated;
}

bool SpinWindows::add(double t, const StateVector<double>& y) {
  const Sample cur = sample_of(t, y);
  if (!have_prev_) {
    prev_ = swing_bottom_ = cur;
    have_prev_ = true;
    return false;
  }
  bool closed = false;
  if (!started_ && !have_first_base_ && !seen_down_) {
    seen_down_ = prev_.omega_X > 0 && cur.omega_X <= 0;
    swing_bottom_ = cur;
  } else if (prev_.omega_X <= 0 && cur.omega_X > 0) {
    // The turning point between the samples, every quantity interpolated linearly (the
    // configuration along the chart about the earlier sample).
    const double s = -prev_.omega_X / (cur.omega_X - prev_.omega_X);
    Sample c;
    c.t = prev_.t + s * (cur.t - prev_.t);
    c.X = retract(prev_.X, Vec9<double>(s * local_difference(prev_.X, cur.X)));
    c.X.quat.normalize();
    c.omega_X = 0;
    c.w = prev_.w + s * (cur.w - prev_.w);
    c.energy = prev_.energy + s * (cur.energy - prev_.energy);
    c.angle = spin_angle_of(c.X);
    c.dissipated = prev_.dissipated + s * (cur.dissipated - prev_.dissipated);
    if (!started_) {
      open(c, have_first_base_ ? first_base_ : swing_bottom_.X);
      started_ = true;
    } else {
      accumulate(prev_, c);
      ++periods_;
      if (duration_ >= min_duration_) {
        close(c);
        closed = true;
        open(c, last_.X_mean);
      }
    }
    accumulate(c, cur);
  } else if (started_) {
    accumulate(prev_, cur);
  } else if (std::abs(cur.omega_X) > std::abs(swing_bottom_.omega_X)) {
    swing_bottom_ = cur;
  }
  prev_ = cur;
  return closed;
}

}  // namespace softpinch::analysis
