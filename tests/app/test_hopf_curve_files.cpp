// The Hopf curve's files (app/hopf_curve_files.hpp): the curve and its zeros as CSV (and a picture
// with gnuplot), the curve over a stiffness–damping study's map (study_map_grid.hpp reads it),
// and the refusal of a study over other axes.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hopf_fixture.hpp"
#include "study_files.hpp"
#include "test_files.hpp"
#include "softpinch/io/csv.hpp"
#include "softpinch/app/hopf_curve_files.hpp"
#include "softpinch/app/study_maps.hpp"
#include "softpinch/studies/study_design.hpp"
#include "softpinch/studies/study_run.hpp"
#include "softpinch/studies/study_folder.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch;
using namespace softpinch::analysis;
using namespace softpinch::test;

// ---- Outputs ------------------------------------------------------------------------------------

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(io::split_csv_line(line));
  return rows;
}

studies::StudyDesign write_and_load_study(const std::string& name, const std::string& text) {
  return studies::load_study(softpinch::test::write_study(name, text).string());
}

TEST(HopfOutputs, CurveCsvAndPicture) {
  const std::vector<HopfCurvePoint> curve = damping_hopf_curve(stiffness_branch());
  const std::vector<HopfCurveZero> zeros = hopf_curve_zeros(curve);
  const fs::path dir = fresh_dir("curve");
  const app::HopfCurveFiles files = app::write_hopf_curve(dir, "k", curve, zeros, std::nullopt, have_gnuplot());
  const auto rows = read_csv(dir / "hopf_curve.csv");
  ASSERT_EQ(rows.size(), curve.size() + 1);
  EXPECT_EQ(rows[0][0], "k");
  EXPECT_EQ(rows[0][1], "status");
  EXPECT_EQ(rows[0][2], "c_phi_star");
  EXPECT_EQ(rows[0][3], "frequency_hz");
  EXPECT_EQ(rows[0][4], "dre_dc");
  for (size_t i = 0; i < curve.size(); ++i) {
    const DampingHopf& h = curve[i].hopf;
    EXPECT_EQ(std::stod(rows[i + 1][0]), curve[i].parameter);
    EXPECT_EQ(rows[i + 1][1], hopf_status_name(h.status));
    if (h.status == HopfStatus::located) {
      EXPECT_EQ(std::stod(rows[i + 1][2]), h.c_star);  // shortest round-trip text
      EXPECT_EQ(std::stod(rows[i + 1][4]), h.re_derivative);
    } else {
      EXPECT_EQ(rows[i + 1][2], "");
    }
    EXPECT_EQ(std::stod(rows[i + 1][5]), h.re_at_zero);
  }
  const auto z = read_csv(dir / "hopf_curve_zeros.csv");
  ASSERT_EQ(z.size(), 2u);
  EXPECT_EQ(std::stod(z[1][1]), zeros[0].low);
  EXPECT_EQ(std::stod(z[1][2]), zeros[0].high);
  EXPECT_EQ(z[1][3], "false");
  if (have_gnuplot()) {
    ASSERT_EQ(files.images.size(), 1u) << files.message;
    EXPECT_GT(fs::file_size(dir / "hopf_curve.png"), 1000u);
  }
  for (const auto& f : fs::directory_iterator(dir)) EXPECT_NE(f.path().extension(), ".partial") << f.path();
}

TEST(HopfOutputs, CurveOverAStiffnessDampingStudy) {
  // A small stiffness_damping_map: k1 = k2 ∈ {5e4, 3e5} × c_phi ∈ {0, 1e-7}.
  const studies::StudyDesign d = write_and_load_study("small_sdm", R"(
scenario = "paper"
[set]
t_end = 2.0
[[axis]]
name = "k1"
tied = ["k2"]
values = [5e4, 3e5]
[[axis]]
name = "c_phi"
values = [0.0, 1e-7]
[evaluate]
stability = true
settle_time = 10.0
[maps]
metric = "spin_zeta"
)");
  studies::StudyRunOptions o{fresh_dir("study")};
  o.threads = 2;
  studies::run_study(d, o);
  app::write_study_maps(d, o.dir, false);

  const app::StudyMapGrid g = app::read_stiffness_damping_map(o.dir, "k");
  EXPECT_EQ(g.metric, "spin_zeta");
  EXPECT_EQ(g.stiffness, (std::vector<double>{5e4, 3e5}));
  EXPECT_EQ(g.damping, (std::vector<double>{0.0, 1e-7}));
  ASSERT_EQ(g.cells.size(), 4u);

  const std::vector<HopfCurvePoint> curve = damping_hopf_curve(stiffness_branch());
  const fs::path dir = fresh_dir("over_study");
  const app::HopfCurveFiles files =
      app::write_hopf_curve(dir, "k", curve, hopf_curve_zeros(curve), o.dir, have_gnuplot());
  const auto cells = read_csv(dir / "hopf_over_study.csv");
  ASSERT_EQ(cells.size(), 5u);
  EXPECT_EQ(cells[0][0], "k");
  EXPECT_EQ(cells[0][7], "spin_zeta_mean");
  double lowest_star = INFINITY;
  for (const auto& p : curve)
    if (p.hopf.status == HopfStatus::located) lowest_star = std::min(lowest_star, p.hopf.c_star);
  for (size_t i = 1; i < cells.size(); ++i) {
    const double k = std::stod(cells[i][0]), c = std::stod(cells[i][1]);
    const double x_lo = std::stod(cells[i][2]), x_hi = std::stod(cells[i][3]);
    const double y = std::stod(cells[i][4]), y_lo = std::stod(cells[i][5]), y_hi = std::stod(cells[i][6]);
    EXPECT_LT(x_lo, k);
    EXPECT_GT(x_hi, k);
    EXPECT_LT(y_lo, y);
    EXPECT_GT(y_hi, y);
    if (c > 0) {
      EXPECT_EQ(y, c);
    } else {  // the c_phi = 0 row: a band below the curve and every positive cell
      EXPECT_LT(y_hi, lowest_star);
      EXPECT_LT(y_hi, 1e-7 / std::sqrt(10.0));
    }
  }
  if (have_gnuplot()) {
    ASSERT_EQ(files.images.size(), 2u) << files.message;
    EXPECT_GT(fs::file_size(dir / "hopf_over_study.png"), 1000u);
  }
}

TEST(HopfOutputs, RefusesAStudyOverOtherAxes) {
  // Axes c_phi × spin_rate0: not a stiffness–damping study. Only design.json is needed.
  const studies::StudyDesign d = write_and_load_study("spin_axes", kSmallStudy);
  studies::StudyRunOptions o{fresh_dir("spin_axes_study")};
  studies::claim_study_directory(d, o);
  const std::vector<HopfCurvePoint> curve = damping_hopf_curve({stiffness_branch().front()});
  const fs::path dir = fresh_dir("refused");
  try {
    app::write_hopf_curve(dir, "k", curve, {}, o.dir, false);
    ADD_FAILURE() << "accepted a study over c_phi and spin_rate0";
  } catch (const studies::StudyError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("c_phi, spin_rate0"), std::string::npos) << m;
    EXPECT_NE(m.find("allowed is a study with two axes, k1 = k2 and c_phi"), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(dir / "hopf_curve.csv"));
  // A k1-only curve does not fit a study whose axis ties k2 to k1, and a folder without the
  // study's maps is refused with what to do.
  EXPECT_THROW(app::read_stiffness_damping_map(o.dir, "k1"), studies::StudyError);
  EXPECT_THROW(app::read_stiffness_damping_map(dir, "k"), studies::StudyError);
}

}  // namespace
