// JSON outputs (io/json_output.hpp): non-finite numbers become named strings, listed; the
// record of what method = auto did.
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "command_support.hpp"
#include "test_files.hpp"
#include "softpinch/io/json_output.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch::test;
using namespace softpinch::io;

TEST(NonFinite, JsonNumbersBecomeNamedStrings) {
  nlohmann::json j = {{"a", 1.0},
                      {"b", std::numeric_limits<double>::quiet_NaN()},
                      {"c", {{"d/e", -std::numeric_limits<double>::infinity()}}},
                      {"f", {1.0, std::numeric_limits<double>::infinity()}}};
  const fs::path dir = fresh_dir("json");
  const std::vector<std::string> found = write_json_file(dir / "x.json", j);
  EXPECT_EQ(found, (std::vector<std::string>{"/b", "/c/d~1e", "/f/1"}));
  const nlohmann::json back = nlohmann::json::parse(read_file(dir / "x.json"));
  EXPECT_EQ(back["b"], "nan");
  EXPECT_EQ(back["c"]["d/e"], "-inf");
  EXPECT_EQ(back["f"][1], "inf");
  EXPECT_EQ(back["a"], 1.0);
  EXPECT_EQ(back["non_finite"], nlohmann::json(found));
  EXPECT_EQ(read_file(dir / "x.json").find("null"), std::string::npos);
}

}  // namespace

namespace softpinch::io {
namespace {

// method = auto's record: the methods that took steps in their fixed order, each one's
// steps, and the switches named by the method they go to.
TEST(MethodSwitches, NameTheMethodsThatTookSteps) {
  SimulationResult r;
  r.steps = 100;
  EXPECT_EQ(method_switches_json(r)["method_used"], "dopri5");
  r.stiff_steps = 60;
  r.ros34pw2_steps = 40;
  EXPECT_EQ(method_switches_json(r)["method_used"], "rodas4+ros34pw2");
  r.steps = 130;
  r.method_switches = 3;
  r.recorded_switches[0] = {0.5, AutoMethod::rodas4};
  r.recorded_switches[1] = {2.0, AutoMethod::ros34pw2};
  r.recorded_switches[2] = {3.0, AutoMethod::dopri5};
  const nlohmann::json j = method_switches_json(r);
  EXPECT_EQ(j["method_used"], "dopri5+rodas4+ros34pw2");
  EXPECT_EQ(j["stiff_steps"], 60);
  EXPECT_EQ(j["ros34pw2_steps"], 40);
  EXPECT_EQ(j["switch_count"], 3);
  ASSERT_EQ(j["switches"].size(), 3u);
  EXPECT_EQ(j["switches"][1]["t"], 2.0);
  EXPECT_EQ(j["switches"][1]["to"], "ros34pw2");
  EXPECT_EQ(j["switches"][2]["to"], "dopri5");
}

}  // namespace
}  // namespace softpinch::io
