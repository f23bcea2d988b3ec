// The continuation engine's code (continuation.hpp declares and documents it): included at
// the end of continuation.hpp, not on its own.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <utility>

#include <Eigen/QR>
#include <Eigen/SVD>

#include "softpinch/analysis/continuation.hpp"
#include "softpinch/bracketed_root.hpp"
#include "softpinch/number_text.hpp"

namespace softpinch::analysis {

inline std::string_view branch_end_name(BranchEnd e) noexcept {
  switch (e) {
    case BranchEnd::reached_end: return "reached_end";
    case BranchEnd::max_steps: return "max_steps";
    case BranchEnd::stopped_at_condition: return "stopped_at_condition";
    case BranchEnd::corrector_failed: return "corrector_failed";
    case BranchEnd::step_too_small: return "step_too_small";
    case BranchEnd::returned_to_start: return "returned_to_start";
    case BranchEnd::interrupted: return "interrupted";
    case BranchEnd::invalid_input: return "invalid_input";
    case BranchEnd::error: return "error";
  }
  return "unknown";
}

inline std::string_view special_point_type_name(SpecialPointType t) noexcept {
  return t == SpecialPointType::fold ? "fold" : "hopf";
}

inline std::string_view phase_condition_name(PhaseCondition c) noexcept {
  return c == PhaseCondition::previous ? "previous" : "midpoint";
}

inline int local_error_order(PhaseCondition c) noexcept { return c == PhaseCondition::previous ? 2 : 3; }

template <class Point>
Eigen::VectorXd path_error_at(const BranchPoint<Point>& a, const BranchPoint<Point>& b, double s, PhaseCondition c) {
  const Eigen::VectorXd& Ea = a.path_error_vector;
  const Eigen::VectorXd& Eb = b.path_error_vector;
  if (Ea.size() == 0 || Eb.size() != Ea.size()) return {};
  const double f = b.step > 0 ? std::clamp(s / b.step, 0.0, 1.0) : 1.0;
  // The carried part grows linearly in the step, the step's own error as s^q.
  const Eigen::VectorXd e = b.path_error_step.size() == Ea.size() ? b.path_error_step : Eigen::VectorXd(Eb - Ea);
  return Ea + f * (Eb - Ea - e) + std::pow(f, local_error_order(c)) * e;
}

inline std::optional<PhaseCondition> parse_phase_condition(std::string_view name) noexcept {
  if (name == "previous") return PhaseCondition::previous;
  if (name == "midpoint") return PhaseCondition::midpoint;
  return std::nullopt;
}

template <ContinuationProblem P>
ChartDerivatives chart_derivatives(const P& problem, const typename P::Point& base, const Eigen::VectorXd& w,
                                   double p) noexcept {
  using D = Dual<double>;
  ChartDerivatives out;
  try {
    const int n = problem.dimension();
    const int m = problem.equations();
    if (w.size() != n) {
      out.detail = "chart coordinates have size " + std::to_string(w.size()) + ", not " + std::to_string(n);
      return out;
    }
    out.F.resize(m);
    out.F_w.resize(m, n);
    out.F_p.resize(m);
    Eigen::Matrix<D, Eigen::Dynamic, 1> w_dual(n);
    for (int i = 0; i < n; ++i) w_dual[i] = D(w[i], 0.0);
    for (int j = 0; j <= n; ++j) {
      if (j < n) w_dual[j].der = 1;
      const D p_dual(p, j == n ? 1.0 : 0.0);
      const Eigen::Matrix<D, Eigen::Dynamic, 1> r = problem.residual(base, w_dual, p_dual);
      if (j < n) w_dual[j].der = 0;
      if (r.size() != m) {
        out.detail = "residual has size " + std::to_string(r.size()) + ", not " + std::to_string(m);
        return out;
      }
      for (int i = 0; i < m; ++i) {
        if (j == 0) out.F[i] = r[i].val;
        (j < n ? out.F_w(i, j) : out.F_p[i]) = r[i].der;
      }
    }
    if (!out.F.allFinite() || !out.F_w.allFinite() || !out.F_p.allFinite()) {
      out.detail = "residual or its derivatives not finite";
      return out;
    }
    out.valid = true;
  } catch (const std::exception& e) {
    out.detail = std::string("residual threw: ") + e.what();
  } catch (...) {
    out.detail = "residual threw";
  }
  return out;
}

namespace detail {

// The family's zeros and the rest of a spectrum.
struct SpectrumSplit {
  Eigen::VectorXcd zeros;    // the `family` of smallest modulus
  Eigen::VectorXcd nonzero;  // the rest, by descending real part (then imaginary part)
  double max_modulus = 0;
  double zero_ratio = 0;
  bool zeros_ok = false;
};

inline SpectrumSplit split_spectrum(const Eigen::VectorXcd& all, int family, double zero_tolerance) {
  SpectrumSplit out;
  const int N = static_cast<int>(all.size());
  std::vector<int> idx(N);
  for (int i = 0; i < N; ++i) idx[i] = i;
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return std::abs(all[a]) < std::abs(all[b]); });
  const int zeros = std::min(family, N);
  out.zeros.resize(zeros);
  out.nonzero.resize(N - zeros);
  for (int i = 0; i < zeros; ++i) out.zeros[i] = all[idx[i]];
  for (int i = zeros; i < N; ++i) out.nonzero[i - zeros] = all[idx[i]];
  std::sort(out.nonzero.begin(), out.nonzero.end(), [](const std::complex<double>& a, const std::complex<double>& b) {
    return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag();
  });
  for (int i = 0; i < N; ++i) out.max_modulus = std::max(out.max_modulus, std::abs(all[i]));
  double largest_zero = 0;
  for (int i = 0; i < zeros; ++i) largest_zero = std::max(largest_zero, std::abs(out.zeros[i]));
  out.zero_ratio = out.max_modulus > 0 ? largest_zero / out.max_modulus : 0;
  out.zeros_ok = N >= family && all.allFinite() && largest_zero <= zero_tolerance * out.max_modulus;
  return out;
}

