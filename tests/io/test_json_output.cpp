// JSON outputs (io/json_output.hpp): non-finite numbers become named strings, listed.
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
