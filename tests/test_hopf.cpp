// The Hopf point of the spin mode in c_φ (analysis/hopf.hpp): the affine Jacobian, the located
// point against direct linearisations and against simulations on both sides of it, the
// two-parameter curve c_φ*(k) along a stiffness branch and where it reaches 0, its outputs
// (over a stiffness–damping study), and `softpinch stability --hopf`.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "command_support.hpp"
#include "spin_envelope.hpp"
#include "softpinch/analysis/chart.hpp"
#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/analysis/hopf.hpp"
#include "softpinch/analysis/stability.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"
#include "softpinch/app/hopf_files.hpp"
#include "softpinch/io/input_text.hpp"
#include "softpinch/studies/study_design.hpp"
#include "softpinch/app/study_maps.hpp"
#include "softpinch/studies/study_run.hpp"

namespace {

namespace fs = std::filesystem;
using namespace softpinch;
using namespace softpinch::analysis;
using softpinch::test::slope;
using softpinch::test::spin_envelope;
using softpinch::test::SpinEnvelope;

// The paper scenario and the polished end of a long run from its pose: an exact rest point
// whose undamped spin mode grows (Re λ ≈ 1.8e-3 /s).
struct PaperEquilibrium {
  Parameters p;
  Pose pose = build_initial_pose(p, PoseSpec{});
  Model model{p, pose.X.q};
  Configuration<double> X;

  PaperEquilibrium() {
    SimulationOptions opt;
    opt.t_end = 30;
    opt.dt_out = 0;
    opt.control.rtol = 1e-11;
    opt.control.atol = 1e-13;
    const SimulationResult r = simulate(model, make_state(pose.X, Vec5<double>(Vec5<double>::Zero())), opt);
    X = polish_equilibrium(model, configuration_of(r.final_state)).X;
  }

