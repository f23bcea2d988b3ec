// Run limits (io/run_limits.hpp): runs without a bound on rows or steps are refused,
// naming the value and the flag that lifts the limit.
#include <string>

#include <gtest/gtest.h>

#include "softpinch/io/run_limits.hpp"
#include "softpinch/io/scenario.hpp"

namespace {

using namespace softpinch::io;

TEST(RunLimits, UnboundedRunsAreRefusedNamingTheFlag) {
  softpinch::SimulationOptions sim;
  const RunLimits limits;
  EXPECT_NO_THROW(check_run_limits(sim, run_inputs_as_settings(sim), true, limits));
  auto message = [&](const softpinch::SimulationOptions& o, bool rows) {
    try {
      check_run_limits(o, run_inputs_as_settings(o), rows, limits);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  softpinch::SimulationOptions o = sim;
  o.dt_out = 1e-300;
  EXPECT_NE(message(o, true).find("dt_out = 1e-300"), std::string::npos) << message(o, true);
  EXPECT_NE(message(o, true).find("--max-rows"), std::string::npos);
  EXPECT_EQ(message(o, false), "");  // samples that are not written cost nothing to the disk
  o = sim;
  o.t_end = 1e12;
  EXPECT_NE(message(o, false).find("--max-steps"), std::string::npos) << message(o, false);
  o = sim;
  o.method = softpinch::Method::rk4;
  o.dt_fixed = 1e-300;
  EXPECT_NE(message(o, false).find("dt = 1e-300"), std::string::npos) << message(o, false);
  EXPECT_THROW(parse_limit("--max-rows", "0"), ScenarioError);
  EXPECT_EQ(parse_limit("--max-rows", "1e7"), 1e7);
  // A limit is only compared: 1e308 (beyond a 64-bit count) is a whole number >= 1 too.
  EXPECT_EQ(parse_limit("--max-samples", "1e308"), 1e308);
  for (const char* bad : {"1e999", "inf", "2.5", "nan"}) {
    try {
      parse_limit("--max-samples", bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(std::string(e.what()), std::string("--max-samples ") + bad +
                                           ": allowed is a finite whole number >= 1 (1e308 is the largest)");
    }
  }
}

// The stable step bounds an explicit run (check_stable_steps): dopri5 at c_phi = 1e5 is
// refused, naming the method, its stable step and the methods that run it; auto passes.
TEST(RunLimits, AStiffRunOfAnExplicitMethodIsRefusedNamingTheMethodsThatRunIt) {
  Scenario s = load_scenario("paper");
  apply_setting(s, "c_phi=1e5");
  apply_setting(s, "t_end=10");
  const RunLimits limits;
  EXPECT_NO_THROW(check_run_cost(s, s.sim, run_inputs_as_settings(s.sim), false, limits));  // auto
  for (const char* method : {"dopri5", "dop853"}) {
    apply_setting(s, std::string("method=") + method);
    try {
      check_run_cost(s, s.sim, run_inputs_as_settings(s.sim), false, limits);
      ADD_FAILURE() << method << " at c_phi = 1e5 was not refused";
    } catch (const ScenarioError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("method = \"" + std::string(method) + "\""), std::string::npos) << m;
      EXPECT_NE(m.find("the run is stiff"), std::string::npos) << m;
      EXPECT_NE(m.find("\"auto\""), std::string::npos) << m;
      EXPECT_NE(m.find("--max-steps"), std::string::npos) << m;
    }
  }
  // The paper's own c_phi: dopri5's steps are held by accuracy, well under the limit.
  apply_setting(s, "c_phi=1e-3");
  EXPECT_NO_THROW(check_run_cost(s, s.sim, run_inputs_as_settings(s.sim), false, limits));
  // A higher limit lets the stiff run go.
  apply_setting(s, "c_phi=1e5");
  RunLimits high;
  high.max_steps = 1e15;
  EXPECT_NO_THROW(check_run_cost(s, s.sim, run_inputs_as_settings(s.sim), false, high));
}

}  // namespace
