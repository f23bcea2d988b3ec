// The softpinch command line as a user meets it: outputs, stop statuses, and bad input
// that exits non-zero with one clear line and writes nothing.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

struct CommandResult {
  int exit_code;
  std::string out;  // stdout and stderr together
};

CommandResult run(const std::string& args) {
  const std::string cmd = std::string(SOFTPINCH_EXE) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  CommandResult r{-1, ""};
  if (!pipe) return r;
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), pipe)) r.out += buf.data();
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "softpinch_test_cli" / name;
  fs::remove_all(d);
  return d;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(Cli, HelpOnEveryCommand) {
  for (const char* cmd : {"--help", "simulate --help", "desired-compression --help", "parameters --help"}) {
    const CommandResult r = run(cmd);
    EXPECT_EQ(r.exit_code, 0) << cmd;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << cmd << ": " << r.out;
  }
}

TEST(Cli, DesiredCompressionPrintsEq35) {
  const CommandResult r = run("desired-compression paper");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("F     = 2.227510807"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dx_d1 = 0.0027248919"), std::string::npos) << r.out;
}

TEST(Cli, SimulateWritesTrajectorySummaryAndPicture) {
  const fs::path dir = fresh_dir("paper");
  const CommandResult r = run("simulate paper --t-end 1 --dt-out 0.01 --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("status        held"), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(dir / "trajectory.csv"));
  ASSERT_TRUE(fs::exists(dir / "summary.json"));
  EXPECT_FALSE(fs::exists(dir / "trajectory.csv.partial"));
  std::ifstream csv(dir / "trajectory.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t,q11,q20,q21,", 0), 0u) << header;
  for (const char* col : {",spin_rate,", ",dx1,", ",dY,", ",f1,", ",lambda_Y1,", ",M_hat,", ",E,", ",D,",
                          ",paper_dP_W,", ",constraint_residual,", ",rim2_deg"})
    EXPECT_NE(header.find(col), std::string::npos) << col;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 101);  // t = 0, 0.01, ..., 1

  const nlohmann::json j = read_json(dir / "summary.json");
  for (const char* key : {"status", "t_end", "steps", "rhs_evaluations", "wall_seconds", "energy_initial",
                          "energy_final", "dissipated", "energy_identity_error", "max_energy_increase",
                          "max_constraint_residual", "max_rim_angle_deg", "desired_compression", "parameters",
                          "final"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key : {"q", "x", "quaternion", "v", "dx", "dY", "dZ", "M_hat", "spin_rate"})
    EXPECT_TRUE(j["final"].contains(key)) << key;
  EXPECT_EQ(j["status"], "held");
  EXPECT_EQ(j["t_end"].get<double>(), 1.0);
  EXPECT_EQ(j["final"]["v"].size(), 9u);
  EXPECT_EQ(j["parameters"]["k1"].get<double>(), 3e5);
  EXPECT_LT(j["energy_identity_error"].get<double>(), 1e-8);
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    EXPECT_TRUE(fs::exists(dir / "transients.png"));
  }
}

// Each failure of MODEL.md §4, caused by a scenario made for it, ends the run there.
class StopStatus : public ::testing::TestWithParam<const char*> {};

TEST_P(StopStatus, ScenarioStopsWithItsStatus) {
  const std::string status = GetParam();
  const fs::path dir = fresh_dir(status);
  const CommandResult r = run("simulate " + std::string(SOFTPINCH_TEST_SCENARIOS) + "/" + status + ".toml --t-end 3 --no-plot --out " +
                    dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = read_json(dir / "summary.json");
  EXPECT_EQ(j["status"], status);
  EXPECT_LT(j["t_end"].get<double>(), 3.0);
  // The run ends on the boundary, not past it.
  const double r1 = j["parameters"]["r1"], r2 = j["parameters"]["r2"];
  const double dx1 = j["final"]["dx"][0], dx2 = j["final"]["dx"][1];
  if (status == "contact_lost") {
    EXPECT_LT(std::min(dx1, dx2), 1e-9);
  } else if (status == "tip_crushed") {
    EXPECT_LT(std::min(r1 - dx1, r2 - dx2), 1e-9);
  } else if (status == "past_rim") {
    EXPECT_NEAR(j["max_rim_angle_deg"].get<double>(), 90.0, 1e-6);
  }
  EXPECT_TRUE(fs::exists(dir / "trajectory.csv"));
}

INSTANTIATE_TEST_SUITE_P(AllFailures, StopStatus,
                         ::testing::Values("contact_lost", "tip_crushed", "off_face", "past_rim"));

// Bad input: non-zero exit, one line naming the problem, and no output folder at all.
class BadInput : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

TEST_P(BadInput, ExitsNonZeroWithOneLineAndWritesNothing) {
  const auto [args, expected] = GetParam();
  const fs::path dir = fresh_dir("bad");
  const CommandResult r = run(std::string("simulate ") + args + " --out " + dir.string());
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find(expected), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_FALSE(fs::exists(dir)) << "wrote output for bad input: " << args;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadInput,
    ::testing::Values(std::pair{"paper --set k1=0", "k1 = 0: allowed is a finite number > 0"},
                      std::pair{"paper --set k1=stiff", "k1 = 'stiff'"},
                      std::pair{"paper --set kk=1", "unknown name 'kk'"},
                      std::pair{"paper --set dx1_0=0.01", "dx1_0 = 0.01"},
                      std::pair{"paper --set mean_Z0=0.02", "|Z_i| < d/2"},
                      std::pair{"paper --t-end -1", "--t-end -1: allowed is a finite number > 0"},
                      std::pair{"paper --dt-out 0", "--dt-out 0: allowed is a number > 0"},
                      std::pair{"paper --set dt_out=0", "dt_out = 0: allowed is a number > 0"},
                      std::pair{"nowhere", "scenario 'nowhere' not found"},
                      std::pair{"paper --set rot0_z=-0.15", "past the rim"}));

TEST(Cli, RerunsAreBitIdentical) {
  const fs::path a = fresh_dir("rerun_a"), b = fresh_dir("rerun_b");
  ASSERT_EQ(run("simulate paper --t-end 0.5 --no-plot --out " + a.string()).exit_code, 0);
  ASSERT_EQ(run("simulate paper --t-end 0.5 --no-plot --out " + b.string()).exit_code, 0);
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), {});
  };
  EXPECT_EQ(slurp(a / "trajectory.csv"), slurp(b / "trajectory.csv"));
  nlohmann::json ja = read_json(a / "summary.json"), jb = read_json(b / "summary.json");
  ja.erase("wall_seconds");
  jb.erase("wall_seconds");
  EXPECT_EQ(ja, jb);
}

}  // namespace
