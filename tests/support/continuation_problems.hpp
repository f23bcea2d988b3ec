// Problems whose branches, folds and Hopf points are known in closed form, for the tests of
// pseudo-arclength continuation (analysis/continuation.hpp): test_continuation.cpp (folds,
// families, phase conditions) and test_continuation_ends.cpp (zeros, Hopf points, stops,
// failures, derivatives).
//
// Tolerances, stated once:
//   kRefine   special points and condition boundaries: the engine's refine_tolerance (1e-10,
//             relative in p; X in scaled units)
//   kOnBranch |F| at a converged point and closed-form coordinates of branch points (rounding
//             is ~1e-16; Newton stops at updates ≤ 1e-9 whose square is far below this)
//   kFd       exact derivative vs central differences with h = 1e-6: O(h²) truncation plus
//             O(ε/h) rounding, relative to the largest entry
#pragma once

#include <cmath>
#include <functional>
#include <complex>
#include <initializer_list>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "softpinch/analysis/continuation.hpp"

namespace softpinch::analysis::test_problems {

inline constexpr double kRefine = 1e-10;
inline constexpr double kOnBranch = 1e-12;
inline constexpr double kFd = 1e-8;

template <class S>
using VecS = Eigen::Matrix<S, Eigen::Dynamic, 1>;

// Problems on Rⁿ (X ⊞ w = X + w). Derived provides field(x, p) (the balance F) and
// spectrum_at(x, p) (the linearised dynamics' eigenvalues).
template <class Derived, int N, int M>
struct VectorProblem {
  using Point = Eigen::VectorXd;
  Eigen::VectorXd W = Eigen::VectorXd::Ones(N);
  std::function<std::string(const Point&, double)> stop;

