// A [sensitivity] study as the engine runs it (study_design.hpp, sensitivity_study.hpp,
// sensitivity_results.hpp): the file and its refusals, the inputs and places of the samples,
// and a small pinch study end to end: the same rows and indices for any thread count, after
// a resume, and from shards merged; a missing value leaving out its base row.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "study_files.hpp"
#include "test_files.hpp"

#include "softpinch/io/csv.hpp"
#include "softpinch/studies/sample_columns.hpp"
#include "softpinch/studies/sensitivity_results.hpp"
#include "softpinch/studies/sensitivity_study.hpp"
#include "softpinch/studies/study_design.hpp"
#include "softpinch/studies/study_merge.hpp"
#include "softpinch/studies/study_run.hpp"
#include "softpinch/studies/study_sample.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch;
using namespace softpinch::studies;
using namespace softpinch::test;

// Four settings and a dummy, 0.4 s runs kicked into a spin, N = 8 base rows (56 runs). An
// initial rotation rot0_z beyond about 0.03 rad puts a contact past a tip's rim: no pose, a
// failed sample whose metrics are missing.
std::string sobol_study(const std::string& extra = "") {
  return R"(# a small sensitivity study
scenario = "paper"
[set]
t_end = 0.4
spin_rate0 = 5.0
[sensitivity]
method = "sobol"
samples = 8
seed = 3
outputs = ["held", "spin_rms_final", "t_spin_settle", "M_hat_error"]
bootstrap = 100
)" + extra + R"(
[[sensitivity.input]]
name = "f_d"
low = 0.8
high = 1.2
[[sensitivity.input]]
name = "k1"
tied = ["k2"]
distribution = "log-uniform"
low = 2e5
high = 4e5
[[sensitivity.input]]
name = "c_phi"
distribution = "log-uniform"
low = 1e-4
high = 1e-1
[[sensitivity.input]]
name = "rot0_z"
low = -0.02
high = 0.06
[[sensitivity.input]]
name = "noise"
dummy = true
)";
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::map<std::string, std::string>> read_rows(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = io::split_csv_line(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const auto f = io::split_csv_line(line);
    std::map<std::string, std::string> row;
    for (size_t k = 0; k < header.size(); ++k) row[header[k]] = f[k];
    rows.push_back(row);
  }
  return rows;
}

StudyRunOptions options(const fs::path& dir, int threads) {
  StudyRunOptions opt;
  opt.dir = dir;
  opt.threads = threads;
  opt.fresh = true;
  return opt;
}