template <ContinuationProblem P>
class ContinuationEngine {
 public:
  using Point = typename P::Point;
  using OnPoint = std::function<bool(const BranchPoint<Point>&)>;

  ContinuationEngine(const P& problem, const ContinuationOptions& opt) : problem_(problem), opt_(opt) {}

  void run(const Point& X0, double p_start, double p_stop, const OnPoint& on_point, Branch<Point>& out);

 private:
  // An accepted point with what its chart needs.
  struct Node {
    BranchPoint<Point> point;
    Eigen::MatrixXd T;  // (n × (n − m)) family basis at X, scaled, orthonormal
  };
  // What the last row of the corrector fixes: the arclength s, or the parameter p.
  struct Target {
    bool fixed_p = false;
    double s = 0;
    double p = 0;
  };
  struct Solve {
    bool ok = false;
    Eigen::VectorXd y;  // (n+1) (u, π) in the chart of the node
    Point X{};
    double p = 0;
    int iterations = 0;
    Eigen::MatrixXd T;  // the phase conditions' basis it was solved with
    std::string detail;
  };
  // A corrector solve at arclength s of a segment, with the value whose root is sought.
  struct Sample {
    double s = 0;
    double g = 0;
    Solve solve;
    std::complex<double> lambda = 0;  // hopf: the tracked eigenvalue
  };
  // Row-normalised scaled Jacobian at one evaluation.
  struct Scaled {
    Eigen::VectorXd F;  // (m)
    Eigen::MatrixXd J;  // (m × (n+1))
  };
  struct Found {
    double s = 0;        // arclength in the segment
    Eigen::VectorXd y;   // the solve in the segment's chart
    double dp_dg = 0;    // across the final bracket (its root function g against p)
    SpecialPoint<Point> point;
  };
  enum class SegmentOutcome { go_on, retry, ended };

