// `softpinch stability --hopf c_phi`: the paper's Hopf point as the library locates it, and
// the refusal of other parameters.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "paper_equilibrium.hpp"
#include "softpinch/analysis/hopf.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch;
using namespace softpinch::test;
using namespace softpinch::analysis;

// ---- The command line ------------------------------------------------------------------------

const std::string kAt = "--at " + std::string(SOFTPINCH_TEST_SCENARIOS) + "/paper_equilibrium.json";

TEST(HopfCli, StabilityLocatesThePaperHopfPoint) {
  const fs::path dir = fresh_dir("cli");
  const CommandResult r = run_command(kExe + " stability paper " + kAt + " --hopf c_phi --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("hopf c_phi    c_phi* = "), std::string::npos) << r.out;
  std::ifstream in(dir / "stability.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_TRUE(j.contains("hopf"));
  const nlohmann::json& h = j["hopf"];
  EXPECT_EQ(h["parameter"], "c_phi");
  EXPECT_EQ(h["status"], "located");
  // The paper's Hopf point at the stored equilibrium (measured: c_phi* = 4.5645209e-8 N m s,
  // the spin mode at 2.0084346 Hz). Located to 1e-12 relative by the same deterministic
  // code each run; 1e-6 relative leaves room for another libm or FMA.
  EXPECT_NEAR(h["c_phi_star"].get<double>(), 4.5645209e-8, 1e-6 * 4.5645209e-8);
  EXPECT_NEAR(h["frequency_hz"].get<double>(), 2.0084346, 1e-6 * 2.0084346);
  EXPECT_TRUE(j["non_finite"].empty());
  // The same as the library at the same (polished) equilibrium.
  const PaperEquilibrium& e = paper();
  Configuration<double> X;
  for (int i = 0; i < 3; ++i) X.q[i] = j["equilibrium"]["q"][i].get<double>();
  for (int i = 0; i < 3; ++i) X.x[i] = j["equilibrium"]["x"][i].get<double>();
  for (int i = 0; i < 4; ++i) X.quat[i] = j["equilibrium"]["quaternion"][i].get<double>();
  const DampingHopf lib = locate_damping_hopf(e.model, X);
  ASSERT_EQ(lib.status, HopfStatus::located);
  EXPECT_NEAR(h["c_phi_star"].get<double>(), lib.c_star, 1e-9 * lib.c_star);
  EXPECT_LE(h["relative_precision"].get<double>(), 1e-10);
  EXPECT_LT(h["dre_dc"].get<double>(), 0);
  EXPECT_GT(h["re_at_zero"].get<double>(), 0);
}

TEST(HopfCli, OtherParametersAreRefused) {
  const fs::path dir = fresh_dir("cli_bad");
  const CommandResult r =
      run_command(kExe + " stability paper " + kAt + " --hopf c_delta1 --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find("--hopf c_delta1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("allowed is c_phi"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "stability.json"));
  const CommandResult help = run_command(kExe + " stability --help");
  EXPECT_NE(help.out.find("--hopf NAME"), std::string::npos) << help.out;
}

}  // namespace
