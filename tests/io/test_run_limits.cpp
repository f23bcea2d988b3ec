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
}

}  // namespace
