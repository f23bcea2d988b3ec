// `softpinch orbit` as a user runs it: a small undamped swing writes its four files and says
// that no orbit closes, its refusals exit 2 with one line naming the option and write nothing.
#include <filesystem>

#include <gtest/gtest.h>

#include "cli_support.hpp"

namespace {

using namespace softpinch::test;
namespace fs = std::filesystem;

TEST(OrbitCli, ASmallUndampedSwingWritesItsFilesAndHasNoOrbit) {
  const fs::path dir = fresh_path("orbit");
  const CommandResult r = run("orbit paper --set c_phi=0 --amplitude 0.05 --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("no_orbit"), std::string::npos) << r.out;
  const nlohmann::json j = read_json(dir / "orbit.json");
  EXPECT_EQ(j["status"], "drifts");
  EXPECT_EQ(j["verdict"], "no_orbit");
  EXPECT_EQ(j["multipliers"].size(), 14u);
  EXPECT_EQ(data_rows(dir / "orbit_multipliers.csv"), 14);
  EXPECT_GE(data_rows(dir / "orbit.csv"), 20);
  EXPECT_LT(j["drift_per_period"]["energy"].get<double>(), 0.0);
  EXPECT_LT(j["drift_per_period_error"]["energy"].get<double>(),
            1e-3 * std::abs(j["drift_per_period"]["energy"].get<double>()));
  if (have_gnuplot()) {
    EXPECT_TRUE(fs::exists(dir / "orbit.png"));
  }
}

TEST(OrbitCli, RefusalsNameTheOptionAndWriteNothing) {
  for (const std::string bad : {"--amplitude 0", "--amplitude 2", "--amplitude abc", "--tolerance 1",
                                "--from-simulation -1", "--at nowhere.json --amplitude 0.1", "--at x.json",
                                "--from-simulation 5 --amplitude 0.1", "--set c_phi=-1", "--from-simulation 1e9"}) {
    const fs::path dir = fresh_path("refused");
    const CommandResult r = run("orbit paper " + bad + " --out " + dir.string() + " --quiet");
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.out;
    std::string named = bad.substr(0, bad.find(' '));
    if (named == "--set") named = "c_phi";
    if (bad == "--from-simulation 1e9") named = "--from-simulation";
    EXPECT_NE(r.out.find(named), std::string::npos) << bad << ": " << r.out;
    EXPECT_FALSE(fs::exists(dir)) << bad;
  }
}

}  // namespace