  int dimension() const { return N; }
  int equations() const { return M; }
  template <class S>
  VecS<S> residual(const Point& base, const VecS<S>& w, const S& p) const {
    return static_cast<const Derived&>(*this).field(VecS<S>(base.template cast<S>() + w), p);
  }
  Point retract(const Point& base, const Eigen::VectorXd& w) const { return base + w; }
  Eigen::VectorXd difference(const Point& base, const Point& X) const { return X - base; }
  Eigen::VectorXd scales() const { return W; }
  Eigen::VectorXcd spectrum(const Point& X, double p) const {
    return static_cast<const Derived&>(*this).spectrum_at(X, p);
  }
  std::string stop_reason(const Point& X, double p) const { return stop ? stop(X, p) : std::string(); }
  double residual_norm(const Point& X, double p) const {
    return static_cast<const Derived&>(*this).field(X, p).template lpNorm<Eigen::Infinity>();
  }
};

// F = x² + p − c; ẋ = −F, λ = −2x. Fold at p = c, x = 0.
struct Parabola : VectorProblem<Parabola, 1, 1> {
  double c = 1;
  double throw_above = std::numeric_limits<double>::infinity();  // the residual throws for p above this
  bool spectrum_throws = false;
  template <class S>
  VecS<S> field(const VecS<S>& x, const S& p) const {
    if (value_of(p) > throw_above) throw std::runtime_error("outside the model");
    VecS<S> F(1);
    F[0] = x[0] * x[0] + p - c;
    return F;
  }
  Eigen::VectorXcd spectrum_at(const Eigen::VectorXd& x, double) const {
    if (spectrum_throws) throw std::runtime_error("no spectrum here");
    return Eigen::VectorXcd::Constant(1, -2 * x[0]);
  }
};

// F = (y − x², p + y − 1): y = 1 − p, x = ±√(1 − p); F_w = [[−2x, 1], [0, 1]] loses one rank
// at the fold p = 1, X = 0. ẋ = −F: spectrum {2x, −1}.
struct TwoEquationFold : VectorProblem<TwoEquationFold, 2, 2> {
  template <class S>
  VecS<S> field(const VecS<S>& x, const S& p) const {
    VecS<S> F(2);
    F[0] = x[1] - x[0] * x[0];
    F[1] = p + x[1] - 1.0;
    return F;
  }
  Eigen::VectorXcd spectrum_at(const Eigen::VectorXd& x, double) const {
    Eigen::VectorXcd l(2);
    l << 2 * x[0], -1.0;
    return l;
  }
};

// F = x² + y² + p − 1: at fixed p a circle of equilibria; p|M has its maximum 1 at the origin.
// Gradient dynamics ẋ = −F_wᵀF: spectrum {0, −4r²}.
struct Paraboloid : VectorProblem<Paraboloid, 2, 1> {
  template <class S>
  VecS<S> field(const VecS<S>& x, const S& p) const {
    VecS<S> F(1);
    F[0] = x[0] * x[0] + x[1] * x[1] + p - 1.0;
    return F;
  }
  Eigen::VectorXcd spectrum_at(const Eigen::VectorXd& x, double) const {
    Eigen::VectorXcd l(2);
    l << 0.0, -4 * x.squaredNorm();
    return l;
  }
};

// F = (x² + y² − (1 + p)², z − p²): at fixed p the circle of radius 1 + p at height p².
// Gradient dynamics ẋ = −F_wᵀF: spectrum eig(−F_wᵀF_w) = {0, −4r², −1}.
struct CircleFamily : VectorProblem<CircleFamily, 3, 2> {
  template <class S>
  VecS<S> field(const VecS<S>& x, const S& p) const {
    VecS<S> F(2);
    F[0] = x[0] * x[0] + x[1] * x[1] - (1.0 + p) * (1.0 + p);
    F[1] = x[2] - p * p;
    return F;
  }
  static Eigen::Matrix<double, 2, 3> F_w(const Eigen::VectorXd& x) {
    Eigen::Matrix<double, 2, 3> J;
    J << 2 * x[0], 2 * x[1], 0, 0, 0, 1;
    return J;
  }
  Eigen::VectorXcd spectrum_at(const Eigen::VectorXd& x, double) const {
    const Eigen::Matrix<double, 2, 3> J = F_w(x);
    const Eigen::Matrix3d A = -J.transpose() * J;
    return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(A).eigenvalues().cast<std::complex<double>>();
  }
};

// The Brusselator with a = 2 and b = p: equilibrium (a, p/a), Jacobian
// [[p − 1, a²], [−p, −a²]]: trace p − 1 − a², determinant a². Hopf at p = 1 + a² = 5 with
// eigenvalues ±i a = ±2i. The spectrum comes from the Jacobian at the point, not the closed form.
// Family (N = 3): a third coordinate z the balance does not see (ż = 0): one zero eigenvalue.
template <int N>
struct Brusselator : VectorProblem<Brusselator<N>, N, 2> {
  static constexpr double a = 2;
  template <class S>
  VecS<S> field(const VecS<S>& x, const S& p) const {
    VecS<S> F(2);
    F[0] = a - (p + 1.0) * x[0] + x[0] * x[0] * x[1];
    F[1] = p * x[0] - x[0] * x[0] * x[1];
    return F;
  }
  Eigen::VectorXcd spectrum_at(const Eigen::VectorXd& x, double p) const {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(N, N);
    J(0, 0) = -(p + 1) + 2 * x[0] * x[1];
    J(0, 1) = x[0] * x[0];
    J(1, 0) = p - 2 * x[0] * x[1];
    J(1, 1) = -x[0] * x[0];
    return Eigen::EigenSolver<Eigen::MatrixXd>(J, false).eigenvalues();
  }
};

// A point on the circle, stored as the unit vector (cos φ, sin φ); X ⊞ w rotates it by w.
// F = cos φ − (1 − p); φ̇ = −F, λ = sin φ. Folds at p = 0 (φ = 0) and p = 2 (φ = π).
struct CircleFold {
  using Point = Eigen::Vector2d;
  int dimension() const { return 1; }
  int equations() const { return 1; }
  template <class S>
  VecS<S> residual(const Point& base, const VecS<S>& w, const S& p) const {
    using std::cos;
    using std::sin;
    VecS<S> F(1);
    F[0] = base[0] * cos(w[0]) - base[1] * sin(w[0]) - (1.0 - p);
    return F;
  }
  Point retract(const Point& base, const Eigen::VectorXd& w) const {
    const double c = std::cos(w[0]), s = std::sin(w[0]);
    return Point(base[0] * c - base[1] * s, base[1] * c + base[0] * s);
  }
  Eigen::VectorXd scales() const { return Eigen::VectorXd::Constant(1, 0.5); }
  Eigen::VectorXcd spectrum(const Point& X, double) const { return Eigen::VectorXcd::Constant(1, X[1]); }
  std::string stop_reason(const Point&, double) const { return {}; }
  double residual_norm(const Point& X, double p) const { return std::abs(X[0] - (1 - p)); }
};

// Transcendental in x and p, for the derivative check.
struct Mixed : VectorProblem<Mixed, 3, 2> {
  template <class S>
  VecS<S> field(const VecS<S>& x, const S& p) const {
    using std::exp;
    using std::sin;
    using std::sqrt;
    VecS<S> F(2);
    F[0] = sin(p * x[0]) * x[1] + exp(p * x[2]) - p * p;
    F[1] = x[0] * x[1] * x[2] * p + sqrt(1.0 + p * p * x[0] * x[0]);
    return F;
  }
  Eigen::VectorXcd spectrum_at(const Eigen::VectorXd&, double) const { return Eigen::VectorXcd::Zero(3); }
};

// The circle (x − p)² + y² = 1 at height z = p, moving with p. The curve orthogonal to the
// family (the branch's limit as ds → 0) has X' ⊥ e_θ, i.e. θ' = sin θ with θ the angle about
// the centre: tan(θ/2) = tan(θ₀/2) e^(p − p₀). The spectrum {0, (θ − θ_H) ± i} (the family's
// zero and a pair crossing at θ = θ_H) puts a Hopf point at p_H = p₀ + ln(tan(θ_H/2)/tan(θ₀/2)).
struct MovingCircle : VectorProblem<MovingCircle, 3, 2> {
  static constexpr double theta_hopf = 1.0;
  template <class S>
  VecS<S> field(const VecS<S>& x, const S& p) const {
    VecS<S> F(2);
    F[0] = (x[0] - p) * (x[0] - p) + x[1] * x[1] - 1.0;
    F[1] = x[2] - p;
    return F;
  }
  static double angle(const Eigen::VectorXd& x, double p) { return std::atan2(x[1], x[0] - p); }
  Eigen::VectorXcd spectrum_at(const Eigen::VectorXd& x, double p) const {
    const double re = angle(x, p) - theta_hopf;
    Eigen::VectorXcd l(3);
    l << 0.0, std::complex<double>(re, 1.0), std::complex<double>(re, -1.0);
    return l;
  }
  static double angle_on_curve(double theta0, double p0, double p) {
    return 2 * std::atan(std::tan(theta0 / 2) * std::exp(p - p0));
  }
  static double hopf_on_curve(double theta0, double p0) {
    return p0 + std::log(std::tan(theta_hopf / 2) / std::tan(theta0 / 2));
  }
};

// A fold with a drifting family: the circle (x − c)² + y² = 1 about the centre c = z, with
// z² + p − 1 − y/5 = 0, and the phase condition of a rolling disc: no step round the circle's
// current centre, e_θᵀ Δ = 0 with e_θ = (−y, x − z, 0) (phase_rows). So θ, the angle about the
// centre, moves only as the centre does: θ' = sin θ per unit of z, tan(θ/2) = tan(θ₀/2)
// e^(z − z₀), as MovingCircle. Along the branch z rises through 0 and p turns back where
// 2z = y'(z)/5 = sin θ cos θ / 5: the fold's p, 1 − z² + sin θ / 5 there, depends on the path.
struct DriftingFold : VectorProblem<DriftingFold, 3, 2> {
  template <class S>
  VecS<S> field(const VecS<S>& x, const S& p) const {
    VecS<S> F(2);
    F[0] = (x[0] - x[2]) * (x[0] - x[2]) + x[1] * x[1] - 1.0;
    F[1] = x[2] * x[2] + p - 1.0 - 0.2 * x[1];
    return F;
  }
  Eigen::MatrixXd phase_rows(const Eigen::VectorXd& x, double) const {
    Eigen::MatrixXd phi(1, 3);
    phi << -x[1], x[0] - x[2], 0.0;
    return phi;
  }
  Eigen::VectorXcd spectrum_at(const Eigen::VectorXd&, double) const {
    Eigen::VectorXcd l(3);
    l << 0.0, -1.0, -2.0;
    return l;
  }
  // The continuous curve's fold from θ0 at z0: z* = sin θ cos θ / 10 by fixed-point iteration.
  static double fold_on_curve(double theta0, double z0) {
    double z = 0;
    for (int i = 0; i < 200; ++i) {
      const double th = 2 * std::atan(std::tan(theta0 / 2) * std::exp(z - z0));
      z = 0.1 * std::sin(th) * std::cos(th);
    }
    const double th = 2 * std::atan(std::tan(theta0 / 2) * std::exp(z - z0));
    return 1 - z * z + 0.2 * std::sin(th);
  }
};

static_assert(ContinuationProblem<Parabola>);
static_assert(ContinuationProblem<CircleFold>);
static_assert(ContinuationProblem<Brusselator<3>>);

inline Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(v.size()));
  int i = 0;
  for (double d : v) x[i++] = d;
  return x;
}

template <class Point>
void expect_arclength_order(const Branch<Point>& b) {
  for (std::size_t i = 1; i < b.points.size(); ++i) EXPECT_GT(b.points[i].arclength, b.points[i - 1].arclength);
  for (std::size_t i = 1; i < b.special.size(); ++i) EXPECT_GE(b.special[i].arclength, b.special[i - 1].arclength);
  for (const auto& s : b.special) {
    ASSERT_GE(s.after_point, 0);
    ASSERT_LT(s.after_point + 1, static_cast<int>(b.points.size()));
    EXPECT_GE(s.arclength, b.points[s.after_point].arclength);
    EXPECT_LE(s.arclength, b.points[s.after_point + 1].arclength);
  }
}

}  // namespace softpinch::analysis::test_problems
