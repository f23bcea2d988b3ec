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

// From a stored run's final state (its summary.json: configuration and velocities); an
// equilibrium file without --amplitude is refused, as it has no motion to start from.
TEST(OrbitCli, StartsFromAStoredRunsFinalState) {
  const fs::path run_dir = fresh_path("orbit_run");
  ASSERT_EQ(run("simulate paper --set c_phi=0 --t-end 3 --no-plot --quiet --out " + run_dir.string()).exit_code, 0);
  const fs::path dir = fresh_path("orbit_from_run");
  const CommandResult r =
      run("orbit paper --set c_phi=0 --at " + (run_dir / "summary.json").string() + " --no-plot --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = read_json(dir / "orbit.json");
  EXPECT_NE(j["start"].get<std::string>().find("the final state of the run"), std::string::npos) << j["start"];
  EXPECT_GT(j["swing"].get<double>(), 1.0);  // the paper's swing, about 90°, 3 s in
  const CommandResult eq = run("orbit paper --at " + std::string(SOFTPINCH_TEST_SCENARIOS) +
                               "/paper_equilibrium.json --quiet --out " + fresh_path("orbit_eq").string());
  EXPECT_EQ(eq.exit_code, 2) << eq.out;
  EXPECT_NE(eq.out.find("without --amplitude"), std::string::npos) << eq.out;
}

TEST(OrbitCli, RefusalsNameTheOptionAndWriteNothing) {
  for (const std::string bad : {"--amplitude 0", "--amplitude 2", "--amplitude abc", "--tolerance 1",
                                "--from-simulation -1", "--at nowhere.json --amplitude 0.1", "--at nowhere.json",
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