  std::optional<Scaled> scaled_jacobian(const Point& base, const Eigen::VectorXd& y, double p, std::string* why) const;
  Eigen::MatrixXd family_basis(const Point& X, double p, const Eigen::MatrixXd& J) const;
  Eigen::VectorXd branch_tangent(const Eigen::MatrixXd& J, const Eigen::MatrixXd& T, const Eigen::VectorXd* previous) const;
  Solve solve(const Node& k, const Target& target, const Eigen::VectorXd& y0);
  Solve newton(const Node& k, const Eigen::MatrixXd& T, const Target& target, Eigen::VectorXd y) const;
  std::optional<Eigen::MatrixXd> phase_basis(const Node& k, double s, std::string* why) const;
  Node evaluate(const Point& X, double p, const Eigen::VectorXd* previous, int iterations, double step) const;
  void add_spectrum(Node& node) const;
  Point point_at(const Node& k, const Eigen::VectorXd& y) const;
  double p_at(const Node& k, const Eigen::VectorXd& y) const { return k.point.p + sigma_ * y[n_]; }
  std::optional<Eigen::VectorXd> tangent_along(const Node& k, const Solve& s) const;
  std::vector<std::complex<double>> upper_half(const Eigen::VectorXcd& nonzero, double max_modulus) const;
  std::vector<std::complex<double>> upper_half(const BranchPoint<Point>& bp) const;
  // Special points (continuation_special_points.hxx).
  Sample start_sample(const Node& k) const;
  std::optional<Sample> sample_at(const Node& k, const std::vector<Sample>& samples, double s);
  Found found_from(SpecialPointType type, const std::optional<BrentOutcome<Sample>>& r, const Sample& a,
                   const Sample& b, const Node& k, const Solve& end_solve, int evaluations) const;
  std::optional<Found> refine_fold(const Node& k, const Solve& end_solve, double s_end);
  std::vector<Found> refine_hopfs(const Node& k, const Node& e, const Solve& end_solve, double s_end);
  // Path error (continuation_path_error.hxx).
  bool has_difference() const;
  Eigen::VectorXd difference(const Point& base, const Point& X) const;
  std::optional<Eigen::VectorXd> local_error(const Node& k, const Solve& end, double s, const Eigen::VectorXd& t_end);
  std::optional<Eigen::VectorXd> transported(const Node& k, const Solve& end, double s, const Eigen::VectorXd& t_end);
  double path_ratio(const Eigen::VectorXd& e, double s) const;
  Eigen::VectorXd segment_path_error(const Node& k, double s, double s_end) const;
  bool segment_has_error(const Node& k) const;
  bool estimate_segment(const Node& k, const Solve& end, double s, const Eigen::VectorXd& t_end);
  void set_path_error(const Node& k, Node& e, double s, double s_end) const;
  void special_point_error(const Node& k, double s_end, Found& f) const;
  // The run, by stage.
  std::string set_up(double p_start, double p_stop, Branch<Point>& out);
  std::optional<Node> start(const Point& X0, const OnPoint& on_point, Branch<Point>& out);
  bool advance(Node& k, double& ds, const OnPoint& on_point, Branch<Point>& out);
  std::optional<Solve> bisect_to_condition(const Node& k, double ds, const Solve& c, const Eigen::VectorXd& predictor,
                                           std::string& reason, double& lo);
  SegmentOutcome finish_segment(Node& k, const Solve& end_solve, Node e, double s_end,
                                std::optional<BranchEnd> pending, const std::string& pending_detail,
                                const OnPoint& on_point, Branch<Point>& out);

  const P& problem_;
  ContinuationOptions opt_;
  int n_ = 0, m_ = 0;
  Eigen::VectorXd W_;
  double sigma_ = 1;
  double p_start_ = 0, p_stop_ = 0;
  double dir_ = 0;      // sign of p_stop − p_start
  double length_ = 0;   // |p_stop − p_start|
  int solves_ = 0;
  int folds_passed_ = 0;
  bool estimate_ = false;        // the path error is estimated (and controlled)
  int order_ = 3;                // q of the local error
  double path_length_ = 1;       // L of the step's share of the tolerance
  Eigen::VectorXd segment_error_;    // e of the segment being finished, at its s_end
  Eigen::VectorXd segment_carried_;  // E_k carried to its s_end
};

