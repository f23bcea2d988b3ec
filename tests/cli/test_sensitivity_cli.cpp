// `softpinch study` of a [sensitivity] design as a user meets it: the dry run's cost, the
// refusals (exit 2, one line, nothing written), the run's indices and picture, --plot-only
// recomputing them from the rows, --sample replaying one run of the design, and a run
// killed (SIGKILL) and run again.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <signal.h>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include "cli_support.hpp"
#include "study_files.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch::test;

TEST(SensitivityCli, DryRunPrintsTheCostAndTheInputsAndWritesNothing) {
  const fs::path f = write_sensitivity_study("sens_dry", 0.4);
  const fs::path dir = fresh_path("sens_dry");
  const CommandResult r = run("study " + f.string() + " --dry-run --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("56 runs = N (d + 2) = 8 base rows x (5 inputs + 2)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("input         k1 (= k2): log-uniform on (2e+05, 4e+05)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("noise: uniform on (0, 1) (dummy"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir));
}

TEST(SensitivityCli, BadFilesExitTwoWithOneLineAndWriteNothing) {
  const fs::path good = write_sensitivity_study("sens_good", 0.4);
  std::ifstream in(good);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  const std::pair<std::string, std::string> cases[] = {
      {with("method = \"sobol\"", "method = \"efast\""), "method = \"efast\""},
      {with("samples = 8", "samples = 1"), "samples = 1"},
      {with("\"M_hat_error\"]", "\"failure\"]"), "\"failure\" is not a numeric column"},
      {with("bootstrap = 200", "bootstrap = -5"), "bootstrap = -5"},
      {with("bootstrap = 200", "confidence = 1.0"), "confidence = 1"},
      {text + "[[sensitivity.input]]\nname = \"noise2\"\ndummy = true\n", "allowed is one dummy"},
      {text + "[[sensitivity.input]]\nname = \"f_d\"\nlow = 0.9\nhigh = 1.0\n", "'f_d' is varied twice"},
      {text + "[[axis]]\nname = \"M\"\nvalues = [0.04]\n", "[sensitivity] with [[axis]]"},
  };
  for (const auto& [body, message] : cases) {
    const fs::path f = write_study("sens_bad_cli", body);
    const fs::path dir = fresh_path("sens_bad_cli");
    const CommandResult r = run("study " + f.string() + " --out " + dir.string());
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_EQ(r.out.rfind("softpinch: error: ", 0), 0u) << r.out;
    EXPECT_NE(r.out.find(message), std::string::npos) << r.out << "\nwanted: " << message;
    EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << r.out;  // one line
    EXPECT_FALSE(fs::exists(dir)) << message;
  }
}

TEST(SensitivityCli, RunPrintsTheIndicesAndPlotOnlyRecomputesThemFromTheRows) {
  const fs::path f = write_sensitivity_study("sens_run", 0.4);
  const fs::path dir = fresh_path("sens_run");
  const CommandResult r = run("study " + f.string() + " --threads 2 --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("S_T           held of Sobol' (8 used): rot0_z"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dummy         noise"), std::string::npos) << r.out;
  const std::string json = read_file(dir / "sensitivity.json"), csv = read_file(dir / "sensitivity.csv");
  EXPECT_EQ(read_json(dir / "sensitivity.json")["outputs"]["held"]["inputs"]["noise"]["ST"], 0.0);
  if (have_gnuplot()) {
    EXPECT_TRUE(fs::exists(dir / "sensitivity.png"));
    EXPECT_NE(read_file(dir / "sensitivity.gp").find("S_{Ti}, total"), std::string::npos);
  }
  fs::remove(dir / "sensitivity.json");
  fs::remove(dir / "sensitivity.csv");
  const CommandResult p = run("study " + f.string() + " --plot-only --out " + dir.string());
  ASSERT_EQ(p.exit_code, 0) << p.out;
  EXPECT_EQ(read_file(dir / "sensitivity.json"), json);
  EXPECT_EQ(read_file(dir / "sensitivity.csv"), csv);

  // Sample 9 is AB_f_d of base row 1: its row says so, and it replays as a simulate run.
  const CommandResult s = run("study " + f.string() + " --sample 9 --no-plot --out " + dir.string());
  ASSERT_EQ(s.exit_code, 0) << s.out;
  EXPECT_NE(s.out.find(",f_d,1,\n"), std::string::npos) << s.out;  // sobol_block, sobol_base, no error
  EXPECT_TRUE(fs::exists(dir / "sample_9" / "summary.json"));
}

// A different value of V's kind, for a hand edit of design.json.
nlohmann::json edited(const nlohmann::json& v) {
  if (v.is_boolean()) return !v.get<bool>();
  if (v.is_number()) return v.get<double>() * 2 + 1;
  if (v.is_string()) return v.get<std::string>() + "x";
  if (v.is_array()) {
    nlohmann::json a = v;
    a.push_back(v.empty() ? nlohmann::json(1) : v.front());
    return a;
  }
  if (v.is_object()) {
    nlohmann::json o = v;
    o["edited"] = 1;
    return o;
  }
  return 1;
}

// Each key of design.json edited in turn, then --plot-only: what is not the design's identity
// (its name, how it ran, and the sensitivity estimate's outputs, bootstrap and confidence,
// which the rows do not depend on) is accepted; every other key is refused, naming it. Then
// the study file's outputs, bootstrap and confidence changed: --plot-only and the same command
// again recompute the indices from the rows (docs/studies.md, "Sensitivity").
TEST(SensitivityCli, EachKeyOfDesignJsonEditedInTurnIsRefusedOrRecomputedAsDocumented) {
  const fs::path f = write_sensitivity_study("sens_keys", 0.1);
  const fs::path dir = fresh_path("sens_keys");
  ASSERT_EQ(run("study " + f.string() + " --threads 2 --quiet --no-plot --out " + dir.string()).exit_code, 0);
  const std::string original = read_file(dir / "design.json");
  const nlohmann::json j0 = nlohmann::json::parse(original);
  const std::set<std::string> free = {"study", "version", "study_file", "sets", "sensitivity/outputs",
                                      "sensitivity/bootstrap", "sensitivity/confidence"};
  std::vector<std::string> keys;
  for (const auto& [k, v] : j0.items()) keys.push_back(k);
  for (const auto& [k, v] : j0["sensitivity"].items()) keys.push_back("sensitivity/" + k);
  ASSERT_GT(keys.size(), 20u);
  const std::string plot_only = "study " + f.string() + " --plot-only --quiet --out " + dir.string();
  for (const std::string& key : keys) {
    nlohmann::json j = j0;
    const nlohmann::json::json_pointer at("/" + key);
    j[at] = edited(j[at]);
    std::ofstream(dir / "design.json") << j.dump(2) << "\n";
    const CommandResult r = run(plot_only, "PATH=/nonexistent");
    if (free.count(key)) {
      EXPECT_EQ(r.exit_code, 0) << key << ": " << r.out;
    } else {
      EXPECT_EQ(r.exit_code, 2) << key << ": " << r.out;
      const std::string top = key.substr(0, key.find('/'));
      const std::string says = key == "design_hash" ? "holds results of another design" : "(key '" + top + "' differs)";
      EXPECT_NE(r.out.find(says), std::string::npos) << key << ": " << r.out;
    }
    std::ofstream(dir / "design.json") << original;
  }
  // Other outputs, resamples and confidence in the study file: recomputed from the same rows.
  std::string text = read_file(f);
  for (const auto& [from, to] : {std::pair<std::string, std::string>{", \"M_hat_error\"]", "]"},
                                 {"bootstrap = 200", "bootstrap = 50\nconfidence = 0.9"}})
    text.replace(text.find(from), from.size(), to);
  std::ofstream(f) << text;
  for (const std::string& command : {plot_only, "study " + f.string() + " --no-plot --quiet --out " + dir.string()}) {
    fs::remove(dir / "sensitivity.json");
    const CommandResult r = run(command, "PATH=/nonexistent");
    ASSERT_EQ(r.exit_code, 0) << command << ": " << r.out;
    const nlohmann::json s = read_json(dir / "sensitivity.json");
    EXPECT_EQ(s["bootstrap"], 50) << command;
    EXPECT_EQ(s["confidence"], 0.9) << command;
    EXPECT_FALSE(s["outputs"].contains("M_hat_error")) << command;
    EXPECT_TRUE(s["outputs"].contains("spin_rms_final")) << command;
  }
}

TEST(SensitivityCli, AKilledSensitivityStudyResumesToTheSameIndices) {
  const fs::path f = write_sensitivity_study("sens_kill", 3.0, 64);  // 448 runs of up to 3 s: seconds on one thread
  const fs::path whole = fresh_path("sens_whole"), killed = fresh_path("sens_killed");
  ASSERT_EQ(run("study " + f.string() + " --threads 2 --quiet --no-plot --out " + whole.string()).exit_code, 0);
  const pid_t pid = start_command(std::string(SOFTPINCH_EXE) + " study '" + f.string() +
                                      "' --threads 1 --quiet --no-plot --out '" + killed.string() + "'",
                                  killed.parent_path() / "sens_killed.log");
  ASSERT_GT(pid, 0);
  const int status = signal_once_rows_written(pid, killed / "samples.csv", SIGKILL);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the study ended before it could be killed; make it longer";
  EXPECT_FALSE(fs::exists(killed / "sensitivity.json"));
  const long rows_at_kill = data_rows(killed / "samples.csv");
  EXPECT_GT(rows_at_kill, 0);
  EXPECT_LT(rows_at_kill, 448);
  const CommandResult again = run("study " + f.string() + " --threads 2 --no-plot --out " + killed.string());
  ASSERT_EQ(again.exit_code, 0) << again.out;
  EXPECT_NE(again.out.find(std::to_string(rows_at_kill) + " found finished"), std::string::npos) << again.out;
  EXPECT_EQ(read_file(killed / "samples.csv"), read_file(whole / "samples.csv"));
  EXPECT_EQ(read_file(killed / "sensitivity.json"), read_file(whole / "sensitivity.json"));
}

}  // namespace