  // The model at k1 = k2 = k, with the same q0 (the estimators' reference).
  Model at_stiffness(double k) const {
    Parameters q = p;
    q.k1 = q.k2 = k;
    return Model(q, pose.X.q);
  }
};

const PaperEquilibrium& paper() {
  static const PaperEquilibrium e;
  return e;
}

const DampingHopf& paper_hopf() {
  static const DampingHopf h = locate_damping_hopf(paper().model, paper().X);
  return h;
}

// A stiffness branch through the paper equilibrium: k = 3e5 · 10^(−i/20), i = 0 ... 20 (down
// to 3e4), each point the polish of the previous one at its k.
const std::vector<CurveInput>& stiffness_branch() {
  static const std::vector<CurveInput> branch = [] {
    const PaperEquilibrium& e = paper();
    std::vector<CurveInput> b;
    Configuration<double> X = e.X;
    for (int i = 0; i <= 20; ++i) {
      const double k = 3e5 * std::pow(10.0, -i / 20.0);
      const Model m = e.at_stiffness(k);
      const Equilibrium eq = polish_equilibrium(m, X);
      if (!eq.converged) break;
      X = eq.X;
      b.push_back({k, m, X});
    }
    return b;
  }();
  return branch;
}

// The branch point at any k: the polish of the branch point at the largest k below it (one
// fixed start for a whole bracket, so Re λ_spin(k, 0) is one smooth function of k there).
std::optional<CurveInput> branch_point_at(double k) {
  const std::vector<CurveInput>& b = stiffness_branch();
  const CurveInput* from = nullptr;
  for (const CurveInput& p : b)
    if (p.parameter <= k && (!from || p.parameter > from->parameter)) from = &p;
  if (!from) return std::nullopt;
  const Model m = paper().at_stiffness(k);
  const Equilibrium eq = polish_equilibrium(m, from->X);
  if (!eq.converged) return std::nullopt;
  return CurveInput{k, m, eq.X};
}

// Re of the spin eigenvalue of the closed loop at c_φ = c, linearised directly (not through
// the affine form): analyse_stability.
StabilityReport direct(const Model& m, const Configuration<double>& X, double c) {
  return analyse_stability(with_spin_damping(m, c), X);
}

// ---- The affine form -----------------------------------------------------------------------

TEST(HopfPencil, JacobianIsAffineInSpinDamping) {
  const PaperEquilibrium& e = paper();
  const DampingPencil P = damping_pencil(e.model, e.X, 1e-3);
  // J1 = ∂J/∂c_φ: the spin torque −c_φ (e_xᵀω_s) e_x vanishes at rest and enters only the
  // accelerations, so J1 is zero outside the block (ν̇ rows, ν columns).
  EXPECT_EQ(P.J1.topRows<9>().cwiseAbs().maxCoeff(), 0.0);
  const double config_block = P.J1.bottomLeftCorner<5, 9>().cwiseAbs().maxCoeff();
  const double velocity_block = P.J1.bottomRightCorner<5, 5>().cwiseAbs().maxCoeff();
  EXPECT_LE(config_block, 1e-9 * velocity_block);
  EXPECT_GT(velocity_block, 1e3);  // ~ 1/I_XX [1/(kg m²)]
  // J(c) against J0 + c J1, row by row relative to the row's largest term: rounding only
  // (a few ulps of J's entries; 1e-13 leaves room for the difference quotient's J1).
  for (double c : {0.0, 4.5e-8, 1e-6, 3e-4, 1e-2, 0.3}) {
    const Matrix14 J = closed_loop_jacobian(with_spin_damping(e.model, c), e.X);
    const Matrix14 A = P.J0 + c * P.J1;
    for (int i = 0; i < kNz; ++i) {
      const double scale = (P.J0.row(i).cwiseAbs() + c * P.J1.row(i).cwiseAbs()).maxCoeff();
      EXPECT_LE((J.row(i) - A.row(i)).cwiseAbs().maxCoeff(), 1e-13 * scale) << "c = " << c << ", row " << i;
    }
  }
}

TEST(HopfPencil, EigenvalueDerivativeMatchesDifferences) {
  const PaperEquilibrium& e = paper();
  const DampingPencil P = damping_pencil(e.model, e.X);
  const double c = 1e-6, h = 1e-8;
  const SpinOfPencil s = spin_of_pencil(e.model, e.X, P.J0, P.J1, c);
  ASSERT_TRUE(s.found);
  // λ(c) of directly linearised models: central difference, O(h²) with λ nearly affine here.
  const std::complex<double> lp = direct(e.model, e.X, c + h).spin.eigenvalue;
  const std::complex<double> lm = direct(e.model, e.X, c - h).spin.eigenvalue;
  const std::complex<double> fd = (lp - lm) / (2 * h);
  EXPECT_NEAR(s.derivative.real(), fd.real(), 1e-5 * std::abs(s.derivative.real()));
  EXPECT_NEAR(s.eigenvalue.real(), direct(e.model, e.X, c).spin.eigenvalue.real(), 1e-9);
}

// ---- The Hopf point at the paper equilibrium -------------------------------------------------

TEST(Hopf, LocatedWhereTheSpinModeCrossesTheImaginaryAxis) {
  const PaperEquilibrium& e = paper();
  const DampingHopf& h = paper_hopf();
  ASSERT_EQ(h.status, HopfStatus::located) << h.message;
  RecordProperty("c_phi_star", io::format_number(h.c_star));
  EXPECT_LE(h.relative_precision, 1e-10);
  EXPECT_LE(h.rounding_floor, 1e-10);
  EXPECT_GT(h.re_at_zero, 0);          // growing without damping
  EXPECT_LT(h.re_derivative, 0);       // transversal: damping pulls it left
  EXPECT_NEAR(h.frequency_hz, 2.0, 0.1);
  EXPECT_GT(h.spin_share, 0.8);
  EXPECT_GT(h.c_star, 0);
  EXPECT_LT(h.c_star, 1e-6);
  // Linearised directly at c*: Re λ_spin = 0 to rounding, ~1e-10 of |λ|.
  const StabilityReport at = direct(e.model, e.X, h.c_star);
  EXPECT_LE(std::abs(at.spin.eigenvalue.real()), 1e-10 * std::abs(at.spin.eigenvalue)) << at.spin.eigenvalue;
  EXPECT_NEAR(at.spin.eigenvalue.imag(), h.eigenvalue.imag(), 1e-9 * std::abs(h.eigenvalue));
  // 3 % either side: opposite signs, at the rates the transversality predicts (Re λ is
  // affine in c to 1e-4 over this range), and opposite verdicts.
  const StabilityReport below = direct(e.model, e.X, 0.97 * h.c_star), above = direct(e.model, e.X, 1.03 * h.c_star);
  EXPECT_GT(below.spin.eigenvalue.real(), 0);
  EXPECT_LT(above.spin.eigenvalue.real(), 0);
  const double predicted = 0.03 * h.c_star * std::abs(h.re_derivative);
  EXPECT_NEAR(below.spin.eigenvalue.real(), predicted, 1e-4 * predicted);
  EXPECT_NEAR(above.spin.eigenvalue.real(), -predicted, 1e-4 * predicted);
  EXPECT_EQ(below.verdict, Verdict::unstable);
  EXPECT_EQ(above.verdict, Verdict::stable_on_family);
  // The result does not depend on the reference value of the difference quotient J1.
  HopfOptions other;
  other.reference_c = 0.1;
  const DampingHopf h2 = locate_damping_hopf(e.model, e.X, other);
  EXPECT_NEAR(h2.c_star, h.c_star, 1e-10 * h.c_star);
}

TEST(Hopf, StatusesWithoutACrossing) {
  const PaperEquilibrium& e = paper();
  const DampingHopf& h = paper_hopf();
  // Searched only below c*: the spin grows throughout.
  HopfOptions low;
  low.c_max = 0.5 * h.c_star;
  const DampingHopf none = locate_damping_hopf(e.model, e.X, low);
  EXPECT_EQ(none.status, HopfStatus::no_crossing_found) << none.message;
  EXPECT_FALSE(std::isfinite(none.c_star));
  // The soft end of the stiffness branch: stable without damping, and Re λ(0) says how much.
  const CurveInput& soft = stiffness_branch().back();
  const DampingHopf s = locate_damping_hopf(soft.model, soft.X);
  EXPECT_EQ(s.status, HopfStatus::spin_stable_without_damping) << s.message;
  const StabilityReport r0 = direct(soft.model, soft.X, 0);
  EXPECT_LT(s.re_at_zero, 0);
  EXPECT_NEAR(s.re_at_zero, r0.spin.eigenvalue.real(), 1e-9);
  // A configuration that is no state at all: failed, with a message, nothing thrown.
  Configuration<double> bad = e.X;
  bad.x[0] = std::nan("");
  const DampingHopf f = locate_damping_hopf(e.model, bad);
  EXPECT_EQ(f.status, HopfStatus::failed);
  EXPECT_FALSE(f.message.empty());
}

// ---- Simulations on both sides -----------------------------------------------------------------

// At c*(1 ∓ ε), ε = 0.5, the spin mode's rate is ±ε c*|dRe λ/dc| ≈ ±9e-4 /s: over 100 s
// (200 periods) its amplitude changes by ±9 %. Started along the mode, nothing else is
// excited, so the envelope is exponential from t = 0. Error budget of the fitted rate,
// relative to |Re λ|: the dopri5 run at rtol 1e-11 and the parabolic peaks (sampled at 1e-3 s,
// 1/500 of a period) ~1e-7; the nonlinearity, an O(a²) shift of the rate, ~2e-7 at a = 1e-3
// rad/s (measured: 2e-5 at a = 1e-2, and the two amplitudes below agree). Tolerance 1e-5.
TEST(HopfSimulation, SpinGrowsBelowAndDecaysAboveAtThePredictedRates) {
  const PaperEquilibrium& e = paper();
  const DampingHopf& h = paper_hopf();
  ASSERT_EQ(h.status, HopfStatus::located);
  const double eps = 0.5, a = 1e-3, t_end = 100;
  double rates[3];
  const double factors[3] = {1 - eps, 1.0, 1 + eps};
  for (int side = 0; side < 3; ++side) {
    const double c = factors[side] * h.c_star;
    const double predicted = direct(e.model, e.X, c).spin.eigenvalue.real();
    const SpinEnvelope env = spin_envelope(e.model, e.X, c, a, t_end);
    ASSERT_EQ(env.status, Status::held);
    ASSERT_GT(env.t.size(), 150u);  // ~2 Hz for 100 s
    rates[side] = slope(env.t, env.log_amplitude);
    RecordProperty("fitted_rate_" + std::to_string(side), io::format_number(rates[side]));
    const double scale = std::abs(direct(e.model, e.X, (1 + eps) * h.c_star).spin.eigenvalue.real());
    EXPECT_NEAR(rates[side], predicted, 1e-5 * scale) << "c = " << c << " (" << factors[side] << " c*)";
    const double growth = env.log_amplitude.back() - env.log_amplitude.front();
    if (side == 0) {
      EXPECT_GT(growth, 0.05);  // grows by more than 5 %
    } else if (side == 2) {
      EXPECT_LT(growth, -0.05);  // decays by more than 5 %
    }
  }
  EXPECT_GT(rates[0], 0);
  EXPECT_LT(rates[2], 0);
  // At c* itself the amplitude stays put: the rate is zero to the same budget.
  EXPECT_LT(std::abs(rates[1]), 1e-5 * std::abs(rates[2]));
  // Three times the amplitude gives the same rate: the nonlinearity is negligible here.
  const SpinEnvelope big = spin_envelope(e.model, e.X, (1 + eps) * h.c_star, 3 * a, t_end);
  EXPECT_NEAR(slope(big.t, big.log_amplitude), rates[2], 1e-5 * std::abs(rates[2]));
}

// ---- The two-parameter curve c_φ*(k) ----------------------------------------------------------

TEST(HopfCurve, AgreesWithStabilityAtItsPoints) {
  const std::vector<CurveInput>& branch = stiffness_branch();
  ASSERT_EQ(branch.size(), 21u);
  const std::vector<HopfCurvePoint> curve = damping_hopf_curve(branch);
  ASSERT_EQ(curve.size(), branch.size());
  int located = 0, stable = 0;
  double previous = INFINITY;
  for (size_t i = 0; i < curve.size(); ++i) {
    const DampingHopf& h = curve[i].hopf;
    const CurveInput& b = branch[i];
    EXPECT_EQ(curve[i].parameter, b.parameter);
    if (h.status == HopfStatus::spin_stable_without_damping) {
      ++stable;
      EXPECT_LT(direct(b.model, b.X, 0).spin.eigenvalue.real(), 0) << "k = " << b.parameter;
      continue;
    }
    ASSERT_EQ(h.status, HopfStatus::located) << "k = " << b.parameter << ": " << h.message;
    ++located;
    EXPECT_EQ(stable, 0) << "located below a stable point: k = " << b.parameter;
    EXPECT_LE(h.relative_precision, 1e-10) << b.parameter;
    // At (k, c*(k)) the spin mode of the directly linearised closed loop is on the axis.
    const StabilityReport at = direct(b.model, b.X, h.c_star);
    EXPECT_LE(std::abs(at.spin.eigenvalue.real()), 1e-10 * std::abs(at.spin.eigenvalue)) << "k = " << b.parameter;
    EXPECT_GT(direct(b.model, b.X, 0.9 * h.c_star).spin.eigenvalue.real(), 0) << b.parameter;
    EXPECT_LT(direct(b.model, b.X, 1.1 * h.c_star).spin.eigenvalue.real(), 0) << b.parameter;
    // Softer tips need less damping along this branch (the study's finding, as a curve).
    EXPECT_LT(h.c_star, previous) << "k = " << b.parameter;
    previous = h.c_star;
    if (i % 5 == 0)
      RecordProperty("c_phi_star_at_k_" + io::format_number(b.parameter), io::format_number(h.c_star));
  }
  EXPECT_GT(located, 10);
  EXPECT_GT(stable, 0);
}

TEST(HopfCurve, ZeroOfTheCurveIsTheHopfPointAtZeroDamping) {
  const std::vector<HopfCurvePoint> curve = damping_hopf_curve(stiffness_branch());
  // From the branch points alone: the bracket and a secant estimate.
  const std::vector<HopfCurveZero> rough = hopf_curve_zeros(curve);
  ASSERT_EQ(rough.size(), 1u);
  EXPECT_FALSE(rough[0].refined);
  EXPECT_GT(rough[0].re_high, 0);  // stiffer: growing
  EXPECT_LT(rough[0].re_low, 0);   // softer: stable without damping
  EXPECT_GT(rough[0].parameter, rough[0].low);
  EXPECT_LT(rough[0].parameter, rough[0].high);
  // With branch points on demand: refined to |Δk| ≤ 1e-10 k.
  const std::vector<HopfCurveZero> fine = hopf_curve_zeros(curve, branch_point_at);
  ASSERT_EQ(fine.size(), 1u);
  const HopfCurveZero& z = fine[0];
  ASSERT_TRUE(z.refined) << z.message;
  RecordProperty("k_at_zero", io::format_number(z.parameter));
  EXPECT_GE(z.parameter, rough[0].low);
  EXPECT_LE(z.parameter, rough[0].high);
  EXPECT_LT(z.iterations, 30);
  // The secant estimate of a 12 % bracket lies within a tenth of it of the root.
  EXPECT_NEAR(rough[0].parameter, z.parameter, 0.1 * (rough[0].high - rough[0].low));
  // At the root the undamped spin mode is on the imaginary axis (the branch point there,
  // linearised directly), and on either side of it it has the signs of the bracket.
  const std::optional<CurveInput> p = branch_point_at(z.parameter);
  ASSERT_TRUE(p);
  const StabilityReport at = direct(p->model, p->X, 0);
  EXPECT_LE(std::abs(at.spin.eigenvalue.real()), 1e-10 * std::abs(at.spin.eigenvalue)) << at.spin.eigenvalue;
  const std::optional<CurveInput> below = branch_point_at(z.parameter * (1 - 1e-3));
  const std::optional<CurveInput> above = branch_point_at(z.parameter * (1 + 1e-3));
  ASSERT_TRUE(below && above);
  EXPECT_LT(direct(below->model, below->X, 0).spin.eigenvalue.real(), 0);
  EXPECT_GT(direct(above->model, above->X, 0).spin.eigenvalue.real(), 0);
  // Just above the root c*(k) is tiny and located; just below there is none.
  EXPECT_EQ(locate_damping_hopf(above->model, above->X).status, HopfStatus::located);
  EXPECT_EQ(locate_damping_hopf(below->model, below->X).status, HopfStatus::spin_stable_without_damping);
}

// ---- Outputs ------------------------------------------------------------------------------------

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / "softpinch_test_hopf" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

bool have_gnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(studies::split_csv_line(line));
  return rows;
}

