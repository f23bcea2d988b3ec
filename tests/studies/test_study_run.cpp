// Parameter studies (study_sample.cpp, study_run.cpp): one sample against a plain simulation,
// bit-identical results for any thread count, resuming, statistics, and the physics a
// spin map must show. (The maps: app/test_study_maps.cpp.)
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "command_support.hpp"
#include "study_files.hpp"
#include "test_files.hpp"

#include "softpinch/observables.hpp"
#include "softpinch/io/initial_state.hpp"
#include "softpinch/studies/study_design.hpp"
#include "softpinch/studies/study_run.hpp"
#include "softpinch/studies/study_sample.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch::test;
using namespace softpinch;
using namespace softpinch::studies;
using namespace softpinch::io;


TEST(StudySample, RowEqualsAPlainSimulationWithTheSameInputs) {
  const StudyDesign d = load_study(write_study("small", kSmallStudy).string());
  SampleWorkspace w;
  const std::int64_t i = 10;  // c_phi = 1e-3, spin_rate0 = 5, a random mean_Z0
  const SampleResult r = evaluate_sample(d, i, w);
  ASSERT_TRUE(r.simulated) << r.error;
  SampleInputs in;
  sample_inputs(d, i, in);
  const Scenario s = sample_scenario(d, in);
  EXPECT_EQ(s.velocity.spin_rate, 5.0);
  const InitialState init = initial_state(s);
  const SimulationResult plain = simulate(init.model, init.y0, s.sim);  // as `softpinch simulate` runs it
  EXPECT_EQ(r.status, plain.status);
  EXPECT_EQ(r.t_stop, plain.t_end);
  for (int k = 0; k < kNy; ++k) EXPECT_EQ(r.final_state[k], plain.final_state[k]) << k;
  Workspace<double> ws;
  const Observables o = observe(init.model, plain.final_state, ws);
  EXPECT_EQ(r.dx1, o.dx1);
  EXPECT_EQ(r.M_hat, o.M_hat);
  // The initial spin is what was asked for, and it respects the rolling constraints.
  const Observables o0 = observe(init.model, init.y0, ws);
  EXPECT_NEAR(o0.spin_rate, 5.0, 1e-12);
  EXPECT_LT(o0.constraint_residual, 1e-12);
  EXPECT_GE(r.spin.peak, 5.0 - 1e-9);
}

// An explicit method named for a stiff sample (c_phi = 1e5: about 3e10 dopri5 steps) fails
// that sample as bad input before its run, not after hours; the other samples run.
TEST(StudySample, AStiffSampleOfAnExplicitMethodFailsBeforeItsRun) {
  const StudyDesign d = load_study(
      write_study("stiff_dopri5", "scenario = \"paper\"\n[set]\nt_end = 10.0\nmethod = \"dopri5\"\n"
                                  "[[axis]]\nname = \"c_phi\"\nvalues = [1e-3, 1e5]\n")
          .string());
  SampleWorkspace w;
  EXPECT_TRUE(evaluate_sample(d, 0, w).simulated);
  const SampleResult r = evaluate_sample(d, 1, w);
  EXPECT_FALSE(r.simulated);
  EXPECT_EQ(r.failure, SampleFailure::bad_input);
  EXPECT_NE(r.error.find("the run is stiff"), std::string::npos) << r.error;
}

TEST(StudySample, AFailedSampleIsAStatusNotAnException) {
  StudyDesign d = load_study(write_study("small", kSmallStudy).string());
  d.random[0].a = 0.013;  // contacts at mean Z 13 mm: the pose is not physical (|Z| < d/2 = 15 mm fails)
  d.random[0].b = 0.02;
  SampleWorkspace w;
  const SampleResult r = evaluate_sample(d, 0, w);
  EXPECT_FALSE(r.simulated);
  EXPECT_EQ(r.status_text(), "failed");
  EXPECT_EQ(r.failure, SampleFailure::pose_not_buildable);
  EXPECT_FALSE(r.error.empty());
  const std::string row = samples_csv_row(d, r);
  EXPECT_NE(row.find(",failed,pose_not_buildable,"), std::string::npos) << row;
}