template <ContinuationProblem P>
auto ContinuationEngine<P>::scaled_jacobian(const Point& base, const Eigen::VectorXd& y, double p,
                                            std::string* why) const -> std::optional<Scaled> {
  const ChartDerivatives d = chart_derivatives(problem_, base, Eigen::VectorXd(W_.cwiseProduct(y.head(n_))), p);
  if (!d.valid) {
    if (why) *why = d.detail;
    return std::nullopt;
  }
  Scaled s;
  s.J.resize(m_, n_ + 1);
  s.J.leftCols(n_) = d.F_w * W_.asDiagonal();
  s.J.col(n_) = sigma_ * d.F_p;
  s.F = d.F;
  for (int i = 0; i < m_; ++i) {
    const double r = s.J.row(i).norm();
    if (r > 0) {
      s.J.row(i) /= r;
      s.F[i] /= r;
    }
  }
  return s;
}

template <ContinuationProblem P>
Eigen::MatrixXd ContinuationEngine<P>::family_basis(const Point& X, double p, const Eigen::MatrixXd& J) const {
  const int family = n_ - m_;
  if (family == 0) return Eigen::MatrixXd(n_, 0);
  // A problem may name its own phase conditions Φ(X) w = 0 (n − m rows in the chart's
  // coordinates): in scaled units Φ W u = 0, i.e. Tᵀu = 0 with T an orthonormal basis of the
  // columns of W Φᵀ. An empty Φ means the default, the family's normal.
  if constexpr (requires { { problem_.phase_rows(X, p) } -> std::convertible_to<Eigen::MatrixXd>; }) {
    const Eigen::MatrixXd phi = problem_.phase_rows(X, p);
    if (phi.rows() == family && phi.cols() == n_) {
      const Eigen::MatrixXd B = W_.asDiagonal() * phi.transpose();
      const Eigen::HouseholderQR<Eigen::MatrixXd> qr(B);
      return qr.householderQ() * Eigen::MatrixXd::Identity(n_, family);
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J.leftCols(n_), Eigen::ComputeFullV);
  return svd.matrixV().rightCols(family);
}

template <ContinuationProblem P>
Eigen::VectorXd ContinuationEngine<P>::branch_tangent(const Eigen::MatrixXd& J, const Eigen::MatrixXd& T,
                                                      const Eigen::VectorXd* previous) const {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n_, n_ + 1);
  A.topRows(m_) = J;
  A.bottomLeftCorner(n_ - m_, n_) = T.transpose();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  Eigen::VectorXd t = svd.matrixV().col(n_);
  t.normalize();
  if (previous ? t.dot(*previous) < 0 : t[n_] * dir_ < 0) t = -t;
  return t;
}

template <ContinuationProblem P>
auto ContinuationEngine<P>::point_at(const Node& k, const Eigen::VectorXd& y) const -> Point {
  return problem_.retract(k.point.X, Eigen::VectorXd(W_.cwiseProduct(y.head(n_))));
}

template <ContinuationProblem P>
void ContinuationEngine<P>::add_spectrum(Node& node) const {
  BranchPoint<Point>& bp = node.point;
  const SpectrumSplit sp = split_spectrum(problem_.spectrum(bp.X, bp.p), n_ - m_, opt_.zero_tolerance);
  bp.eigenvalues = sp.nonzero;
  bp.zero_eigenvalues = sp.zeros;
  bp.zero_ratio = sp.zero_ratio;
  bp.zeros_ok = sp.zeros_ok;
  bp.spectral_abscissa = -std::numeric_limits<double>::infinity();
  for (const auto& l : sp.nonzero) bp.spectral_abscissa = std::max(bp.spectral_abscissa, l.real());
  bp.stable = sp.nonzero.allFinite() && bp.spectral_abscissa < 0;
}

template <ContinuationProblem P>
std::optional<Eigen::VectorXd> ContinuationEngine<P>::tangent_along(const Node& k, const Solve& s) const {
  const std::optional<Scaled> sc = scaled_jacobian(k.point.X, s.y, s.p, nullptr);
  if (!sc) return std::nullopt;
  return branch_tangent(sc->J, s.T, &k.point.tangent);
}

template <ContinuationProblem P>
std::vector<std::complex<double>> ContinuationEngine<P>::upper_half(const Eigen::VectorXcd& nonzero,
                                                                    double max_modulus) const {
  std::vector<std::complex<double>> out;
  for (const auto& l : nonzero)
    if (l.imag() > opt_.complex_tolerance * max_modulus) out.push_back(l);
  return out;
}

