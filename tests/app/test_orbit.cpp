// `softpinch orbit` as a library call (app/orbit.hpp, orbit_files.hpp): the report of a small
// undamped swing is consistent with its own period (the energy lost is the period's
// dissipation, the rates are the changes over the period), its error estimate is small, and
// the start from a run and the checks of its inputs.
#include <cmath>

#include <gtest/gtest.h>

#include "softpinch/app/orbit.hpp"
#include "softpinch/io/scenario.hpp"
#include "test_files.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::app;

// The paper scenario undamped, with one option set.
OrbitRequest undamped(std::string OrbitRequest::*option, const std::string& value) {
  OrbitRequest req;
  req.sets = {"c_phi=0"};
  req.*option = value;
  req.quiet = true;
  return req;
}

TEST(Orbit, ASmallSwingsReportAgreesWithItsOwnPeriod) {
  const OrbitReport rep = orbit_run(undamped(&OrbitRequest::amplitude, "0.05"));
  ASSERT_EQ(rep.solve.status, analysis::OrbitStatus::drifts) << rep.solve.message;
  const nlohmann::json& j = rep.summary;
  EXPECT_EQ(j["verdict"], "no_orbit");
  EXPECT_NEAR(rep.swing, 0.05, 2e-3);
  ASSERT_TRUE(rep.member.found) << rep.member.message;
  EXPECT_GT(rep.energy_above, 0.0);
  // The period's samples: from the point to its return, the dissipation over it is the
  // energy lost (the energy identity over the period).
  ASSERT_GE(rep.period.size(), 20u);
  double t_return = 0, dissipated = 0;
  for (const auto& [t, y] : rep.period)
    if (std::abs(t - rep.solve.period) < 1e-9) {
      t_return = t;
      dissipated = y[StateIndex::dissipated] - rep.solve.point[StateIndex::dissipated];
    }
  EXPECT_NEAR(t_return, rep.solve.period, 1e-9);
  EXPECT_NEAR(j["drift_per_period"]["energy"].get<double>(), -dissipated, 1e-6 * dissipated);
  EXPECT_NEAR(j["drift_rate"]["Zc"].get<double>() * rep.solve.period, j["drift_per_period"]["Zc"].get<double>(), 1e-20);
  EXPECT_LT(rep.period_error, 1e-9);
  EXPECT_LT(rep.multiplier_error, 1e-6);
}

// At a loose tolerance the small swing's return closes to it (its drift, 5e-5 scaled, is below
// 1e-4), but its energy still falls every period by far more than that loss's error: no orbit.
TEST(Orbit, ALooseToleranceDoesNotMakeTheDriftAnOrbit) {
  OrbitRequest req = undamped(&OrbitRequest::amplitude, "0.05");
  req.tolerance = "1e-4";
  const OrbitReport rep = orbit_run(req);
  EXPECT_EQ(rep.solve.status, analysis::OrbitStatus::drifts) << rep.solve.message;
  EXPECT_EQ(rep.summary["verdict"], "no_orbit");
  EXPECT_LT(rep.summary["drift_per_period"]["energy"].get<double>(), 0.0);
  EXPECT_NE(rep.solve.message.find("no orbit"), std::string::npos) << rep.solve.message;
}

TEST(Orbit, StartsFromTheScenariosRunAtItsNextTurningPoint) {
  const OrbitReport rep = orbit_run(undamped(&OrbitRequest::from_simulation, "2"));
  EXPECT_NE(rep.start.find("t = 2 s"), std::string::npos) << rep.start;
  ASSERT_NE(rep.solve.status, analysis::OrbitStatus::failed) << rep.solve.message;
  EXPECT_EQ(rep.solve.point[StateIndex::nu + 4], 0.0);  // on Σ
  EXPECT_GT(rep.swing, 1.0);                            // the paper's swing is about 90°
}

TEST(Orbit, InputsAreCheckedBeforeAnyWork) {
  auto refused = [](OrbitRequest r) {
    try {
      orbit_inputs(r);
    } catch (const io::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  OrbitRequest r;
  r.amplitude = "-1";
  EXPECT_NE(refused(r).find("--amplitude"), std::string::npos);
  r = OrbitRequest{};
  r.at = "eq.json";
  EXPECT_NE(refused(r).find("no such file"), std::string::npos);
  r = OrbitRequest{};
  r.tolerance = "0";
  EXPECT_NE(refused(r).find("--tolerance"), std::string::npos);
  r = OrbitRequest{};
  r.from_simulation = "nan";
  EXPECT_NE(refused(r).find("--from-simulation"), std::string::npos);
}

}  // namespace