TEST(StudySample, SpinMetrics) {
  const std::vector<double> t = {0, 1, 2, 3, 4};
  const SpinMetrics m = spin_metrics(t, {0, -2, 1, 0.01, 0.0});
  EXPECT_EQ(m.peak, 2);
  EXPECT_EQ(m.t_settle, 2);  // last |s| > 0.02
  EXPECT_DOUBLE_EQ(m.rms_final, std::sqrt((0.01 * 0.01 + 0) / 2));  // samples at t >= 3
  EXPECT_TRUE(std::isnan(spin_metrics(t, {0, 1, 1, 1, 1}).t_settle));  // still spinning at the end
}

TEST(StudyRun, OneAndTwoThreadsAreBitIdenticalAndStatisticsCount) {
  const StudyDesign d = load_study(write_study("small", kSmallStudy).string());
  StudyRunOptions o1{fresh_dir("t1")}, o2{fresh_dir("t2")};
  o1.threads = 1;
  o2.threads = 2;
  const StudyRunSummary s1 = run_study(d, o1);
  const StudyRunSummary s2 = run_study(d, o2);
  ASSERT_EQ(s1.outcome, StudyOutcome::completed);
  ASSERT_EQ(s2.outcome, StudyOutcome::completed);
  EXPECT_EQ(s2.threads, 2);
  const std::string a = read_file(o1.dir / "samples.csv");
  EXPECT_EQ(a, read_file(o2.dir / "samples.csv"));
  // Sorted, one row per sample, and the counts add up.
  std::istringstream lines(a);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, samples_csv_header(d));
  long expected = 0;
  while (std::getline(lines, line)) EXPECT_EQ(line.rfind(std::to_string(expected++) + ",", 0), 0u) << line;
  EXPECT_EQ(expected, d.sample_count());
  const auto& basin = s1.statistics["basin_stability"]["held"];
  EXPECT_EQ(basin["trials"], d.sample_count());
  EXPECT_EQ(s1.statistics["per_grid_point"].size(), 4u);
  EXPECT_TRUE(fs::exists(o1.dir / "study.json"));
  EXPECT_TRUE(fs::exists(o1.dir / "basin.csv"));
  // Running again finds everything finished and changes nothing.
  const StudyRunSummary again = run_study(d, o1);
  EXPECT_EQ(again.evaluated, 0);
  EXPECT_EQ(again.resumed, d.sample_count());
  EXPECT_EQ(read_file(o1.dir / "samples.csv"), a);
}

