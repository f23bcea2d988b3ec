// `softpinch simulate` as a library call (app/simulate.hpp), and the stability command's
// sweep option (app/stability.hpp), called directly, not through the executable:
// simulate_into's report is what summary.json says, and the scenario and sweep refusals name
// the option and the rule.
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_files.hpp"
#include "softpinch/app/simulate.hpp"
#include "softpinch/app/stability.hpp"
#include "softpinch/io/run_limits.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch;
using softpinch::test::fresh_path;

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// Numbers round-trip through the JSON file exactly (shortest round-trip text).
template <class V>
void expect_array(const nlohmann::json& j, const V& v, const std::string& what) {
  ASSERT_EQ(j.size(), static_cast<std::size_t>(v.size())) << what;
  for (int i = 0; i < static_cast<int>(v.size()); ++i) EXPECT_EQ(j[i].get<double>(), v[i]) << what << "[" << i << "]";
}

// A short run of the paper scenario (0.2 s, no picture) into a fresh folder: the report's run
// and final state are the ones written to summary.json, the trajectory's rows follow dt_out.
TEST(Simulate, ReportMatchesTheWrittenSummary) {
  const io::Scenario s = app::simulate_scenario("paper", {"c_phi=0"}, "0.2", "0.05", io::RunLimits{});
  EXPECT_EQ(s.sim.t_end, 0.2);
  EXPECT_EQ(s.params.c_phi, 0.0);
  const fs::path dir = fresh_path("run");
  app::SimulateOptions opt;
  opt.plot = false;
  opt.quiet = true;
  const app::SimulateReport r = app::simulate_into(s, dir, opt);
  EXPECT_EQ(r.dir, dir);
  EXPECT_EQ(r.run.status, Status::held);
  EXPECT_EQ(r.failure, "");
  EXPECT_FALSE(r.plot.has_value());
  EXPECT_EQ(r.run.t_end, 0.2);
  ASSERT_TRUE(fs::exists(dir / "summary.json"));
  ASSERT_TRUE(fs::exists(dir / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(dir / "transients.png"));
  for (const auto& f : fs::directory_iterator(dir)) EXPECT_NE(f.path().extension(), ".partial") << f.path();

  const nlohmann::json j = read_json(dir / "summary.json");
  EXPECT_EQ(j["scenario"], "paper");
  EXPECT_EQ(j["overrides"].size(), 3u);  // c_phi, then t_end and dt_out from the options
  EXPECT_EQ(j["status"], std::string(status_name(r.run.status)));
  EXPECT_EQ(j["failed_check"], "none");
  EXPECT_EQ(j["t_end"].get<double>(), r.run.t_end);
  EXPECT_EQ(j["steps"].get<long>(), r.run.steps);
  EXPECT_EQ(j["rejected_steps"].get<long>(), r.run.rejected_steps);
  EXPECT_EQ(j["rhs_evaluations"].get<long>(), r.run.rhs_evaluations);
  EXPECT_EQ(j["energy_initial"].get<double>(), r.run.energy_initial);
  EXPECT_EQ(j["energy_final"].get<double>(), r.run.energy_final);
  EXPECT_EQ(j["dissipated"].get<double>(), r.run.dissipated);
  EXPECT_EQ(j["energy_identity_error"].get<double>(), r.run.energy_identity_error);
  EXPECT_EQ(j["desired_compression"][0].get<double>(), r.dxd.dx1);
  EXPECT_EQ(j["desired_compression"][1].get<double>(), r.dxd.dx2);
  EXPECT_EQ(j["desired_force"].get<double>(), r.dxd.F);
  const nlohmann::json& f = j["final"];
  expect_array(f["q"], r.final_state.q, "q");
  expect_array(f["x"], r.final_state.x, "x");
  expect_array(f["quaternion"], r.final_state.quat, "quaternion");
  EXPECT_EQ(f["dx"][0].get<double>(), r.final_state.dx1);
  EXPECT_EQ(f["dx"][1].get<double>(), r.final_state.dx2);
  EXPECT_EQ(f["M_hat"].get<double>(), r.final_state.M_hat);
  EXPECT_EQ(f["spin_rate"].get<double>(), r.final_state.spin_rate);
  EXPECT_EQ(f["energy"].get<double>(), r.final_state.energy);
  // The run is physical: the energy identity holds to the integrator's tolerance and the
  // energy falls (the controller and the tips dissipate).
  EXPECT_LT(r.run.energy_identity_error, 1e-6 * std::abs(r.run.energy_initial));
  EXPECT_LE(r.run.energy_final, r.run.energy_initial);
  EXPECT_GE(r.run.dissipated, 0);
  // t = 0, 0.05, ..., 0.2: five rows under the header.
  std::ifstream csv(dir / "trajectory.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 1 + 5);
}

// The error text of CALL, or "" when it throws nothing.
template <class F>
std::string scenario_error(F&& call) {
  try {
    call();
  } catch (const io::ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(Simulate, OptionsAreCheckedNamingTheOption) {
  const std::string m = scenario_error([] { app::simulate_scenario("paper", {}, "-1", "", io::RunLimits{}); });
  EXPECT_EQ(m, "--t-end -1: allowed is a finite number > 0");
  const std::string set = scenario_error([] { app::resolve_scenario("paper", {"k9=1"}); });
  EXPECT_NE(set.find("k9"), std::string::npos) << set;
  EXPECT_NE(set.find("unknown name"), std::string::npos) << set;
}

// Each refusal of parse_sweep names --sweep and the text, and says the rule.
TEST(StabilitySweep, RefusalsNameTheOptionAndTheRule) {
  const io::Scenario s = app::resolve_scenario("paper", {});
  const std::string grammar = "; allowed is NAME=START:STOP:N[:log] with 1 <= N <= " +
                              std::to_string(app::kMaxSweepValues) + " (log needs 0 < START, STOP)";
  struct Case {
    std::string spec, message;
  };
  const std::vector<Case> cases = {
      {"c_phi", "--sweep c_phi: no '='" + grammar},
      {"c_phi=0:1", "--sweep c_phi=0:1: expected 3 or 4 fields after '='" + grammar},
      {"c_phi=a:1:3", "--sweep c_phi=a:1:3: START 'a' is not a finite number" + grammar},
      {"c_phi=0:inf:3", "--sweep c_phi=0:inf:3: STOP 'inf' is not a finite number" + grammar},
      {"c_phi=0:1:2.5", "--sweep c_phi=0:1:2.5: N '2.5' is not a whole number" + grammar},
      {"c_phi=0:1:0", "--sweep c_phi=0:1:0: N = 0" + grammar},
      {"c_phi=0:1:3:lin", "--sweep c_phi=0:1:3:lin: the fourth field 'lin' is not 'log'" + grammar},
      {"c_phi=0:1:3:log", "--sweep c_phi=0:1:3:log: log spacing needs START, STOP > 0" + grammar},
  };
  for (const Case& c : cases) {
    const std::string m = scenario_error([&] { app::parse_sweep(c.spec, s); });
    EXPECT_EQ(m, c.message) << c.spec;
  }
  // A setting that moves X_d: refused with the list of those that may be swept.
  const std::string k = scenario_error([&] { app::parse_sweep("k1=1e5:3e5:3", s); });
  std::string allowed;
  for (const std::string& n : app::sweepable_settings()) allowed += (allowed.empty() ? "" : ", ") + n;
  EXPECT_EQ(k, "--sweep k1=1e5:3e5:3: 'k1' cannot be swept at a fixed equilibrium; allowed are " + allowed);
  // Those are the dampings and inertias (V has none of them), in the parameter table's order.
  EXPECT_EQ(allowed, "I_YY11, I_XX21, I_YY21, c_delta1, c_delta2, I_XX, I_YY, I_ZZ, c_phi, c1, c20, c2");
  // A value out of the setting's bounds: which value, and the setting's own rule.
  const std::string v = scenario_error([&] { app::parse_sweep("c_phi=1:-1:3", s); });
  EXPECT_EQ(v.rfind("--sweep c_phi=1:-1:3: value 3 of 3, ", 0), 0u) << v;
  EXPECT_NE(v.find(">= 0"), std::string::npos) << v;
  // A good one: the values it will use.
  const app::Sweep sw = app::parse_sweep("c_phi=0:1e-3:3", s);
  EXPECT_EQ(sw.name, "c_phi");
  EXPECT_EQ(sw.count, 3);
  EXPECT_FALSE(sw.log);
  EXPECT_EQ(sw.value(0), 0.0);
  EXPECT_EQ(sw.value(2), 1e-3);
  // A log range whose ratio overflows a double (1e310) is taken through the logarithms.
  const app::Sweep wide = app::parse_sweep("c_phi=1e-300:1e10:3:log", s);
  EXPECT_EQ(wide.value(0), 1e-300);
  EXPECT_NEAR(std::log10(wide.value(1)), -145.0, 1e-12);
  EXPECT_EQ(wide.value(2), 1e10);
  // Where the ratio is finite the values are those of START · ratio^(k/(N−1)), as before.
  const app::Sweep usual = app::parse_sweep("c_phi=1e-5:1e-2:31:log", s);
  for (int k = 0; k < 31; ++k) EXPECT_EQ(usual.value(k), 1e-5 * std::pow(1e-2 / 1e-5, k / 30.0)) << k;
}

}  // namespace
