// A motion cut into windows of whole spin periods, and its averages over each window
// (docs/spin_fate.md, "Windows").
//
// A spin period ends at an upward zero crossing of the body spin rate ω_X = ν₅ (the turning
// point of the swing, located by linear interpolation between samples: at a zero crossing
// of a smooth oscillation the error is third order in the sample spacing). A window is the
// first whole number of periods lasting at least `min_duration`. Over a window, with the
// trapezoidal rule on the samples (spectrally accurate for periodic integrands over whole
// periods):
//   X̄ = B ⊞ mean(B ⊟ X(t)),  B the chart base (the previous window's X̄; for the first, the
//   one set_base gave, or else the sample of largest |ω_X| since the first downward
//   crossing, the bottom of a swing: the first window then opens at the next upward one),
//   spin_rms = sqrt(mean(w²)), w = e_xᵀω_s the frame spin rate,
//   energy_mean = mean(E),
// and, over the samples, spin_peak = max |w| and the spin angle's half range about X̄.
#pragma once

#include "softpinch/closed_loop.hpp"

namespace softpinch::analysis {

struct WindowStats {
  double t_begin = 0, t_end = 0;  // [s]
  int periods = 0;
  Configuration<double> X_mean;
  double spin_rms = 0, spin_peak = 0;  // frame spin rate [rad/s]
  double angle_amplitude = 0;          // half the range of the spin angle [rad]
  double energy_mean = 0;              // [J]
  double energy_end = 0;               // E at the window's last sample [J]
  double dissipated_end = 0;           // ∫D dt at the window's last sample [J]
  double period() const { return periods > 0 ? (t_end - t_begin) / periods : 0; }
};

class SpinWindows {
 public:
  SpinWindows(const Model& m, double min_duration);

  // One sample of the motion, in time order. True when it closed a window (last() has it).
  bool add(double t, const StateVector<double>& y);
  const WindowStats& last() const { return last_; }
  bool started() const { return started_; }
  // The chart base of the first window (by default the bottom of the first swing).
  void set_base(const Configuration<double>& X) { first_base_ = X; have_first_base_ = true; }

 private:
  struct Sample {
    double t = 0, omega_X = 0, w = 0, energy = 0, angle = 0, dissipated = 0;
    Configuration<double> X;
  };
  Sample sample_of(double t, const StateVector<double>& y);
  void open(const Sample& at, const Configuration<double>& base);
  void accumulate(const Sample& a, const Sample& b);
  void close(const Sample& at);

  const Model* model_;
  double min_duration_;
  Workspace<double> ws_;
  bool have_prev_ = false, started_ = false, have_first_base_ = false, seen_down_ = false;
  Configuration<double> first_base_;
  Sample prev_, swing_bottom_;
  // The open window.
  Configuration<double> base_;
  double t_begin_ = 0, duration_ = 0, base_angle_ = 0;
  int periods_ = 0;
  Vec9<double> sum_delta_ = Vec9<double>::Zero();
  double sum_w2_ = 0, sum_energy_ = 0, peak_ = 0, angle_lo_ = 0, angle_hi_ = 0;
  WindowStats last_;
};

}  // namespace softpinch::analysis
