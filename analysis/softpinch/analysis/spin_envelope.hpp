// The slow motion of the spin, by envelope following on the return map of the spin section
// (docs/spin_fate.md, "The long-time law"; Petzold, SIAM J. Numer. Anal. 18 (1981) 455,
// and Gear & Kevrekidis's projective integration, SIAM J. Sci. Comput. 24 (2003) 1091).
//
// The returns z_n = Pⁿ(z_0) (section_return.hpp) change slowly with n: the swing's amplitude
// and the member it swings about drift by a small amount per period. They are samples of a
// smooth quasi-envelope z(n) with dz/dn ≈ g(z) = P(z) − z, which is integrated in n with
// steps of H periods, each slope g a real period of the closed loop:
//   1. heal: z ← P^k(z) (k = heal_periods), so that the modes that die within a period
//      (the contacts', the fingers') are back on the slow manifold after an extrapolation;
//   2. slope: z_s = P(z), g = z_s − z, and the period T over it;
//   3. step: z ← z_s + H g + ½ H² g',  t ← t_s + H T + ½ H² T',
//      g' and T' the differences of this slope and the last over the periods between them
//      (a second-order Taylor step: the variable-step Adams–Bashforth 2 in n);
//   4. H = min(max_stride, growth · H, 2 tolerance ‖g‖ / ‖g'‖): the second-order term is at
//      most `tolerance` of the first, so the step's local error is O(tolerance²) of its
//      increment. The norm weighs angles in rad, positions in cm, velocities times T/2π.
// Every state stays on Σ (ω_X = 0 is linear in z) and satisfies the rolling constraints
// (ν is a free coordinate); the quaternion is normalised after each step. Each slope period
// is also a window of the family track (family_track.hpp), standing for the H + k + 1
// periods from it to the next.
#pragma once

#include <functional>
#include <string>

#include "softpinch/analysis/family_track.hpp"
#include "softpinch/analysis/section_return.hpp"

namespace softpinch::analysis {

struct EnvelopeOptions {
  double t_end = 1e4;        // [s]
  double tolerance = 0.02;   // the second-order term's share of a step's increment
  int heal_periods = 1;      // k
  long max_stride = 2000;    // largest H [periods]
  double growth = 2.0;       // largest growth of H per step
  long first_stride = 2;     // H of the first step (no g' yet)
  // The spin has stopped once a slope period's peak frame spin rate is below this [rad/s]
  // (what is left then is the rounding of a motion at rest, not a swing).
  double spin_floor = 1e-9;
  ReturnOptions ret;
  MemberOptions member;
};

enum class EnvelopeStatus { reached_end, spin_stopped, grasp_failed, no_return, step_failed };
std::string_view envelope_status_name(EnvelopeStatus s);

struct EnvelopeResult {
  EnvelopeStatus status = EnvelopeStatus::reached_end;
  std::string message;
  double t_end = 0;                  // time of the last return reached [s]
  StateVector<double> y_end = StateVector<double>::Zero();  // the state there, on Σ
  long periods_integrated = 0;       // periods actually integrated (heal and slope)
  long periods_covered = 0;          // periods the envelope stands for
  long steps = 0;                    // envelope steps
  long rhs_evaluations = 0;
  double max_energy_identity_error = 0;  // over the integrated periods [J]
};

// From Y0 (any state: the first return is reached by integration), to opt.t_end. SINK gets a
// row per slope period (its t the period's start). Throws Interrupted (stop_request.hpp).
EnvelopeResult follow_envelope(const Model& m, const StateVector<double>& y0, const EnvelopeOptions& opt,
                               const TrackSink& sink);

}  // namespace softpinch::analysis
