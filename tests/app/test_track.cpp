// `softpinch track` as a library call (app/track.hpp): its files and their columns, the fitted
// law on rows with a known one, and the checks of its inputs.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "softpinch/app/track.hpp"
#include "softpinch/app/track_files.hpp"
#include "test_files.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::app;

TEST(Track, WritesItsFilesWithTheirColumns) {
  const auto dir = softpinch::test::fresh_path("track");
  TrackRequest req;
  req.sets = {"c_phi=0"};
  req.t_end = "40";
  req.envelope = true;
  req.plot = false;
  req.quiet = true;
  const TrackReport rep = track_into(req, dir);
  EXPECT_EQ(rep.status, "reached_end");
  ASSERT_GE(rep.rows.size(), 5u);
  std::ifstream csv(dir / "family_track.csv");
  std::string header;
  std::getline(csv, header);
  std::string expected;
  for (const auto& c : track_columns()) expected += (expected.empty() ? "" : ",") + c;
  EXPECT_EQ(header, expected);
  long lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, static_cast<long>(rep.rows.size()));
  EXPECT_TRUE(std::filesystem::exists(dir / "track.json"));
  EXPECT_EQ(rep.summary["method"], "envelope");
  EXPECT_EQ(track_values(rep.rows.front()).size(), track_columns().size());
}

TEST(Track, FitsThePowerLawOfItsRows) {
  std::vector<analysis::TrackRow> rows;
  for (double t = 100; t <= 1e4; t *= 1.2) {
    analysis::TrackRow r;
    r.window.t_begin = t;
    r.window.spin_rms = 3.0 * std::pow(t, -0.5) * (1 + 0.01 * std::sin(t));  // a little noise
    rows.push_back(r);
  }
  const PowerLaw law = fit_power_law(rows, [](const analysis::TrackRow& r) { return r.window.spin_rms; });
  ASSERT_TRUE(law.fitted);
  EXPECT_NEAR(law.exponent, 0.5, 3 * law.exponent_error + 1e-3);
  EXPECT_LT(law.exponent_error, 0.01);
  EXPECT_GE(law.t_from, 0.1 * rows.back().window.t_begin);  // the last decade only
  // A value that changes sign has no power law.
  rows[rows.size() - 2].window.spin_rms *= -1;
  EXPECT_FALSE(fit_power_law(rows, [](const analysis::TrackRow& r) { return r.window.spin_rms; }).fitted);
}

TEST(Track, RefusesBadOptionsNamingThem) {
  auto refused = [](TrackRequest req, const std::string& option) {
    try {
      track_inputs(req);
    } catch (const io::ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find(option), std::string::npos) << e.what();
      return true;
    }
    return false;
  };
  // One bad text at a time in an otherwise default request.
  const struct {
    std::string TrackRequest::*field;
    const char* text;
    const char* option;
  } cases[] = {
      {&TrackRequest::window, "0", "--window"},
      {&TrackRequest::dt_out, "0.1", "--dt-out"},
      {&TrackRequest::tolerance, "0.9", "--tolerance"},
      {&TrackRequest::t_end, "-1", "--t-end"},
      {&TrackRequest::t_end, "1e9", "--max-steps"},  // 1e11 steps of at most h_max = 0.01 s
  };
  for (const auto& c : cases) {
    TrackRequest r;
    r.*c.field = c.text;
    EXPECT_TRUE(refused(r, c.option)) << c.option;
  }
  TrackRequest r;
  r.t_end = "1e9";
  r.envelope = true;  // the envelope integrates a fraction of the periods
  EXPECT_FALSE(refused(r, ""));
}

}  // namespace

namespace {

// reports/spin_fate.md's headline: from the paper's pose at c_φ = 0 the spin rms at 1e5 s is
// 0.8306 rad/s (the envelope is within 0.3 % of the direct simulation there: 1 % here), the
// member's spin mode still grows, ever more slowly, and the rms falls as t^-0.44 over the
// last decade (the exponent's fit scatter is 3e-4; the simulation's fit gives 0.441).
TEST(TrackHeadline, TheUndampedSpinDecaysAlgebraically) {
  TrackRequest req;
  req.sets = {"c_phi=0"};
  req.t_end = "1e5";
  req.envelope = true;
  req.quiet = true;
  const TrackReport rep = track_run(req);
  ASSERT_EQ(rep.status, "reached_end") << rep.message;
  const analysis::TrackRow& last = rep.rows.back();
  EXPECT_GT(last.window.t_begin, 0.99e5);
  EXPECT_NEAR(last.window.spin_rms, 0.8306 * std::pow(1e5 / last.window.t_begin, 0.44), 0.01 * 0.8306);
  EXPECT_GT(last.spin.eigenvalue_undamped.real(), 0.0);
  EXPECT_LT(last.spin.eigenvalue_undamped.real(), 2e-6);
  ASSERT_TRUE(rep.spin_law.fitted);
  EXPECT_NEAR(rep.spin_law.exponent, 0.441, 0.01);
  EXPECT_LT(2 * rep.periods_integrated, rep.periods_covered / 10);  // the envelope's saving
}

}  // namespace