TEST(SensitivityStudy, TheDesignIsNTimesDPlusTwoRunsWithABAndABi) {
  const StudyDesign d = load_study(write_study("sens_design", sobol_study()).string());
  ASSERT_TRUE(d.sensitivity.active());
  EXPECT_EQ(d.sample_count(), 8 * (5 + 2));
  EXPECT_EQ(d.input_names(), (std::vector<std::string>{"f_d", "k1", "c_phi", "rot0_z", "noise"}));
  EXPECT_EQ(d.sensitivity.dummy, 4);
  SampleInputs a, b, ab;
  sample_inputs(d, 2 * 7 + 0, a);
  sample_inputs(d, 2 * 7 + 1, b);
  sample_inputs(d, 2 * 7 + 2 + 1, ab);  // AB_k1 of base row 2
  EXPECT_EQ(a.sobol_block, "A");
  EXPECT_EQ(b.sobol_block, "B");
  EXPECT_EQ(ab.sobol_block, "k1");
  EXPECT_EQ(ab.sobol_base, 2);
  for (size_t k = 0; k < 5; ++k) EXPECT_EQ(ab.values[k], k == 1 ? b.values[k] : a.values[k]) << k;
  EXPECT_GT(a.values[2], 1e-4);
  EXPECT_LT(a.values[2], 1e-1);
  // The dummy varies no setting: the scenario is that of its other inputs.
  const io::Scenario s = sample_scenario(d, a);
  EXPECT_EQ(s.params.k1, a.values[1]);
  EXPECT_EQ(s.params.k2, a.values[1]);
  EXPECT_EQ(s.params.c_phi, a.values[2]);
  // samples.csv places each run; the Morris columns are not there.
  const std::string header = samples_csv_header(d);
  EXPECT_NE(header.find(",sobol_block,sobol_base,"), std::string::npos) << header;
  EXPECT_EQ(header.find("morris"), std::string::npos) << header;
  // The dry run names the cost and the dummy; the design's JSON its method.
  const std::string words = describe_design(d);
  EXPECT_NE(words.find("56 runs = N (d + 2) = 8 base rows x (5 inputs + 2)"), std::string::npos) << words;
  EXPECT_NE(words.find("noise: uniform on (0, 1) (dummy"), std::string::npos) << words;
  EXPECT_EQ(design_json(d)["sensitivity"]["method"], "sobol");
  EXPECT_EQ(d.warnings.size(), 0u);  // 8 is a power of 2
  // The hash names the rows: what is estimated from them does not change it, the seed does.
  std::string more = sobol_study();
  more.replace(more.find("bootstrap = 100"), 15, "bootstrap = 500\nconfidence = 0.9");
  more.replace(more.find("\"M_hat_error\"]"), 14, "\"t_stop\"]");
  EXPECT_EQ(design_hash(load_study(write_study("sens_more", more).string())), design_hash(d));
  std::string seed = sobol_study();
  seed.replace(seed.find("seed = 3"), 8, "seed = 4");
  EXPECT_NE(design_hash(load_study(write_study("sens_seed", seed).string())), design_hash(d));
}

TEST(SensitivityStudy, MorrisTrajectoriesAreRTimesDPlusOneRunsOnTheGrid) {
  std::string text = sobol_study();
  text.replace(text.find("method = \"sobol\""), 16, "method = \"morris\"\nlevels = 4");
  const StudyDesign d = load_study(write_study("sens_morris", text).string());
  EXPECT_EQ(d.sample_count(), 8 * (5 + 1));
  SampleInputs prev, in;
  for (std::int64_t i = 0; i < 6; ++i) {
    sample_inputs(d, i, in);
    EXPECT_EQ(in.morris_trajectory, 0);
    EXPECT_EQ(in.morris_step, i);
    if (i == 0) {
      EXPECT_EQ(in.morris_input, "");
    } else {
      // Exactly the named input moved, from one end of the grid's span towards the other.
      int moved = 0;
      for (size_t k = 0; k < 5; ++k)
        if (in.values[k] != prev.values[k]) {
          ++moved;
          EXPECT_EQ(d.input_names()[k], in.morris_input);
        }
      EXPECT_EQ(moved, 1);
    }
    // On the grid: f_d at 0.8 + 0.4 l/3.
    const double level = (in.values[0] - 0.8) / 0.4 * 3;
    EXPECT_NEAR(level, std::round(level), 1e-9);
    prev = in;
  }
  const std::string header = samples_csv_header(d);
  EXPECT_NE(header.find(",morris_trajectory,morris_step,morris_input,"), std::string::npos) << header;
  EXPECT_EQ(header.find("sobol"), std::string::npos) << header;
}

