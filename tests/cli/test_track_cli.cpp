// `softpinch track` as a user runs it: a short run writes its three files and exits 0, its
// refusals exit 2 with one line naming the option and write nothing.
#include <filesystem>

#include <gtest/gtest.h>

#include "cli_support.hpp"

namespace {

using namespace softpinch::test;
namespace fs = std::filesystem;

TEST(TrackCli, ShortRunsWriteTheirFiles) {
  for (const std::string mode : {"--window 5", "--envelope"}) {
    const fs::path dir = fresh_path(mode == "--envelope" ? "envelope" : "simulation");
    const CommandResult r = run("track paper --set c_phi=0 --t-end 30 " + mode + " --out " + dir.string() + " --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.out;
    EXPECT_GE(data_rows(dir / "family_track.csv"), 3) << mode;
    const nlohmann::json j = read_json(dir / "track.json");
    EXPECT_EQ(j["method"], mode == "--envelope" ? "envelope" : "simulation");
    EXPECT_EQ(j["rows"].get<long>(), data_rows(dir / "family_track.csv"));
    EXPECT_GT(j["last"]["spin_rms"].get<double>(), 1.0);  // the undamped swing goes on
    if (have_gnuplot()) {
      EXPECT_TRUE(fs::exists(dir / "family_track.png"));
    }
  }
}

TEST(TrackCli, RefusalsNameTheOptionAndWriteNothing) {
  for (const std::string bad : {"--window 0", "--window abc", "--dt-out 1", "--tolerance 2", "--t-end -3",
                                "--set c_phi=-1", "--t-end 1e9"}) {
    const fs::path dir = fresh_path("refused");
    const CommandResult r = run("track paper " + bad + " --out " + dir.string() + " --quiet");
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.out;
    std::string named = bad.substr(0, bad.find(' '));
    if (named == "--set") named = "c_phi";
    if (bad == "--t-end 1e9") named = "--max-steps";  // the run's size, and the flag that raises it
    EXPECT_NE(r.out.find(named), std::string::npos) << bad << ": " << r.out;
    EXPECT_FALSE(fs::exists(dir)) << bad;
  }
}

}  // namespace