studies::StudyDesign write_and_load_study(const std::string& name, const std::string& text) {
  const fs::path f = fresh_dir("files") / (name + ".toml");
  std::ofstream(f) << text;
  return studies::load_study(f.string());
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
  const studies::StudyDesign d = write_and_load_study("spin_axes", R"(
scenario = "paper"
[[axis]]
name = "c_phi"
values = [0.0, 1e-3]
[[axis]]
name = "spin_rate0"
values = [0.0, 5.0]
)");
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

// ---- The command line ------------------------------------------------------------------------

const std::string kExe = SOFTPINCH_EXE;
const std::string kAt = "--at " + std::string(SOFTPINCH_TEST_SCENARIOS) + "/paper_equilibrium.json";

TEST(HopfCli, StabilityLocatesThePaperHopfPoint) {
  const fs::path dir = fresh_dir("cli");
  const test::CommandResult r = test::run_command(kExe + " stability paper " + kAt + " --hopf c_phi --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("hopf c_phi    c_phi* = "), std::string::npos) << r.out;
  std::ifstream in(dir / "stability.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_TRUE(j.contains("hopf"));
  const nlohmann::json& h = j["hopf"];
  EXPECT_EQ(h["parameter"], "c_phi");
  EXPECT_EQ(h["status"], "located");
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
  const test::CommandResult r =
      test::run_command(kExe + " stability paper " + kAt + " --hopf c_delta1 --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find("--hopf c_delta1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("allowed is c_phi"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "stability.json"));
  const test::CommandResult help = test::run_command(kExe + " stability --help");
  EXPECT_NE(help.out.find("--hopf NAME"), std::string::npos) << help.out;
}

}  // namespace
