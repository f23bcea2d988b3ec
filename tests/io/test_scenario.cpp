// Scenarios: the shipped files, every kind of bad input, and the settings' table.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_files.hpp"
#include "softpinch/io/json_output.hpp"
#include "softpinch/io/scenario.hpp"
#include "softpinch/io/scenario_toml.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::io;

// TEXT as NAME in the running test's own folder (tests run side by side under ctest -j).
std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto dir = test::test_root();
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}

// The file load_error writes.
std::string case_file() { return (test::test_root() / "case.toml").string(); }

// The error text of loading `text` as a scenario file (empty when it loads and validates).
std::string load_error(const std::string& text) {
  try {
    Scenario s = load_scenario(write_temp("case.toml", text).string());
    validate_scenario(s);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

std::string set_error(const std::string& assignment) {
  try {
    Scenario s = load_scenario("paper");
    apply_setting(s, assignment);
    validate_scenario(s);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, PaperFileHoldsTheModelDefaults) {
  const Scenario s = load_scenario("paper");
  const Parameters defaults;
  for (const ParameterInfo& info : parameter_table())
    EXPECT_EQ(s.params.*info.member, defaults.*info.member) << info.name;
  EXPECT_FALSE(s.params.gravity_compensation);
  EXPECT_TRUE(std::isnan(s.pose.dx1));  // "desired"
  EXPECT_EQ(s.pose.mean_Z, -5e-3);
  EXPECT_EQ(s.pose.dY, -2.2e-3);
  EXPECT_EQ(s.pose.dZ, -3.491e-4);
  EXPECT_EQ(s.sim.t_end, 6.0);
}

// The paper and centred scenarios are the core's defaults (Parameters{}, PoseSpec{},
// SimulationOptions{}) and the same with mean_Z = 0: what the analysis tests build from the
// core alone (analysis/test_equilibrium.cpp, test_ipopt_threads.cpp).
TEST(Scenario, PaperAndCentredAreTheCoreDefaults) {
  const PoseSpec spec;
  const SimulationOptions sim;
  for (const char* name : {"paper", "centred"}) {
    SCOPED_TRACE(name);
    const Scenario s = load_scenario(name);
    const Parameters defaults;
    for (const ParameterInfo& info : parameter_table())
      EXPECT_EQ(s.params.*info.member, defaults.*info.member) << info.name;
    EXPECT_EQ(s.params.gravity_compensation, defaults.gravity_compensation);
    EXPECT_TRUE(s.velocity.at_rest());  // the zero velocities the analysis tests start from
    const PoseSpec& r = s.pose;
    EXPECT_EQ(r.rot0, spec.rot0);
    EXPECT_TRUE(std::isnan(r.dx1) && std::isnan(r.dx2));  // "desired", as PoseSpec{}
    EXPECT_EQ(r.dY, spec.dY);
    EXPECT_EQ(r.dZ, spec.dZ);
    EXPECT_EQ(r.mean_Y, spec.mean_Y);
    EXPECT_EQ(r.mean_Z, std::string(name) == "paper" ? spec.mean_Z : 0.0);
    EXPECT_EQ(s.sim.t_end, sim.t_end);
    EXPECT_EQ(s.sim.method, sim.method);
    EXPECT_EQ(s.sim.control.rtol, sim.control.rtol);
    EXPECT_EQ(s.sim.control.atol, sim.control.atol);
    EXPECT_EQ(s.sim.control.h_max, sim.control.h_max);
  }
}

TEST(Scenario, PaperFileListsEverySetting) {
  std::ifstream in(scenario_directory() / "paper.toml");
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  for (const Setting& st : settings())
    EXPECT_NE(text.find("\n" + std::string(st.name) + " "), std::string::npos) << st.name;
}

TEST(Scenario, CentredExtendsPaperWithCentredContacts) {
  const Scenario paper = load_scenario("paper");
  const Scenario centred = load_scenario("centred");
  EXPECT_EQ(centred.pose.mean_Z, 0.0);
  EXPECT_EQ(centred.params.k1, paper.params.k1);
  EXPECT_EQ(centred.pose.dY, paper.pose.dY);
  EXPECT_EQ(centred.name, "centred");
}

TEST(Scenario, SetOverridesAndIsRecorded) {
  Scenario s = load_scenario("paper");
  apply_setting(s, "c_phi=0");
  apply_setting(s, "k1=2.5e5");
  apply_setting(s, "dx1_0=0.002");
  apply_setting(s, "gravity_compensation=true");
  apply_setting(s, "method=rk4");
  EXPECT_EQ(s.params.c_phi, 0.0);
  EXPECT_EQ(s.params.k1, 2.5e5);
  EXPECT_EQ(s.pose.dx1, 0.002);
  EXPECT_TRUE(s.params.gravity_compensation);
  EXPECT_EQ(s.sim.method, Method::rk4);
  EXPECT_EQ(s.overrides.size(), 5u);
  EXPECT_NO_THROW(validate_scenario(s));
}

TEST(Scenario, ParametersJsonHasEverySettingWithResolvedCompressions) {
  const Scenario s = load_scenario("paper");
  const nlohmann::json j = parameters_json(s);
  for (const Setting& st : settings()) EXPECT_TRUE(j.contains(std::string(st.name))) << st.name;
  EXPECT_GT(j["dx1_0"].get<double>(), 2.7e-3);
  EXPECT_LT(j["dx1_0"].get<double>(), 2.75e-3);
}

// Each error names the key and the value and says what is allowed.
void expect_clear(const std::string& msg, const std::string& key, const std::string& value,
                  const std::string& allowed) {
  EXPECT_NE(msg.find(key), std::string::npos) << msg;
  EXPECT_NE(msg.find(value), std::string::npos) << msg;
  EXPECT_NE(msg.find(allowed), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
}

TEST(ScenarioErrors, UnknownKey) {
  expect_clear(load_error("[tips]\nk3 = 1.0\n"), "k3", "[tips]", "unknown key");
}

TEST(ScenarioErrors, KeyInTheWrongTable) {
  expect_clear(load_error("[object]\nk1 = 1.0\n"), "k1", "[object]", "belongs in [tips]");
}

TEST(ScenarioErrors, UnknownTable) {
  expect_clear(load_error("[fingers]\nl11 = 1.0\n"), "fingers", "[fingers]", "allowed are");
}

TEST(ScenarioErrors, KeyOutsideATable) {
  expect_clear(load_error("k1 = 1.0\n"), "k1", "outside a table", "belongs in [tips]");
}

TEST(ScenarioErrors, WrongType) {
  expect_clear(load_error("[tips]\nk1 = \"stiff\"\n"), "k1", "\"stiff\"", "a finite number > 0");
  expect_clear(load_error("[controller]\ngravity_compensation = 1\n"), "gravity_compensation", "1", "true or false");
  expect_clear(load_error("[simulation]\nmethod = \"euler\"\n"), "method", "euler", "dopri5, dop853, rk4");
}

TEST(ScenarioErrors, OutOfRange) {
  // The whole message, the file by its name: "0" alone would be found in "> 0".
  EXPECT_EQ(load_error("[tips]\nk1 = 0.0\n"), "case.toml: k1 = 0: allowed is a finite number > 0");
  expect_clear(load_error("[tips]\nk2 = -3e5\n"), "k2", "-3e+05", "> 0");
  expect_clear(load_error("[object]\nc_phi = -0.001\n"), "c_phi", "-0.001", ">= 0");
  EXPECT_EQ(load_error("[simulation]\nt_end = 0\n"), "case.toml: t_end = 0: allowed is a finite number > 0");
  expect_clear(load_error("[pose]\ndx1_0 = 0.01\n"), "dx1_0", "0.01", "dx1_0 < r1");
  expect_clear(load_error("[pose]\ndx2_0 = 0.02\n"), "dx2_0", "0.02", "dx2_0 < r2");
}

TEST(ScenarioErrors, SyntaxErrorGivesFileLineAndColumn) {
  const std::string msg = load_error("[tips]\nk1 = = 3\n");
  EXPECT_EQ(msg.rfind(case_file() + ":2:", 0), 0u) << msg;
}

TEST(ScenarioErrors, MissingScenario) {
  std::string msg;
  try {
    load_scenario("no_such_scenario");
  } catch (const ScenarioError& e) {
    msg = e.what();
  }
  expect_clear(msg, "no_such_scenario", "not found", "paper");
  EXPECT_NE(msg.find("centred"), std::string::npos);
}

// A TOML value (a study's [set]) is read as the scenario file reads it: the kinds must match.
TEST(Scenario, ATomlSettingIsReadAsTheFileReadsIt) {
  const toml::table t = toml::parse("k1 = 3e5\nmethod = \"auto\"\ndx1_0 = \"desired\"\ngravity_compensation = false\n"
                                    "k2 = \"3e5\"\nq = \"true\"\n");
  Scenario s = load_scenario("paper");
  apply_toml_setting(s, "k1", *t.get("k1"), "[set] ");
  apply_toml_setting(s, "method", *t.get("method"), "[set] ");
  apply_toml_setting(s, "dx1_0", *t.get("dx1_0"), "[set] ");
  apply_toml_setting(s, "gravity_compensation", *t.get("gravity_compensation"), "[set] ");
  EXPECT_EQ(s.params.k1, 3e5);
  EXPECT_FALSE(s.params.gravity_compensation);
  const std::vector<std::string> recorded(s.overrides.end() - 4, s.overrides.end());
  EXPECT_EQ(recorded, (std::vector<std::string>{"k1=3e+05", "method=auto", "dx1_0=desired", "gravity_compensation=false"}));
  auto message = [&](const char* name, const char* key) {
    try {
      apply_toml_setting(s, name, *t.get(key), "[set] ");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("k2", "k2"), "[set] k2 = \"3e5\": allowed is a finite number > 0");
  EXPECT_EQ(message("gravity_compensation", "q"), "[set] gravity_compensation = \"true\": allowed is true or false");
  EXPECT_EQ(message("k9", "k1"), "[set] unknown name 'k9'; `softpinch parameters` lists them");
}

TEST(ScenarioErrors, BadSetAssignments) {
  expect_clear(set_error("k1"), "k1", "--set", "NAME=VALUE");
  expect_clear(set_error("k9=1"), "k9", "unknown name", "softpinch parameters");
  expect_clear(set_error("k1=abc"), "k1", "'abc'", "a finite number > 0");
  expect_clear(set_error("k1=1e5x"), "k1", "'1e5x'", "a finite number > 0");
  EXPECT_EQ(set_error("k1=-1"), "--set k1 = -1: allowed is a finite number > 0");
  EXPECT_EQ(set_error("k1=nan"), "--set k1 = nan: allowed is a finite number > 0");
  expect_clear(set_error("method=euler"), "method", "euler", "dopri5, dop853, rk4");
  expect_clear(set_error("gravity_compensation=yes"), "gravity_compensation", "yes", "true or false");
  expect_clear(set_error("dx1_0=0.011"), "dx1_0", "0.011", "dx1_0 < r1");
  expect_clear(set_error("dt_out=7"), "dt_out", "7", "dt_out <= t_end");
  EXPECT_EQ(set_error("dx1_0=desired"), "");
}

TEST(ScenarioErrors, ExtendsCycleIsReported) {
  const auto a = write_temp("a.toml", "extends = \"b\"\n");
  const auto b = write_temp("b.toml", "extends = \"a\"\n");
  std::string msg;
  try {
    load_scenario(a.string());
  } catch (const ScenarioError& e) {
    msg = e.what();
  }
  // The file where the chain was cut (a, b, a, ... : b after nine links), the key, the reason.
  EXPECT_EQ(msg, b.string() + ": 'extends' chain is too deep (a cycle?)");
}

}  // namespace
