// The continuation's path error (analysis/continuation.hpp, "Path error"): step doubling
// keeps the branch within path_tolerance of the continuous curve, and each special point's
// error covers its distance to the curve's, by at most 10 times it: against the closed forms
// of MovingCircle (a Hopf point) and DriftingFold (a fold), and against a run at 1/8 of the
// step.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "continuation_problems.hpp"

namespace softpinch::analysis {
namespace {

using namespace test_problems;

// The run at 1/8 of the largest step of B: constant steps, no control (the raw discretisation
// the estimate speaks of, not the estimate checking itself).
template <class P, class Point>
Branch<Point> eighth_step_run(const P& problem, const Branch<Point>& b, const Point& X0, double p0, double p1,
                              ContinuationOptions opt) {
  double largest = 0;
  for (const auto& pt : b.points) largest = std::max(largest, pt.step);
  opt.ds = opt.ds_max = largest / 8;
  opt.step_growth = 1;
  opt.path_tolerance = 0;
  opt.max_steps = 100000;
  return continue_branch(problem, X0, p0, p1, opt);
}

// The estimate covers the difference D to the finer run and is not wider than 10 D.
void expect_honest(double error, double difference, const char* what) {
  EXPECT_GE(error, difference) << what;
  EXPECT_LE(error, 10 * difference) << what;
  ::testing::Test::RecordProperty(std::string(what) + "_estimate", std::to_string(error));
  ::testing::Test::RecordProperty(std::string(what) + "_difference", std::to_string(difference));
}

MovingCircle moving_circle() {
  MovingCircle problem;
  problem.W = vec({0.5, 0.5, 2.0});
  return problem;
}

TEST(ContinuationPathError, HopfPointErrorCoversTheCurveAndTheFinerRun) {
  const MovingCircle problem = moving_circle();
  const double theta0 = 0.5;
  const Eigen::VectorXd X0 = vec({std::cos(theta0), std::sin(theta0), 0.0});
  ContinuationOptions opt;
  opt.path_tolerance = 1e-5;
  opt.parameter_scale = 0.7;
  const Branch<Eigen::VectorXd> b = continue_branch(problem, X0, 0.0, 1.0, opt);
  ASSERT_EQ(b.end, BranchEnd::reached_end) << b.end_detail;
  ASSERT_TRUE(b.path_error_estimated);
  EXPECT_EQ(b.path_tolerance, 1e-5);
  EXPECT_LE(b.max_path_error, 1e-5);
  EXPECT_GT(b.max_path_error, 1e-8);  // the estimate is not empty
  // Every point's true distance from the curve (its angle against the closed form) is within
  // the tolerance.
  for (const auto& pt : b.points) {
    const double off = std::abs(MovingCircle::angle(pt.X, pt.p) - MovingCircle::angle_on_curve(theta0, 0, pt.p));
    EXPECT_LE(off, 1e-5) << "p = " << pt.p;
  }
  ASSERT_EQ(b.special.size(), 1u);
  const auto& h = b.special[0];
  EXPECT_TRUE(h.located);
  EXPECT_TRUE(h.refined);
  const double truth = std::abs(h.p - MovingCircle::hopf_on_curve(theta0, 0));
  EXPECT_GE(h.error, truth);
  EXPECT_LE(h.error, 10 * truth);
  const Branch<Eigen::VectorXd> fine = eighth_step_run(problem, b, X0, 0.0, 1.0, opt);
  ASSERT_EQ(fine.special.size(), 1u);
  expect_honest(h.error, std::abs(h.p - fine.special[0].p), "hopf");
}

TEST(ContinuationPathError, FoldErrorCoversTheFinerRun) {
  const DriftingFold problem;
  const double theta0 = 0.5, z0 = -0.5;
  const Eigen::VectorXd X0 = vec({z0 + std::cos(theta0), std::sin(theta0), z0});
  const double p0 = 1 - z0 * z0 + 0.2 * std::sin(theta0);
  ContinuationOptions opt;
  opt.path_tolerance = 1e-5;
  const Branch<Eigen::VectorXd> b = continue_branch(problem, X0, p0, p0 + 1, opt);
  ASSERT_EQ(b.end, BranchEnd::returned_to_start) << b.end_detail;
  EXPECT_LE(b.max_path_error, 1e-5);
  ASSERT_EQ(b.special.size(), 1u);
  const auto& f = b.special[0];
  EXPECT_EQ(f.type, SpecialPointType::fold);
  EXPECT_TRUE(f.refined);
  const double truth = std::abs(f.p - DriftingFold::fold_on_curve(theta0, z0));
  EXPECT_GE(f.error, truth);
  EXPECT_LE(f.error, 10 * truth);
  const Branch<Eigen::VectorXd> fine = eighth_step_run(problem, b, X0, p0, p0 + 1, opt);
  ASSERT_EQ(fine.special.size(), 1u);
  expect_honest(f.error, std::abs(f.p - fine.special[0].p), "fold");
}

TEST(ContinuationPathError, TighterToleranceTakesShorterStepsAndComesCloser) {
  const MovingCircle problem = moving_circle();
  const Eigen::VectorXd X0 = vec({std::cos(0.5), std::sin(0.5), 0.0});
  double previous_error = INFINITY;
  int previous_steps = 0;
  for (const double tol : {1e-4, 1e-6}) {
    ContinuationOptions opt;
    opt.path_tolerance = tol;
    opt.max_steps = 2000;
    const Branch<Eigen::VectorXd> b = continue_branch(problem, X0, 0.0, 1.0, opt);
    ASSERT_EQ(b.special.size(), 1u);
    const double truth = std::abs(b.special[0].p - MovingCircle::hopf_on_curve(0.5, 0));
    EXPECT_LT(truth, previous_error);
    EXPECT_GT(b.steps, previous_steps);
    previous_error = truth;
    previous_steps = b.steps;
  }
  // Without a family there is no path error: zero, and the fold refined as located.
  const Branch<Eigen::VectorXd> p = continue_branch(Parabola{}, vec({1.0}), 0.0, 2.0);
  ASSERT_EQ(p.special.size(), 1u);
  EXPECT_EQ(p.max_path_error, 0);
  EXPECT_TRUE(p.special[0].refined);
  EXPECT_LE(p.special[0].error, 1e-10);
  // path_tolerance = 0: neither estimated nor refined.
  ContinuationOptions off;
  off.path_tolerance = 0;
  const Branch<Eigen::VectorXd> raw = continue_branch(problem, X0, 0.0, 1.0, off);
  ASSERT_EQ(raw.special.size(), 1u);
  EXPECT_FALSE(raw.path_error_estimated);
  EXPECT_TRUE(raw.special[0].located);
  EXPECT_FALSE(raw.special[0].refined);
  EXPECT_TRUE(std::isnan(raw.special[0].error));
}

}  // namespace
}  // namespace softpinch::analysis
