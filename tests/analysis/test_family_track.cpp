// The family track of a simulation (analysis/family_track.hpp): a row per window with its
// member found and on the family, the energy above it positive, and the windows back to back.
#include <gtest/gtest.h>

#include "softpinch/analysis/balance.hpp"
#include "softpinch/analysis/family_track.hpp"
#include "softpinch/analysis/hopf.hpp"
#include "test_support.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::analysis;
using namespace softpinch::test;

TEST(FamilyTrack, RowsHaveTheirMembersOnTheFamily) {
  const Scenario sc;
  const Model m = with_spin_damping(sc.model, 0.0);
  SimulationOptions so;
  so.t_end = 30;
  so.dt_out = 0.005;
  std::vector<TrackRow> rows;
  const SimulationResult run = track_simulation(m, sc.y0, so, 5.0, [&](const TrackRow& r) { rows.push_back(r); });
  ASSERT_EQ(run.status, Status::held);
  ASSERT_GE(rows.size(), 4u);
  for (size_t i = 0; i < rows.size(); ++i) {
    const TrackRow& r = rows[i];
    ASSERT_TRUE(r.member.found) << r.member.message;
    EXPECT_LE(balance_residual(m, r.member.X), 1e-12);
    EXPECT_GT(r.energy_above, 0.0);
    EXPECT_GE(r.window.t_end - r.window.t_begin, 5.0);
    EXPECT_EQ(r.stride, r.window.periods);
    EXPECT_TRUE(r.spin.found);
    EXPECT_EQ(r.spin.eigenvalue, r.spin.eigenvalue_undamped);  // c_φ = 0
    if (i > 0) {
      EXPECT_EQ(r.window.t_begin, rows[i - 1].window.t_end);
    }
    // The object hangs below the contacts: the member's spin angle near −π/2.
    EXPECT_NEAR(r.coords.spin_angle, -1.5708, 0.01);
  }
  // The energy above the member falls: the swing decays while its member drifts.
  EXPECT_LT(rows.back().energy_above, rows.front().energy_above);
}

}  // namespace