TEST(SensitivityStudy, BadFilesAreRefusedNamingTheKeyTheValueAndWhatIsAllowed) {
  struct Case {
    std::string text, message;
  };
  auto with = [](const std::string& from, const std::string& to) {
    std::string t = sobol_study();
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  const std::string dummy2 = "[[sensitivity.input]]\nname = \"noise2\"\ndummy = true\n";
  const Case cases[] = {
      {with("method = \"sobol\"", "method = \"fast\""), "method = \"fast\": allowed is one of \"sobol\", \"morris\""},
      {with("samples = 8", "samples = 1"), "[sensitivity] samples = 1: allowed is an integer from 2"},
      {with("\"M_hat_error\"]", "\"M_hat_error\", \"speed\"]"), "outputs: \"speed\" is not a column of samples.csv; allowed are held, t_stop"},
      {with("\"M_hat_error\"]", "\"status\"]"), "outputs: \"status\" is not a numeric column"},
      {with("\"M_hat_error\"]", "\"spin_zeta\"]"), "outputs: \"spin_zeta\" needs [evaluate] stability = true"},
      {with("bootstrap = 100", "bootstrap = -1"), "[sensitivity] bootstrap = -1: allowed is an integer from 0"},
      {with("bootstrap = 100", "confidence = 1.5"), "[sensitivity] confidence = 1.5: allowed is a number in (0, 1)"},
      {with("bootstrap = 100", "confidence = 0"), "[sensitivity] confidence = 0: allowed is a number in (0, 1)"},
      {sobol_study() + dummy2, "noise2 dummy = true: 'noise' is the dummy already; allowed is one dummy"},
      {sobol_study() + "[[sensitivity.input]]\nname = \"c_phi\"\nlow = 1e-3\nhigh = 1e-2\n",
       "[[sensitivity.input]] c_phi: 'c_phi' is varied twice"},
      {sobol_study() + "[[sensitivity.input]]\nname = \"k2\"\nlow = 1e5\nhigh = 2e5\n", "'k2' is varied twice"},
      {sobol_study() + "[[axis]]\nname = \"M\"\nvalues = [0.04]\n", "[sensitivity] with [[axis]]: a sensitivity study"},
      {sobol_study() + "[random]\nseed = 1\nsamples = 2\n[[random.input]]\nname = \"M\"\nlow = 0.03\nhigh = 0.05\n",
       "[sensitivity] with [random]"},
      {with("seed = 3", "seed = 3\nlevels = 4"), "levels: only method = \"morris\" has levels"},
      {with("method = \"sobol\"", "method = \"morris\"\nlevels = 5"), "levels = 5: allowed is an even number"},
      {with("name = \"noise\"", "name = \"M\""), "'M' is a setting, and a dummy varies none"},
      // A design of the dummy alone varies nothing.
      {sobol_study().substr(0, sobol_study().find("[[sensitivity.input]]")) +
           "[[sensitivity.input]]\nname = \"noise\"\ndummy = true\n",
       "[[sensitivity.input]] noise dummy = true is the only input: a dummy varies no setting"},
      {with("name = \"noise\"", "name = \"status\""), "'status' is a column of samples.csv"},
      {with("outputs = [\"held\", \"spin_rms_final\", \"t_spin_settle\", \"M_hat_error\"]", ""), "needs outputs"},
      {with("method = \"sobol\"", "method = \"morris\"") +
           "[[sensitivity.input]]\nname = \"M\"\ndistribution = \"normal\"\nmean = 0.04\nsd = 0.001\n",
       "M distribution = \"normal\": a Morris grid needs ends"},
  };
  for (const Case& c : cases) {
    const fs::path f = write_study("sens_bad", c.text);
    try {
      load_study(f.string());
      ADD_FAILURE() << "accepted:\n" << c.text;
    } catch (const StudyError& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what() << "\nwanted: " << c.message;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  }
  // Eleven inputs are more than the Sobol' points' 21 coordinates hold as A and B.
  std::string many = sobol_study();
  for (const char* n : {"rot0_x", "rot0_y", "mean_Z0", "M", "gamma_M", "c1"})
    many += "[[sensitivity.input]]\nname = \"" + std::string(n) + "\"\nlow = " + (std::string(n) == "mean_Z0" ? "-6e-3" : "0.001") +
            "\nhigh = " + (std::string(n) == "mean_Z0" ? "-4e-3" : "0.002") + "\n";
  try {
    load_study(write_study("sens_many", many).string());
    ADD_FAILURE() << "eleven Sobol' inputs accepted";
  } catch (const StudyError& e) {
    EXPECT_NE(std::string(e.what()).find("with 11 inputs: allowed is at most 10"), std::string::npos) << e.what();
  }
}

TEST(SensitivityStudy, ASmallPinchStudyEndToEnd) {
  const StudyDesign d = load_study(write_study("sens_e2e", sobol_study()).string());
  const fs::path one = fresh_path("sens_one"), two = fresh_path("sens_two");
  const StudyRunSummary s1 = run_study(d, options(one, 1));
  const StudyRunSummary s2 = run_study(d, options(two, 3));
  ASSERT_EQ(s1.outcome, StudyOutcome::completed);
  ASSERT_TRUE(s1.statistics.contains("sensitivity"));
  // The same rows and the same indices, bit for bit, for any thread count.
  EXPECT_EQ(read_text(one / "samples.csv"), read_text(two / "samples.csv"));
  EXPECT_EQ(read_text(one / "sensitivity.json"), read_text(two / "sensitivity.json"));
  EXPECT_EQ(read_text(one / "sensitivity.csv"), read_text(two / "sensitivity.csv"));

  const nlohmann::json j = nlohmann::json::parse(read_text(one / "sensitivity.json"));
  EXPECT_EQ(j["method"], "sobol");
  EXPECT_EQ(j["dummy"], "noise");
  EXPECT_EQ(j["samples"], 8);
  EXPECT_EQ(j["bootstrap"], 100);
  // Each output's base rows: those whose every run has the value (a failed sample has no
  // metrics); counted here from the rows themselves.
  const auto rows = read_rows(one / "samples.csv");
  ASSERT_EQ(rows.size(), 56u);
  bool some_missing = false;
  for (const char* output : {"spin_rms_final", "t_spin_settle", "M_hat_error"}) {
    std::set<std::int64_t> incomplete;
    for (const auto& r : rows) {
      EXPECT_EQ(std::stoll(r.at("sobol_base")), std::stoll(r.at("sample")) / 7);
      if (r.at(output).empty()) incomplete.insert(std::stoll(r.at("sobol_base")));
    }
    EXPECT_EQ(j["outputs"][output]["n_used"], 8 - static_cast<int>(incomplete.size())) << output;
    some_missing = some_missing || (!incomplete.empty() && incomplete.size() < 8);
  }
  EXPECT_TRUE(some_missing) << "the test wants an output with some base rows left out, not all";
  EXPECT_EQ(j["outputs"]["held"]["n_used"], 8);  // held is 0 for a failed sample, never missing
  // The dummy's indices are exactly 0: its AB runs repeat the A runs bit for bit.
  const auto& rms = j["outputs"]["spin_rms_final"]["inputs"];
  EXPECT_EQ(rms["noise"]["ST"].get<double>(), 0.0);
  EXPECT_EQ(rms["noise"]["S1"].get<double>(), 0.0);
  EXPECT_GT(rms["c_phi"]["ST"].get<double>(), 0.0);
  // held: the initial rotation rot0_z decides most (a pose past the rim), the dummy nothing.
  const auto& held = j["outputs"]["held"]["inputs"];
  for (const char* other : {"f_d", "k1", "c_phi"})
    EXPECT_GT(held["rot0_z"]["ST"].get<double>(), held[other]["ST"].get<double>()) << other;
  EXPECT_EQ(held["noise"]["ST"].get<double>(), 0.0);

  // Resumed: a samples.csv cut short (the last row half written, as a kill leaves it) is
  // completed to the same result.
  std::istringstream lines(read_text(one / "samples.csv"));
  std::string cut, line;
  for (int k = 0; k < 51 && std::getline(lines, line); ++k) cut += line + "\n";  // the header and 50 rows
  std::getline(lines, line);
  cut += line.substr(0, 10);  // a row half written
  const fs::path resumed = fresh_path("sens_resumed");
  ASSERT_EQ(run_study(d, options(resumed, 2)).outcome, StudyOutcome::completed);
  std::ofstream(resumed / "samples.csv", std::ios::trunc) << cut;
  fs::remove(resumed / "sensitivity.json");
  StudyRunOptions again = options(resumed, 2);
  again.fresh = false;
  const StudyRunSummary r = run_study(d, again);
  EXPECT_EQ(r.resumed, 50);
  EXPECT_EQ(read_text(resumed / "sensitivity.json"), read_text(one / "sensitivity.json"));

  // Three shards merged: the same rows and indices as one run.
  std::vector<fs::path> shards;
  for (int k = 1; k <= 3; ++k) {
    StudyRunOptions opt = options(fresh_path("sens_shard" + std::to_string(k)), 1);
    opt.shard = {k, 3};
    ASSERT_EQ(run_study(d, opt).outcome, StudyOutcome::completed);
    EXPECT_FALSE(fs::exists(opt.dir / "sensitivity.json"));  // a shard's subset has no indices
    shards.push_back(opt.dir);
  }
  StudyMergeOptions m;
  m.shards = shards;
  m.out = fresh_path("sens_merged");
  const StudyMergeSummary ms = merge_study_shards(m);
  EXPECT_TRUE(ms.statistics.contains("sensitivity"));
  EXPECT_EQ(read_text(m.out / "samples.csv"), read_text(one / "samples.csv"));
  EXPECT_EQ(read_text(m.out / "sensitivity.json"), read_text(one / "sensitivity.json"));
}

TEST(SensitivityStudy, AMorrisPinchStudyRanksThePoseFirstForHolding) {
  std::string text = sobol_study();
  text.replace(text.find("method = \"sobol\""), 16, "method = \"morris\"\nlevels = 4");
  const StudyDesign d = load_study(write_study("sens_morris_e2e", text).string());
  const fs::path dir = fresh_path("sens_morris_run");
  ASSERT_EQ(run_study(d, options(dir, 2)).outcome, StudyOutcome::completed);
  const nlohmann::json j = nlohmann::json::parse(read_text(dir / "sensitivity.json"));
  EXPECT_EQ(j["method"], "morris");
  EXPECT_EQ(j["levels"], 4);
  const auto& rms = j["outputs"]["spin_rms_final"];
  // n_used: the trajectories whose every run has the output (a failed sample has none).
  const io::CsvTable rows = io::parse_csv(read_text(dir / "samples.csv"));
  const auto col = [&](const char* name) {
    return static_cast<size_t>(std::find(rows.names.begin(), rows.names.end(), name) - rows.names.begin());
  };
  const size_t c_traj = col("morris_trajectory"), c_rms = col("spin_rms_final");
  ASSERT_LT(c_rms, rows.names.size());
  std::map<std::string, bool> complete;
  for (const auto& r : rows.rows) {
    const bool has = !r[c_rms].empty() && std::isfinite(std::stod(r[c_rms]));
    complete.try_emplace(r[c_traj], true).first->second &= has;
  }
  ASSERT_EQ(complete.size(), 8u);
  const auto used = std::count_if(complete.begin(), complete.end(), [](const auto& t) { return t.second; });
  EXPECT_EQ(rms["n_used"].get<int>(), used);
  EXPECT_GT(used, 0);
  EXPECT_GT(j["outputs"]["held"]["inputs"]["rot0_z"]["mu_star"].get<double>(),
            j["outputs"]["held"]["inputs"]["f_d"]["mu_star"].get<double>());
  EXPECT_EQ(rms["inputs"]["noise"]["mu_star"].get<double>(), 0.0);
  const std::string csv = read_text(dir / "sensitivity.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "output,input,dummy,n_used,mu,mu_star,mu_star_low,mu_star_high,sigma");
}

}  // namespace