TEST(StudyRun, ResumesAfterACutRowAndRefusesAnotherDesign) {
  const StudyDesign d = load_study(write_study("small", kSmallStudy).string());
  StudyRunOptions full{fresh_dir("full")}, cut{fresh_dir("cut")};
  full.threads = cut.threads = 2;
  run_study(d, full);
  const std::string expected = read_file(full.dir / "samples.csv");
  // A journal holding some rows out of order and a last row cut mid-way, as a kill leaves it.
  std::istringstream lines(expected);
  std::string header, line;
  std::getline(lines, header);
  std::vector<std::string> rows;
  while (std::getline(lines, line)) rows.push_back(line);
  fs::copy_file(full.dir / "design.json", cut.dir / "design.json");
  {
    std::ofstream j(cut.dir / "samples.csv", std::ios::binary);
    j << header << "\n" << rows[5] << "\n" << rows[1] << "\n" << rows[9] << "\n" << rows[2].substr(0, 20);
  }
  const StudyRunSummary s = run_study(d, cut);
  EXPECT_EQ(s.resumed, 3);
  EXPECT_EQ(s.evaluated, d.sample_count() - 3);
  EXPECT_EQ(read_file(cut.dir / "samples.csv"), expected);

  // Another design in that folder is refused, and --fresh starts over.
  std::string other = kSmallStudy;
  other.replace(other.find("t_end = 1.5"), 11, "t_end = 1.4");
  const StudyDesign d2 = load_study(write_study("small_other", other).string());
  try {
    run_study(d2, cut);
    ADD_FAILURE() << "another design was accepted";
  } catch (const StudyError& e) {
    EXPECT_NE(std::string(e.what()).find("another design"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_file(cut.dir / "samples.csv"), expected);
  cut.fresh = true;
  EXPECT_EQ(run_study(d2, cut).evaluated, d2.sample_count());
}

// The paper's finding as a map: with c_phi = 0 the spin goes on; with 1e-3 it dies down.
TEST(StudyPhysics, SpinKeepsGoingWithoutDampingAndSettlesWithIt) {
  const std::string spin_axis = "[[axis]]\nname = \"spin_rate0\"\nvalues = [0.0, 10.0]\n";
  const StudyDesign d = load_study(write_study("spin", damping_study("10.0", spin_axis)).string());
  SampleWorkspace w;
  for (std::int64_t i = 0; i < d.sample_count(); ++i) {
    const SampleResult r = evaluate_sample(d, i, w);
    ASSERT_TRUE(r.held()) << i << ": " << r.error;
    if (r.inputs.values[0] == 0) {
      EXPECT_GT(r.spin.rms_final, 0.3 * r.spin.peak) << i;  // no decay to speak of over 10 s
      EXPECT_FALSE(r.spin.settled()) << i;
    } else {
      EXPECT_LT(r.spin.rms_final, 1e-3 * r.spin.peak) << i;
      EXPECT_TRUE(r.spin.settled()) << i;
      EXPECT_LT(r.spin.t_settle, 5.0) << i;
    }
  }
}

// Each sample's own equilibrium and its linearisation; at c_phi = 0 the run never settles,
// so the equilibrium comes from the stated settling continuation.
TEST(StudyPhysics, StabilityAtEachSamplesOwnEquilibrium) {
  const std::string evaluate = "[evaluate]\nstability = true\nsettle_time = 30.0\n";
  const StudyDesign d = load_study(write_study("stab", damping_study("6.0", evaluate)).string());
  SampleWorkspace w;
  const SampleResult r0 = evaluate_sample(d, 0, w);
  const SampleResult r1 = evaluate_sample(d, 1, w);
  ASSERT_TRUE(r0.has_stability) << r0.error;
  ASSERT_TRUE(r1.has_stability) << r1.error;
  EXPECT_EQ(r0.equilibrium_source, "settled");
  EXPECT_EQ(r1.equilibrium_source, "own_run");
  EXPECT_LE(r0.balance_residual, 1e-10);
  EXPECT_LE(r1.balance_residual, 1e-10);
  EXPECT_EQ(r1.verdict, analysis::Verdict::stable_on_family);
  EXPECT_LT(r1.spectral_abscissa, 0);
  // Undamped, the spin mode is a lightly growing oscillation near 2 Hz (reports/analysis.md),
  // here at the settled point of this one sample (measured: f = 2.0070143 Hz, ζ = −1.020878e-4;
  // `softpinch study` of this file, --sample 0). One deterministic sample, no random input:
  // the only spread is rounding along its 36 s of integration, ~1e-8 relative in the end
  // state. ζ is small and moves with the point of the equilibrium family the run settles on,
  // so it gets 1e-3 relative; the frequency 1e-5 relative.
  EXPECT_EQ(r0.verdict, analysis::Verdict::unstable);
  EXPECT_NEAR(r0.spin_frequency_hz, 2.0070143, 1e-5 * 2.0070143);
  EXPECT_NEAR(r0.spin_zeta, -1.020878e-4, 1e-3 * 1.020878e-4);
}

}  // namespace
