#include "softpinch/analysis/orbit_shooting.hpp"

#include <algorithm>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "softpinch/enum_names.hpp"

namespace softpinch::analysis {

constexpr Named<OrbitStatus> kOrbitStatusNames[] = {
    {OrbitStatus::closed, "closed"}, {OrbitStatus::drifts, "drifts"}, {OrbitStatus::failed, "failed"}};
constexpr Named<MultiplierKind> kMultiplierKindNames[] = {
    {MultiplierKind::time, "time"}, {MultiplierKind::family, "family"}, {MultiplierKind::nontrivial, "nontrivial"}};

std::string_view orbit_status_name(OrbitStatus s) { return name_in(kOrbitStatusNames, s); }
std::string_view multiplier_kind_name(MultiplierKind k) { return name_in(kMultiplierKindNames, k); }

Eigen::MatrixXd dominant_subspace(const Eigen::MatrixXd& A, const Eigen::MatrixXd& start) {
  const int n = static_cast<int>(A.rows()), k = static_cast<int>(start.cols());
  auto orthonormal = [&](const Eigen::MatrixXd& X) {
    return Eigen::MatrixXd(X.householderQr().householderQ() * Eigen::MatrixXd::Identity(n, k));
  };
  Eigen::MatrixXd Q = orthonormal(start);
  for (int it = 0; it < 200; ++it) {
    const Eigen::MatrixXd next = orthonormal(A * Q);
    // The subspaces' distance: the part of the new basis outside the old one.
    const double moved = (next - Q * (Q.transpose() * next)).norm();
    Q = next;
    if (moved < 1e-13) break;
  }
  return Q;
}

UnfoldedStep unfolded_newton_step(const ReturnStep& step, int s, const Eigen::MatrixXd& G, const Eigen::VectorXd& g) {
  const int n = static_cast<int>(step.residual.size()), k = static_cast<int>(G.rows());
  // ∂P on Σ: the return time moves with the start so that the return stays on Σ.
  Eigen::MatrixXd salt = Eigen::MatrixXd::Identity(n, n);
  salt.col(s) -= step.field_return / step.field_return[s];
  const Eigen::MatrixXd DP = salt * step.monodromy;
  std::vector<int> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  idx.erase(idx.begin() + s);
  Eigen::MatrixXd DPs(n - 1, n - 1), Gs(k, n - 1);
  for (int i = 0; i < n - 1; ++i) {
    for (int j = 0; j < n - 1; ++j) DPs(i, j) = DP(idx[i], idx[j]);
  }
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < n - 1; ++j) Gs(i, j) = G(i, idx[j]);
  UnfoldedStep out;
  const Eigen::MatrixXd U = k > 0 ? dominant_subspace(DPs, Gs.transpose()) : Eigen::MatrixXd(n - 1, 0);
  const int m = n - 1 + k;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(m, m);
  Eigen::VectorXd rhs(m);
  K.topLeftCorner(n - 1, n - 1) = DPs - Eigen::MatrixXd::Identity(n - 1, n - 1);
  K.topRightCorner(n - 1, k) = -U;
  K.bottomLeftCorner(k, n - 1) = Gs;
  for (int i = 0; i < n - 1; ++i) rhs[i] = -step.residual[idx[i]];
  rhs.tail(k) = -g;
  const Eigen::VectorXd x = K.fullPivLu().solve(rhs);
  out.delta = Eigen::VectorXd::Zero(n);
  out.unfolding = Eigen::MatrixXd::Zero(n, k);
  for (int i = 0; i < n - 1; ++i) {
    out.delta[idx[i]] = x[i];
    out.unfolding.row(idx[i]) = U.row(i);
  }
  out.drift = x.tail(k);
  return out;
}

std::vector<FloquetMultiplier> classify_multipliers(const Eigen::MatrixXd& monodromy, const Eigen::VectorXd& field,
                                                    const Eigen::MatrixXd& family, const Eigen::VectorXd& scale) {
  const int n = static_cast<int>(monodromy.rows()), f = static_cast<int>(family.cols());
  const Eigen::VectorXd inv = scale.cwiseInverse();
  // In scaled coordinates w = v / scale the eigenvalues are the same, the vectors comparable.
  const Eigen::MatrixXd Ms = inv.asDiagonal() * monodromy * scale.asDiagonal();
  Eigen::EigenSolver<Eigen::MatrixXd> es(Ms);
  const Eigen::VectorXcd values = es.eigenvalues();
  const Eigen::MatrixXcd vectors = es.eigenvectors();
  // S = span(f, family): invariant for a family of orbits. There the period changes along the
  // family and 1 is a defective eigenvalue whose eigenvectors all lie along f, and near a
  // family the slow multipliers (1 + f of them, and the swing's) cluster at 1 with eigenvectors
  // mixed inside the slow subspace; so the trivial ones are the 1 + f nearest 1 among those
  // with eigenvectors mostly in S, conjugate pairs kept together, the real one nearest 1 the time's.
  Eigen::MatrixXd S(n, 1 + f);
  S.col(0) = inv.cwiseProduct(field);
  if (f > 0) S.rightCols(f) = inv.asDiagonal() * family;
  const Eigen::MatrixXd Q = S.householderQr().householderQ() * Eigen::MatrixXd::Identity(n, 1 + f);
  std::vector<FloquetMultiplier> out(n);
  for (int i = 0; i < n; ++i) {
    out[i].value = values[i];
    out[i].alignment = (Q.transpose().cast<std::complex<double>>() * vectors.col(i).normalized()).norm();
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return std::abs(values[a] - 1.0) < std::abs(values[b] - 1.0); });
  int left = 1 + f;
  bool time_named = false;
  for (size_t j = 0; j < order.size() && left > 0; ++j) {
    const int i = order[j];
    if (out[i].kind != MultiplierKind::nontrivial || out[i].alignment < 0.5) continue;
    const bool complex = values[i].imag() != 0;
    int partner = -1;
    if (complex)
      for (size_t l = j + 1; l < order.size() && partner < 0; ++l)
        if (std::abs(values[order[l]] - std::conj(values[i])) <= 1e-12 * std::abs(values[i])) partner = order[l];
    if (complex && (partner < 0 || left < 2)) continue;
    out[i].kind = time_named || complex ? MultiplierKind::family : MultiplierKind::time;
    time_named = time_named || !complex;
    --left;
    if (partner >= 0) {
      out[partner].kind = MultiplierKind::family;
      --left;
    }
  }
  std::sort(out.begin(), out.end(),
            [](const FloquetMultiplier& a, const FloquetMultiplier& b) { return std::abs(a.value) > std::abs(b.value); });
  return out;
}

}  // namespace softpinch::analysis