template <ContinuationProblem P>
std::vector<std::complex<double>> ContinuationEngine<P>::upper_half(const BranchPoint<Point>& bp) const {
  double max_modulus = 0;
  for (const auto& l : bp.eigenvalues) max_modulus = std::max(max_modulus, std::abs(l));
  for (const auto& l : bp.zero_eigenvalues) max_modulus = std::max(max_modulus, std::abs(l));
  return upper_half(bp.eigenvalues, max_modulus);
}

// The sizes, scales and options checked ("" when they are fine, else why not), and the
// branch's constants set.
template <ContinuationProblem P>
std::string ContinuationEngine<P>::set_up(double p_start, double p_stop, Branch<Point>& out) {
  n_ = problem_.dimension();
  m_ = problem_.equations();
  if (n_ < 1 || m_ < 1 || m_ > n_) return "need 1 ≤ equations ≤ dimension";
  W_ = problem_.scales();
  if (W_.size() != n_ || !W_.allFinite() || (W_.array() <= 0).any()) return "scales must be n finite positive numbers";
  if (!std::isfinite(p_start) || !std::isfinite(p_stop)) return "p_start and p_stop must be finite";
  const ContinuationOptions& o = opt_;
  if (!(o.ds > 0 && o.ds_min > 0 && o.ds_max >= o.ds_min && o.max_steps >= 0 && o.max_newton >= 1 &&
        o.newton_tolerance > 0 && o.residual_tolerance > 0 && o.refine_tolerance > 0 && o.zero_tolerance >= 0 &&
        o.complex_tolerance >= 0 && o.max_tangent_angle > 0 && o.step_growth >= 1 && o.max_refine >= 1 &&
        o.parameter_scale >= 0 && std::isfinite(o.parameter_scale) && o.path_tolerance >= 0 &&
        std::isfinite(o.path_tolerance)))
    return "continuation options out of range";
  order_ = local_error_order(o.phase);
  estimate_ = o.path_tolerance > 0 && n_ > m_;
  if (estimate_ && !has_difference()) return "path_tolerance needs problem.difference(base, X) on a family";
  sigma_ = o.parameter_scale > 0 ? o.parameter_scale : (p_start != 0 ? std::abs(p_start) : 1.0);
  p_start_ = p_start;
  p_stop_ = p_stop;
  dir_ = p_stop > p_start ? 1.0 : (p_stop < p_start ? -1.0 : 0.0);
  length_ = std::abs(p_stop - p_start);
  path_length_ = std::max(1.0, length_ / sigma_);
  out.parameter_scale = sigma_;
  out.path_tolerance = estimate_ ? o.path_tolerance : 0;
  out.path_error_estimated = estimate_ || n_ == m_;
  out.scales = W_;
  return {};
}

// The branch's first point: X0 polished at p_start within its own phase conditions, with its
// spectrum, recorded; nullopt when the branch ends there (out.end says how).
template <ContinuationProblem P>
auto ContinuationEngine<P>::start(const Point& X0, const OnPoint& on_point, Branch<Point>& out) -> std::optional<Node> {
  Point X = X0;
  int iterations = 0;
  if (opt_.polish_start) {
    Node chart = evaluate(X0, p_start_, nullptr, 0, 0);
    const Solve s = solve(chart, Target{true, 0, p_start_}, Eigen::VectorXd::Zero(n_ + 1));
    out.corrector_solves = solves_;
    if (!s.ok) {
      out.end = BranchEnd::invalid_input;
      out.end_detail = "the start point is not an equilibrium at p = " + format_digits(p_start_, 6) + ": " + s.detail;
      return std::nullopt;
    }
    X = s.X;
    iterations = s.iterations;
  }
  if (std::string reason = problem_.stop_reason(X, p_start_); !reason.empty()) {
    out.end = BranchEnd::stopped_at_condition;
    out.end_detail = std::move(reason);
    return std::nullopt;
  }
  Node k = evaluate(X, p_start_, nullptr, iterations, 0);
  add_spectrum(k);
  if (estimate_ || n_ == m_) {  // the continuous curve is the one through the start
    k.point.path_error_vector = Eigen::VectorXd::Zero(n_ + 1);
    k.point.path_error = 0;
  }
  out.points.push_back(k.point);
  if (on_point && !on_point(out.points.back())) {
    out.end = BranchEnd::interrupted;
    out.end_detail = "on_point returned false";
    return std::nullopt;
  }
  if (dir_ == 0) {
    out.end = BranchEnd::reached_end;
    return std::nullopt;
  }
  return k;
}

