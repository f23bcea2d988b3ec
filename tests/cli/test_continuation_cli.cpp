// `softpinch continuation`: the files it writes and what they say, the Hopf curve, and its
// refusals (one line naming the option, the value and what is allowed; exit 2; nothing
// written).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch;
using namespace softpinch::test;

long count_lines(const fs::path& p) {
  const std::string text = softpinch::test::read_file(p);
  return std::count(text.begin(), text.end(), '\n');
}

TEST(ContinuationCli, BranchWithHopfPointAndCurve) {
  const fs::path dir = fresh_path("hopf");
  const auto r = run_command(kExe + " continuation paper --set c_phi=0 --param k=3e5:2e4 "
                                              "--solver nlopt --ds-max 0.05 --hopf-curve c_phi --out " +
                                              dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("hopf          k = "), std::string::npos) << r.out;
  std::ifstream in(dir / "branch.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["parameter"]["name"], "k");
  EXPECT_EQ(j["parameter"]["sets"], nlohmann::json::array({"k1", "k2"}));
  EXPECT_EQ(j["end"]["reason"], "reached_end");
  EXPECT_TRUE(j["non_finite"].empty());
  EXPECT_NE(j["start"]["starting_point"].get<std::string>().find("initial pose"), std::string::npos);
  ASSERT_EQ(j["special_points"].size(), 1u);
  const nlohmann::json& h = j["special_points"][0];
  EXPECT_EQ(h["type"], "hopf");
  EXPECT_LE(h["precision"].get<double>(), 1e-10);
  // The undamped branch's Hopf point (measured: k = 34968.189 N/m², f = 1.9262846 Hz, k_error
  // 0.11: the path-error control puts it on the converged path to that; at these steps
  // without it, 34964.071). It is located to 1e-10 relative in k and its frequency is a
  // smooth function of k, so both are
  // the same deterministic numbers up to rounding and the start's solver tolerance; 1e-6
  // relative leaves room for another libm or FMA, and is 1e5 times finer than the old
  // 1.5-2.5 Hz band.
  EXPECT_NEAR(h["k"].get<double>(), 34968.189, 1e-6 * 34968.189);
  EXPECT_NEAR(h["frequency_hz"].get<double>(), 1.9262846, 1e-6 * 1.9262846);
  EXPECT_TRUE(h["refined"].get<bool>());
  EXPECT_GT(h["k_error"].get<double>(), 0);
  EXPECT_LE(j["path_error"]["max_estimate"].get<double>(), j["path_error"]["tolerance"].get<double>());
  EXPECT_LE(j["checks"]["max_balance_residual"].get<double>(), 1e-10);
  EXPECT_EQ(j["checks"]["points_with_zero_check_failed"], 0);
  // One row per branch point (plus the header), ten eigenvalues each.
  const long points = j["points"].get<long>();
  EXPECT_EQ(count_lines(dir / "branch.csv"), points + 1);
  EXPECT_EQ(count_lines(dir / "branch_eigenvalues.csv"), 10 * points + 1);
  EXPECT_EQ(count_lines(dir / "special_points.csv"), 2);
  EXPECT_EQ(count_lines(dir / "hopf_curve.csv"), points + 1);
  // c_phi*(k) = 0, refined along the branch (Brent, 1e-8 relative): the branch at c_phi = 0
  // has its Hopf point there, so the two roots found apart, one of Re λ of the closed loop's
  // Jacobian and one of the pencil's spin mode at c_phi = 0, agree; the refined bracket closed.
  {
    std::ifstream zin(dir / "hopf_curve_zeros.csv");
    std::string header, row;
    std::getline(zin, header);
    std::getline(zin, row);
    EXPECT_EQ(header, "k,low,high,refined,iterations,re_low,re_high,k_error,located");
    std::vector<std::string> f;
    std::stringstream ss(row);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_EQ(f.size(), 9u) << row;
    EXPECT_EQ(f[3], "true") << row;
    EXPECT_EQ(f[8], "true") << row;
    // Its error covers the distance to the branch's own Hopf point, found apart.
    EXPECT_GE(std::stod(f[7]), std::abs(std::stod(f[0]) - h["k"].get<double>())) << row;
    const double root = std::stod(f[0]), low = std::stod(f[1]), high = std::stod(f[2]);
    EXPECT_LE(high - low, 1e-8 * root) << row;
    EXPECT_NEAR(root, h["k"].get<double>(), 1e-6 * root) << row;
  }
  EXPECT_TRUE(fs::exists(dir / "bifurcation.gp"));
  if (have_gnuplot()) {
    EXPECT_GT(fs::file_size(dir / "bifurcation.png"), 10000u);
    EXPECT_GT(fs::file_size(dir / "hopf_curve.png"), 10000u);
  }
  // Nothing staged is left behind.
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_NE(e.path().extension(), ".partial") << e.path();
}

// --at: the paper's X_d (found at its own c_phi) followed at c_phi = 0, started at the
// stored point polished; a point that is no equilibrium at START is refused, nothing written.
TEST(ContinuationCli, AtAStoredEquilibrium) {
  const fs::path eq = fresh_path("eq"), dir = fresh_path("at"), refused = fresh_path("at_refused");
  ASSERT_EQ(run("equilibrium paper --quiet --out " + eq.string()).exit_code, 0);
  const std::string at = (eq / "equilibrium.json").string();
  const auto r = run("continuation paper --set c_phi=0 --param k=3e5:2.5e5 --no-plot --quiet --at " + at + " --out " +
                     dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(r.out, "");
  const nlohmann::json j = read_json(dir / "branch.json"), e = read_json(eq / "equilibrium.json");
  EXPECT_NE(j["start"]["starting_point"].get<std::string>().find("the stored equilibrium " + at), std::string::npos);
  for (const char* key : {"q", "x", "quaternion"})
    for (size_t i = 0; i < e[key].size(); ++i)
      EXPECT_NEAR(j["start"]["state"][key][i].get<double>(), e[key][i].get<double>(), 1e-12) << key << i;
  const auto bad = run("continuation paper --param k=1e5:2e4 --no-plot --at " + at + " --out " + refused.string());
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_EQ(bad.out.rfind("softpinch: error: --at " + at + ": its point is not an equilibrium of the scenario at k = "
                          "1e+05: balance residual ", 0), 0u) << bad.out;
  EXPECT_FALSE(fs::exists(refused));
}

// The same stored point that is no equilibrium of the scenario: one kind of failure, one exit
// code (2) and one message from both commands that polish a stored point.
TEST(ContinuationCli, AStoredPointThatIsNoEquilibriumExitsTwoFromStabilityAndContinuation) {
  const fs::path f = fresh_dir("moved") / "moved.json";
  nlohmann::json j = read_json(std::string(SOFTPINCH_TEST_SCENARIOS) + "/paper_equilibrium.json");
  j["x"][1] = 0.05;
  std::ofstream(f) << j.dump();
  const std::string says = "softpinch: error: --at " + f.string() + ": its point is not an equilibrium of the scenario";
  const auto s = run("stability paper --quiet --at " + f.string() + " --out " + fresh_path("moved_s").string());
  const auto c = run("continuation paper --quiet --param k=3e5:2.9e5 --at " + f.string() + " --out " +
                     fresh_path("moved_c").string());
  for (const auto* r : {&s, &c}) {
    EXPECT_EQ(r->exit_code, 2) << r->out;
    EXPECT_EQ(r->out.rfind(says, 0), 0u) << r->out;
  }
}

// A branch's special point (branch.json#K) from its own k: the branch's controller keeps q(0)
// of its START, and the scenario's "desired" compressions follow k, so the point is refused
// with the settings that fix them as the branch started; with those, the branch runs.
TEST(ContinuationCli, ASpecialPointFromItsOwnKSaysHowToFollowIt) {
  const fs::path b = fresh_path("hopf_branch");
  ASSERT_EQ(run("continuation paper --set c_phi=0 --param k=3e5:2e4 --ds-max 0.05 --no-plot --quiet --out " + b.string())
                .exit_code,
            0);
  const nlohmann::json j = read_json(b / "branch.json");
  ASSERT_EQ(j["special_points"].size(), 1u);
  const std::string k = j["special_points"][0]["k"].dump();
  const std::string from = "continuation paper --set c_phi=0 --param k=" + k + ":3e4 --no-plot --quiet --at " +
                           (b / "branch.json").string() + "#1 --out " + fresh_path("from_special").string();
  const auto refused = run(from);
  EXPECT_EQ(refused.exit_code, 2) << refused.out;
  const std::string advice = "; here dx1_0 and dx2_0 are \"desired\" and follow k: fix them as the branch started with";
  const size_t at = refused.out.find(advice);
  ASSERT_NE(at, std::string::npos) << refused.out;
  EXPECT_NE(refused.out.find("its own controller, whose q(0) is that of its START k = 3e+05"), std::string::npos)
      << refused.out;
  const std::string sets = refused.out.substr(at + advice.size(), refused.out.rfind(')') - at - advice.size());
  EXPECT_NE(sets.find(" --set dx1_0=0.00"), std::string::npos) << sets;
  EXPECT_NE(sets.find(" --set dx2_0=0.00"), std::string::npos) << sets;
  const auto followed = run(from + sets);
  EXPECT_EQ(followed.exit_code, 0) << from + sets << ": " << followed.out;
}

TEST(ContinuationCli, RefusalsNameTheOptionAndWriteNothing) {
  const fs::path dir = fresh_path("bad");
  struct Case {
    std::string args, expect;
  };
  const Case cases[] = {
      {"--param stiffness=1:2", "--param = stiffness"},
      {"--param k=3e5", "expected START:STOP"},
      {"--param k=3e5:3e5", "START = STOP"},
      {"--param k=1e3:3e5", "START"},
      {"--param k=3e5:2e5 --ds 0", "--ds = 0"},
      {"--param k=3e5:2e5 --max-steps 0", "--max-steps = 0"},
      {"--param k=3e5:2e5 --path-tol -1e-6", "--path-tol = -1e-6: allowed is a finite number > 0"},
      {"--param k=3e5:2e5 --path-tol 0", "--path-tol = 0: allowed is a finite number > 0"},
      {"--param k=3e5:2e5 --observable speed", "--observable = speed"},
      {"--param k=3e5:2e5 --hopf-curve c1", "--hopf-curve c1"},
      {"--param k=3e5:2e5 --over somewhere", "needs --hopf-curve"},
      {"", "--param: missing"},
      {"--param k=3e5:2e5 --phase sideways", "--phase: sideways not in {family-normal,rolling}"},
      {"--param k=3e5:2e5 --phase-at end", "--phase-at: end not in {midpoint,previous}"},
      // A range that --max-steps steps of --ds-max cannot cover.
      {"--param k=3e5:2e4 --ds-max 0.01 --max-steps 10",
       "--param k=3e5:2e4 with --ds-max 0.01: at least 94 steps (|STOP - START|/|START| = 0.933 of scaled "
       "arclength, at most ds-max a step), more than --max-steps 10"},
      {"--param k=3e5:2e4 --max-steps 3", "with --ds-max 0.2 (the default): at least 5 steps"},
  };
  for (const Case& c : cases) {
    const auto r = run_command(kExe + " continuation paper " + c.args + " --out " + dir.string());
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << c.args << ": " << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << ": " << r.out;
    EXPECT_FALSE(fs::exists(dir / "branch.json")) << c.args;
  }
  // A setting that does not move X_d is computed (its start) but refused before writing.
  const auto r = run_command(kExe + " continuation paper --param c_phi=1e-3:0.1 --solver nlopt --out " +
                                              dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("does not enter the balance"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "branch.json"));
  const auto help = run_command(kExe + " continuation --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--param"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--hopf-curve"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--path-tol"), std::string::npos) << help.out;
}

}  // namespace
