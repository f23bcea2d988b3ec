#include "softpinch/analysis/stability.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <limits>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "softpinch/enum_names.hpp"
#include "softpinch/analysis/chart_field.hpp"
#include "softpinch/dual.hpp"

namespace softpinch::analysis {

Vector14 closed_loop_field(const Model& m, const Configuration<double>& X, const Vector14& z) {
  return chart_field<double>(m, X, z);
}

Matrix14 closed_loop_jacobian(const Model& m, const Configuration<double>& X) {
  using D = Dual<double>;
  Matrix14 J;
  for (int j = 0; j < kNz; ++j) {
    Eigen::Matrix<D, kNz, 1> z = Eigen::Matrix<D, kNz, 1>::Zero();
    z[j].der = 1;
    const Eigen::Matrix<D, kNz, 1> f = chart_field<D>(m, X, z);
    for (int i = 0; i < kNz; ++i) J(i, j) = f[i].der;
  }
  return J;
}

Matrix14 closed_loop_jacobian_fd(const Model& m, const Configuration<double>& X, double h) {
  Matrix14 J;
  for (int j = 0; j < kNz; ++j) {
    Vector14 zp = Vector14::Zero(), zm = Vector14::Zero();
    zp[j] = h;
    zm[j] = -h;
    J.col(j) = (closed_loop_field(m, X, zp) - closed_loop_field(m, X, zm)) / (2 * h);
  }
  return J;
}

constexpr Named<Verdict> kVerdictNames[] = {
    {Verdict::stable_on_family, "stable_on_family"}, {Verdict::marginal, "marginal"},
    {Verdict::unstable, "unstable"}};

std::string_view verdict_name(Verdict v) { return name_in(kVerdictNames, v); }

StabilityReport analyse_stability(const Model& m, const Configuration<double>& X, const StabilityOptions& opt) {
  StabilityReport r;
  r.jacobian = closed_loop_jacobian(m, X);
  const Matrix14 J_fd = closed_loop_jacobian_fd(m, X, opt.fd_step);
  r.jacobian_fd_error = (r.jacobian - J_fd).cwiseAbs().maxCoeff() / r.jacobian.cwiseAbs().maxCoeff();
  r.rest_residual = closed_loop_field(m, X, Vector14::Zero()).cwiseAbs().maxCoeff();

  Eigen::EigenSolver<Matrix14> es(r.jacobian, true);
  const ComplexVector14 ev = es.eigenvalues();
  const ComplexMatrix14 vec = es.eigenvectors();
  std::array<int, kNz> order;
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (ev[a].real() != ev[b].real()) return ev[a].real() > ev[b].real();
    return ev[a].imag() > ev[b].imag();
  });
  for (int i = 0; i < kNz; ++i) {
    r.eigenvalues[i] = ev[order[i]];
    r.eigenvectors.col(i) = vec.col(order[i]);
    // A unit eigenvector is defined up to a phase, which the solver leaves to its rounding;
    // fix it (the largest component, the first of equals, real and positive) so that the
    // same mode is written the same way by any build. A conjugate pair stays conjugate.
    int big = 0;
    for (int k = 1; k < kNz; ++k)
      if (std::abs(r.eigenvectors(k, i)) > std::abs(r.eigenvectors(big, i))) big = k;
    const std::complex<double> c = r.eigenvectors(big, i);
    if (std::abs(c) > 0) {
      r.eigenvectors.col(i) *= std::conj(c) / std::abs(c);
      r.eigenvectors(big, i) = std::abs(c);  // c conj(c)/|c|, without its rounding in Im
    }
  }

  double max_abs = 0;
  for (int i = 0; i < kNz; ++i) max_abs = std::max(max_abs, std::abs(r.eigenvalues[i]));
  r.zero_tolerance = opt.zero_tolerance * max_abs;
  r.zero_count = 0;
  r.spectral_abscissa = -std::numeric_limits<double>::infinity();
  const Mat95<double> N = null_space_at(m, X);
  const Vec9<double> mass = mass_diagonal_at(m, X);
  std::array<double, kNz> share;
  share.fill(-1);
  for (int i = 0; i < kNz; ++i) {
    const std::complex<double> lam = r.eigenvalues[i];
    if (std::abs(lam) <= r.zero_tolerance) {
      ++r.zero_count;
      continue;
    }
    r.spectral_abscissa = std::max(r.spectral_abscissa, lam.real());
    const Eigen::Matrix<std::complex<double>, 9, 1> v = N.cast<std::complex<double>>() * r.eigenvectors.col(i).tail<5>();
    double total = 0;
    for (int k = 0; k < kNv; ++k) total += mass[k] * std::norm(v[k]);
    share[i] = total > 0 ? mass[6] * std::norm(v[6]) / total : 0;
  }
  // The spin mode: the largest share, Im ≥ 0 (a conjugate pair shares its shape).
  int best = -1;
  for (int i = 0; i < kNz; ++i)
    if (share[i] >= 0 && r.eigenvalues[i].imag() >= 0 && (best < 0 || share[i] > share[best])) best = i;
  if (best >= 0) {
    const std::complex<double> lam = r.eigenvalues[best];
    SpinMode& s = r.spin;
    s.eigenvalue = lam;
    s.spin_share = share[best];
    s.index = best;
    if (lam.imag() != 0) {
      s.partner = std::conj(lam);
      s.frequency_hz = std::abs(lam.imag()) / (2 * std::numbers::pi);
      s.natural_frequency_hz = std::abs(lam) / (2 * std::numbers::pi);
      s.damping_ratio = -lam.real() / std::abs(lam);
    } else {
      int other = -1;
      for (int i = 0; i < kNz; ++i)
        if (i != best && share[i] >= 0 && r.eigenvalues[i].imag() == 0 && (other < 0 || share[i] > share[other]))
          other = i;
      s.frequency_hz = 0;
      if (other >= 0 && lam.real() * r.eigenvalues[other].real() > 0) {
        double l1 = lam.real(), l2 = r.eigenvalues[other].real();
        if (std::abs(l2) < std::abs(l1)) {  // report the slower member as the mode
          std::swap(l1, l2);
          std::swap(best, other);
          s.eigenvalue = l1;
          s.spin_share = share[best];
          s.index = best;
        }
        const double wn = std::sqrt(l1 * l2);
        s.partner = l2;
        s.natural_frequency_hz = wn / (2 * std::numbers::pi);
        s.damping_ratio = -(l1 + l2) / (2 * wn);
      } else {  // a lone real spin eigenvalue: first-order decay or growth
        s.partner = std::numeric_limits<double>::quiet_NaN();
        s.natural_frequency_hz = 0;
        s.damping_ratio = lam.real() < 0 ? 1.0 : -1.0;
      }
    }
  }
  const double re_tol = r.zero_tolerance;
  r.verdict = r.spectral_abscissa < -re_tol ? Verdict::stable_on_family
              : r.spectral_abscissa > re_tol ? Verdict::unstable
                                             : Verdict::marginal;
  return r;
}

}  // namespace softpinch::analysis