// Bisection on the arclength of the step from k to ds, whose end (C, or PREDICTOR where C
// failed) is not admissible, to the boundary of the admissible set: the last admissible
// solve, at arclength LO; nullopt when there is none. REASON: the condition met, the last one
// seen.
template <ContinuationProblem P>
auto ContinuationEngine<P>::bisect_to_condition(const Node& k, double ds, const Solve& c,
                                                const Eigen::VectorXd& predictor, std::string& reason, double& lo)
    -> std::optional<Solve> {
  lo = 0;
  double hi = ds;
  Eigen::VectorXd y_lo = Eigen::VectorXd::Zero(n_ + 1), y_hi = c.ok ? c.y : predictor;
  std::optional<Solve> best;
  for (int it = 0; hi - lo > opt_.refine_tolerance && it < opt_.max_refine; ++it) {
    const double mid = 0.5 * (lo + hi);
    const Eigen::VectorXd y0 = y_lo + (mid - lo) / (hi - lo) * (y_hi - y_lo);
    Solve sm = solve(k, Target{false, mid, 0}, y0);
    std::string r = sm.ok ? problem_.stop_reason(sm.X, sm.p) : problem_.stop_reason(point_at(k, y0), p_at(k, y0));
    if (sm.ok && r.empty()) {
      lo = mid;
      y_lo = sm.y;
      best = std::move(sm);
    } else {
      hi = mid;
      y_hi = sm.ok ? sm.y : y0;
      if (!r.empty()) reason = std::move(r);
    }
  }
  return best;
}

// One accepted step from k (ds halved on every failed try, grown after an easy one); false
// when the branch ended (out.end says how).
template <ContinuationProblem P>
bool ContinuationEngine<P>::advance(Node& k, double& ds, const OnPoint& on_point, Branch<Point>& out) {
  const ContinuationOptions& o = opt_;
  std::string last_failure;
  bool turned = false;
  auto retry = [&](std::string why) {
    ds *= 0.5;
    ++out.rejected_steps;
    last_failure = std::move(why);
  };
  SegmentOutcome outcome = SegmentOutcome::retry;
  while (outcome == SegmentOutcome::retry) {
    if (ds < o.ds_min) {
      out.end = turned ? BranchEnd::step_too_small : BranchEnd::corrector_failed;
      out.end_detail = "at p = " + format_digits(k.point.p, 6) + ", step below ds_min: " + last_failure;
      return false;
    }
    const Eigen::VectorXd predictor = ds * k.point.tangent;
    const Solve c = solve(k, Target{false, ds, 0}, predictor);
    std::string reason = c.ok ? problem_.stop_reason(c.X, c.p)
                              : problem_.stop_reason(point_at(k, predictor), p_at(k, predictor));
    if (!reason.empty()) {
      double lo = 0;
      const std::optional<Solve> best = bisect_to_condition(k, ds, c, predictor, reason, lo);
      if (!best) {
        out.end = BranchEnd::stopped_at_condition;
        out.end_detail = reason;
        return false;
      }
      Node e = evaluate(best->X, best->p, &k.point.tangent, best->iterations, lo);
      if (estimate_ && !estimate_segment(k, *best, lo, e.point.tangent)) {
        segment_error_ = Eigen::VectorXd::Constant(n_ + 1, std::numeric_limits<double>::quiet_NaN());
        segment_carried_ = segment_error_;
      }
      outcome = finish_segment(k, *best, std::move(e), lo, BranchEnd::stopped_at_condition, reason, on_point, out);
      if (outcome == SegmentOutcome::retry) retry("could not land on the end of the parameter range");
      continue;
    }
    if (!c.ok) {
      retry(c.detail);
      turned = false;
      continue;
    }
    Node e = evaluate(c.X, c.p, &k.point.tangent, c.iterations, ds);
    const double angle = std::acos(std::clamp(e.point.tangent.dot(k.point.tangent), -1.0, 1.0));
    if (angle > o.max_tangent_angle) {
      retry("the tangent turned by " + format_digits(angle, 6) + " rad");
      turned = true;
      continue;
    }
    // The path's own error (header "Path error"): a step whose local error is above its share
    // of path_tolerance is retried shorter.
    double path_factor = o.step_growth;
    if (estimate_) {
      if (!estimate_segment(k, c, ds, e.point.tangent)) {
        retry("a step of the path-error estimate failed");
        turned = false;
        continue;
      }
      const double ratio = path_ratio(segment_error_, ds);
      path_factor = std::clamp(0.9 * std::pow(ratio, -1.0 / (order_ - 1)), 0.2, o.step_growth);
      if (ratio > 1) {
        ds *= std::min(path_factor, 0.9);
        ++out.rejected_steps;
        last_failure = "the path error " + format_digits(segment_error_.lpNorm<Eigen::Infinity>(), 3) +
                       " is above its share of path_tolerance";
        turned = false;
        continue;
      }
    }
    const double used = ds;
    outcome = finish_segment(k, c, std::move(e), used, std::nullopt, std::string(), on_point, out);
    if (outcome == SegmentOutcome::retry) {
      retry("could not land on the end of the parameter range");
      turned = false;
    } else {
      const bool easy = c.iterations <= o.easy_newton && angle <= 0.5 * o.max_tangent_angle;
      ds = std::min({easy ? ds * o.step_growth : ds, ds * path_factor, o.ds_max});
    }
  }
  return outcome == SegmentOutcome::go_on;
}

