#include "softpinch/analysis/closed_loop_orbit.hpp"

#include <cmath>

#include "softpinch/analysis/balance.hpp"
#include "softpinch/analysis/family_member.hpp"
#include "softpinch/analysis/section_return.hpp"
#include "softpinch/analysis/stability.hpp"

namespace softpinch::analysis {

namespace {

constexpr int kSection16 = StateIndex::nu + 4;  // ω_X in the state
using Mat16x14 = Eigen::Matrix<double, kNy, 14>;
using Mat14x16 = Eigen::Matrix<double, 14, kNy>;

// E(y): ∂(y ⊞ δ)/∂δ at δ = 0.
Mat16x14 chart_derivative(const StateVector<double>& y) {
  Mat16x14 E = Mat16x14::Zero();
  E.block<6, 6>(0, 0).setIdentity();
  E.block<5, 5>(StateIndex::nu, 9).setIdentity();
  const Vec4<double> quat = y.segment<4>(StateIndex::quat);
  for (int j = 0; j < 3; ++j) {
    Vec4<double> e = Vec4<double>::Zero();
    e[1 + j] = 0.5;
    E.block<4, 1>(StateIndex::quat, 6 + j) = quaternion_multiply(quat, e);
  }
  return E;
}

// L(y): δ from a state increment (the left inverse of E(y) on |quat| = 1).
Mat14x16 chart_inverse(const StateVector<double>& y) {
  Mat14x16 L = Mat14x16::Zero();
  L.block<6, 6>(0, 0).setIdentity();
  L.block<5, 5>(9, StateIndex::nu).setIdentity();
  Vec4<double> conj = y.segment<4>(StateIndex::quat);
  conj.tail<3>() *= -1;
  for (int j = 0; j < 4; ++j) {
    Vec4<double> e = Vec4<double>::Zero();
    e[j] = 1;
    L.block<3, 1>(6, StateIndex::quat + j) = 2 * quaternion_multiply(conj, e).tail<3>();
  }
  return L;
}

Eigen::VectorXd tangent_field(const Model& m, const StateVector<double>& y) {
  Workspace<double> ws;
  StateVector<double> f;
  closed_loop_rhs(m, y, ws, f);
  return chart_inverse(y) * f;
}

}  // namespace

Eigen::VectorXd state_difference(const StateVector<double>& y, const StateVector<double>& z) {
  Eigen::VectorXd d(14);
  d.head<9>() = local_difference(configuration_of(y), configuration_of(z));
  d.tail<5>() = z.segment<5>(StateIndex::nu) - y.segment<5>(StateIndex::nu);
  return d;
}

Eigen::VectorXd ClosedLoopOrbitProblem::scale() const {
  Eigen::VectorXd s = Eigen::VectorXd::Ones(14);
  s.segment<3>(3).setConstant(0.01);
  return s;
}

ClosedLoopOrbitProblem::Point ClosedLoopOrbitProblem::retract(const Point& y, const Eigen::VectorXd& delta) const {
  const Vec9<double> dX = delta.head<9>();
  Point out = make_state(analysis::retract(configuration_of(y), dX),
                         Vec5<double>(y.segment<5>(StateIndex::nu) + delta.tail<5>()), y[StateIndex::dissipated]);
  out.segment<4>(StateIndex::quat).normalize();
  return out;
}

Eigen::VectorXd ClosedLoopOrbitProblem::difference(const Point& y, const Point& z) const {
  return state_difference(y, z);
}

ReturnStep ClosedLoopOrbitProblem::step(const Point& y) const {
  const Model& m = *m_;
  Workspace<double> ws, probe;
  JacobianWorkspace jws;
  auto field = [&](const Point& x, Point& f) { closed_loop_rhs(m, x, ws, f); };
  auto jacobian = [&](const Point& x, StateMatrix& J) { closed_loop_state_jacobian(m, x, jws, J); };
  auto project = [](Point& x) { x.segment<4>(StateIndex::quat).normalize(); };
  auto check = [&](const Point& x) -> std::string {
    evaluate_state(m, x, probe);
    const Margins mg = physical_margins(m, probe.geo);
    for (int j = 0; j < kNumMargins; ++j)
      if (!(mg.value[j] > 0)) return "the grasp failed: " + std::string(status_name(Margins::status_of(j)));
    return {};
  };
  Point y0 = y;
  y0[kSection16] = 0;
  const VariationalReturn<kNy, 14> r =
      variational_return<kNy, 14>(field, jacobian, project, check, y0, chart_derivative(y0), kSection16, control_);
  ReturnStep st;
  st.ok = r.returned;
  st.failure = r.failure;
  if (!st.ok) return st;
  st.period = r.period;
  st.residual = state_difference(y0, r.y);
  st.residual[13] = 0;
  st.monodromy = chart_inverse(r.y) * r.phi;
  st.field_start = tangent_field(m, y0);
  st.field_return = tangent_field(m, r.y);
  return st;
}

Eigen::VectorXd ClosedLoopOrbitProblem::pins(const Point& y) const {
  const MemberCoordinates c = member_coordinates(*m_, configuration_of(y));
  Eigen::VectorXd p(kOrbitPins);
  p << c.dY, c.dZ, c.Zc, c.spin_angle, state_energy(*m_, y);
  return p;
}

Eigen::MatrixXd ClosedLoopOrbitProblem::pin_gradient(const Point& y) const {
  const Eigen::VectorXd s = scale();
  Eigen::MatrixXd G(kOrbitPins, 14);
  for (int j = 0; j < 14; ++j) {
    const double h = 1e-6 * s[j];
    Eigen::VectorXd d = Eigen::VectorXd::Zero(14);
    d[j] = h;
    const Eigen::VectorXd plus = pins(retract(y, d));
    d[j] = -h;
    const Eigen::VectorXd minus = pins(retract(y, d));
    G.col(j) = (plus - minus) / (2 * h);
  }
  return G;
}

FamilyMember period_member(const Model& m, const StateVector<double>& y) {
  const Configuration<double> X0 = configuration_of(y);
  Vec9<double> sum = Vec9<double>::Zero(), prev = Vec9<double>::Zero();
  double t_prev = 0, span = 0;
  bool first = true;
  next_return(m, y, ReturnOptions{}, [&](double t, const StateVector<double>& z) {
    const Vec9<double> d = local_difference(X0, configuration_of(z));
    if (!first && t > t_prev) {
      sum += 0.5 * (t - t_prev) * (d + prev);
      span += t - t_prev;
    }
    first = false;
    prev = d;
    t_prev = t;
  });
  if (!(span > 0)) return member_of(m, X0);
  return member_of(m, analysis::retract(X0, Vec9<double>(sum / span)));
}

Eigen::MatrixXd ClosedLoopOrbitProblem::family(const Point& y) const {
  const FamilyMember member = period_member(*m_, y);
  if (!member.found) return Eigen::MatrixXd(14, 0);
  const BalanceLinearisation b = balance_linearisation(*m_, member.X);
  const Eigen::FullPivLU<Eigen::Matrix<double, 5, 9>> lu(b.J);
  const Eigen::MatrixXd kernel = lu.kernel();
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(14, kernel.cols());
  F.topRows<9>() = kernel;
  return F;
}

std::optional<StateVector<double>> spin_mode_start(const Model& m, const Configuration<double>& X, double amplitude) {
  const StabilityReport rep = analyse_stability(m, X);
  if (rep.spin.index < 0 || rep.spin.frequency_hz <= 0) return std::nullopt;
  const ComplexVector14 v = rep.eigenvectors.col(rep.spin.index);
  // The phase at which the spin rate ν₅ is zero: a turning point.
  const std::complex<double> turn = std::polar(1.0, M_PI / 2 - std::arg(v[13]));
  Vector14 w = (turn * v).real();
  w[13] = 0;
  const double h = 1e-6;
  const double dphi = (spin_angle_of(analysis::retract(X, Vec9<double>(h * w.head<9>()))) -
                       spin_angle_of(analysis::retract(X, Vec9<double>(-h * w.head<9>())))) /
                      (2 * h);
  if (!(std::abs(dphi) > 0)) return std::nullopt;
  double c = amplitude / dphi;
  auto state = [&](double scale) {
    StateVector<double> y = make_state(analysis::retract(X, Vec9<double>(scale * w.head<9>())),
                                       Vec5<double>(scale * w.tail<5>()));
    y.segment<4>(StateIndex::quat).normalize();
    return y;
  };
  // Σ's side: the swing turns back with ω̇_X > 0.
  Workspace<double> ws;
  StateVector<double> f;
  closed_loop_rhs(m, state(c), ws, f);
  if (f[kSection16] < 0) c = -c;
  return state(c);
}

}  // namespace softpinch::analysis
