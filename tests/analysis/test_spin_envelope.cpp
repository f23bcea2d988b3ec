// Envelope following on the return map (analysis/spin_envelope.hpp) against the direct
// simulation it stands for: the spin's rms and the member's growth rate along a 400 s run of
// the undamped paper pose, the energy identity of every integrated period, the saving, and the
// error falling with the tolerance; and the centred scenario's small, slow swing.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/analysis/hopf.hpp"
#include "softpinch/analysis/spin_envelope.hpp"
#include "test_support.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::analysis;
using namespace softpinch::test;

constexpr double kEnd = 400;

// The envelope's rms over [a, b] (its rows weighted by the time each stands for).
double envelope_rms(const std::vector<TrackRow>& rows, double a, double b) {
  double num = 0, den = 0;
  for (const TrackRow& r : rows) {
    const double ta = r.window.t_begin, tb = ta + static_cast<double>(r.stride) * r.window.period();
    const double lo = std::max(ta, a), hi = std::min(tb, b);
    if (hi > lo) {
      num += (hi - lo) * r.window.spin_rms * r.window.spin_rms;
      den += hi - lo;
    }
  }
  return den > 0 ? std::sqrt(num / den) : NAN;
}

struct Runs {
  std::vector<TrackRow> sim, env;
  EnvelopeResult result;
};

Runs runs(double tolerance, const PoseSpec& pose = PoseSpec{}) {
  const Scenario sc(Parameters{}, pose);
  const Model m = with_spin_damping(sc.model, 0.0);
  Runs r;
  SimulationOptions so;
  so.method = Method::dop853;
  so.t_end = kEnd;
  so.dt_out = 0.005;
  track_simulation(m, sc.y0, so, 50.0, [&](const TrackRow& row) { r.sim.push_back(row); });
  EnvelopeOptions eo;
  eo.t_end = kEnd;
  eo.tolerance = tolerance;
  r.result = follow_envelope(m, sc.y0, eo, [&](const TrackRow& row) { r.env.push_back(row); });
  return r;
}

TEST(SpinEnvelope, StandsForTheDirectSimulation) {
  const Runs r = runs(0.02);
  ASSERT_EQ(r.result.status, EnvelopeStatus::reached_end) << r.result.message;
  EXPECT_NEAR(r.result.t_end, kEnd, 1.0);
  ASSERT_GE(r.sim.size(), 6u);
  for (const TrackRow& w : r.sim) {
    const double rms = envelope_rms(r.env, w.window.t_begin, w.window.t_end);
    EXPECT_NEAR(rms / w.window.spin_rms, 1.0, 1e-2) << "window from " << w.window.t_begin;
  }
  // The member's growth rate at c_φ = 0 halves over the run; the envelope's follows it.
  const double re_sim = r.sim.back().spin.eigenvalue_undamped.real();
  double re_env = 0;
  for (const TrackRow& e : r.env)
    if (e.window.t_begin <= r.sim.back().window.t_end) re_env = e.spin.eigenvalue_undamped.real();
  EXPECT_LT(re_sim, 0.5 * r.sim.front().spin.eigenvalue_undamped.real());
  EXPECT_NEAR(re_env / re_sim, 1.0, 0.1);
  // Every integrated period keeps the energy identity; fewer periods integrated than covered.
  EXPECT_LE(r.result.max_energy_identity_error, 1e-12);
  EXPECT_LT(2 * r.result.periods_integrated, r.result.periods_covered);
}

// The centred scenario's swing is small (0.008 rad) and slow (10.4 s) under the fast contact
// modes of its start's transient, whose ripples on ω_X make the first return half a swing;
// extrapolating that slope once left the motion's track (five times the simulated rms). A slope
// whose period is not its healing period's is now integrated over, not extrapolated.
TEST(SpinEnvelope, FollowsTheCentredScenariosSmallSlowSwing) {
  PoseSpec centred;
  centred.mean_Z = 0.0;
  const Runs r = runs(0.02, centred);
  ASSERT_EQ(r.result.status, EnvelopeStatus::reached_end) << r.result.message;
  ASSERT_GE(r.sim.size(), 5u);
  for (const TrackRow& w : r.sim) {
    const double rms = envelope_rms(r.env, w.window.t_begin, w.window.t_end);
    EXPECT_NEAR(rms / w.window.spin_rms, 1.0, 1e-2) << "window from " << w.window.t_begin;
  }
}

TEST(SpinEnvelope, ErrorFallsWithTheTolerance) {
  const Runs coarse = runs(0.08), fine = runs(0.01);
  const double a = kEnd - 100, b = kEnd - 50;
  double sim = 0;
  for (const TrackRow& w : fine.sim)
    if (w.window.t_begin >= a && sim == 0) sim = w.window.spin_rms;
  ASSERT_GT(sim, 0.0);
  const double e_coarse = std::abs(envelope_rms(coarse.env, a, b) / sim - 1);
  const double e_fine = std::abs(envelope_rms(fine.env, a, b) / sim - 1);
  EXPECT_LT(e_fine, 1e-2);
  EXPECT_LT(fine.result.periods_covered, 2 * kEnd);
  EXPECT_GT(coarse.result.steps, 0);
  EXPECT_LE(e_fine, e_coarse + 2e-3);
  EXPECT_LT(coarse.result.periods_integrated, fine.result.periods_integrated);
}

}  // namespace