template <ContinuationProblem P>
void ContinuationEngine<P>::run(const Point& X0, double p_start, double p_stop, const OnPoint& on_point,
                                Branch<Point>& out) {
  if (std::string why = set_up(p_start, p_stop, out); !why.empty()) {
    out.end = BranchEnd::invalid_input;
    out.end_detail = std::move(why);
    return;
  }
  std::optional<Node> k = start(X0, on_point, out);
  if (!k) return;
  double ds = std::clamp(opt_.ds, opt_.ds_min, opt_.ds_max);
  while (out.steps < opt_.max_steps) {
    if (!advance(*k, ds, on_point, out)) {
      out.corrector_solves = solves_;
      return;
    }
  }
  out.end = BranchEnd::max_steps;
  out.end_detail = std::to_string(opt_.max_steps) + " steps";
  out.corrector_solves = solves_;
}

template <class Point>
void summarise_path_error(Branch<Point>& out) {
  if (!out.path_error_estimated) return;
  double worst = 0;
  for (const auto& pt : out.points) worst = std::max(worst, pt.path_error);  // NaN (a failed estimate) is kept below
  for (const auto& pt : out.points)
    if (!(pt.path_error >= 0)) worst = std::numeric_limits<double>::quiet_NaN();
  out.max_path_error = worst;
}

}  // namespace detail

template <ContinuationProblem P>
Branch<typename P::Point> continue_branch(
    const P& problem, const typename P::Point& X0, double p_start, double p_stop, const ContinuationOptions& opt,
    const std::function<bool(const BranchPoint<typename P::Point>&)>& on_point) noexcept {
  Branch<typename P::Point> out;
  try {
    detail::ContinuationEngine<P> engine(problem, opt);
    engine.run(X0, p_start, p_stop, on_point, out);
    detail::summarise_path_error(out);
  } catch (const Interrupted&) {
    out.end = BranchEnd::interrupted;
    out.end_detail = "a stop was requested";
  } catch (const std::exception& e) {
    out.end = BranchEnd::error;
    out.end_detail = e.what();
  } catch (...) {
    out.end = BranchEnd::error;
    out.end_detail = "unknown exception";
  }
  return out;
}

}  // namespace softpinch::analysis

#include "softpinch/analysis/continuation_special_points.hxx"
#include "softpinch/analysis/continuation_corrector.hxx"
#include "softpinch/analysis/continuation_path_error.hxx"
