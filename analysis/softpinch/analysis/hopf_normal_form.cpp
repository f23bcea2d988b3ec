#include "softpinch/analysis/hopf_normal_form.hpp"

#include <cmath>
#include <exception>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

#include "softpinch/analysis/chart_field.hpp"
#include "softpinch/analysis/hopf.hpp"
#include "softpinch/dual.hpp"

namespace softpinch::analysis {

namespace {

using Vec = Eigen::VectorXd;
using CVec = Eigen::VectorXcd;
using CMat = Eigen::MatrixXcd;
using cplx = std::complex<double>;

// The symmetric multilinear forms of F at x*, from its second derivative along a direction.
class Derivatives {
 public:
  Derivatives(const SecondDerivative& d2, int n) : d2_(d2), zero_(Vec::Zero(n)) {}

  // B(u, v), real, by polarisation of B(u, u).
  Vec B(const Vec& u, const Vec& v) const { return 0.25 * (d2_(zero_, u + v) - d2_(zero_, u - v)); }
  CVec B(const CVec& x, const CVec& y) const {
    const Vec xr = x.real(), xi = x.imag(), yr = y.real(), yi = y.imag();
    return (B(xr, yr) - B(xi, yi)).cast<cplx>() + cplx(0, 1) * (B(xr, yi) + B(xi, yr)).cast<cplx>();
  }
  // C(u, u, u) = d/ds B_{s u}(u, u) at s = 0, central difference of step h.
  Vec cube(const Vec& u, double h) const { return (d2_(h * u, u) - d2_(-h * u, u)) / (2 * h); }
  // C(q, q, q̄) with q = a + i b: C(a,a,a) + C(a,b,b) + i (C(a,a,b) + C(b,b,b)), the mixed terms
  // by polarisation of the cubes along a ± b.
  CVec C_qqqbar(const CVec& q, double h) const {
    const Vec a = q.real(), b = q.imag();
    const Vec aaa = cube(a, h), bbb = cube(b, h), plus = cube(a + b, h), minus = cube(a - b, h);
    const Vec aab = (plus - minus - 2 * bbb) / 6, abb = (plus + minus - 2 * aaa) / 6;
    return (aaa + abb).cast<cplx>() + cplx(0, 1) * (aab + bbb).cast<cplx>();
  }

 private:
  const SecondDerivative& d2_;
  Vec zero_;
};

int nearest(const Eigen::VectorXcd& values, cplx target) {
  int best = 0;
  for (int i = 1; i < values.size(); ++i)
    if (std::abs(values[i] - target) < std::abs(values[best] - target)) best = i;
  return best;
}

}  // namespace

HopfNormalForm hopf_normal_form(const Eigen::MatrixXd& A, cplx lambda, const SecondDerivative& d2,
                                const NormalFormOptions& opt) noexcept {
  HopfNormalForm r;
  try {
    const int n = static_cast<int>(A.rows()), m = opt.zero_count;
    const Eigen::EigenSolver<Eigen::MatrixXd> right(A), left(A.transpose());
    const int k = nearest(right.eigenvalues(), lambda);
    const cplx lam = right.eigenvalues()[k];
    if (!(lam.imag() > 0)) {
      r.message = "the eigenvalue nearest the one given is not of an oscillation (Im lambda <= 0)";
      return r;
    }
    r.omega = lam.imag();
    r.re_lambda = lam.real();
    CVec q = right.eigenvectors().col(k);
    const int ia = opt.amplitude_index;
    if (!(std::abs(q[ia]) > 1e-12 * q.norm())) {
      r.message = "the mode has no component in the amplitude's coordinate";
      return r;
    }
    q *= 0.5 / q[ia];
    // pᴴ A = λ pᴴ ⟺ Aᵀ p̄ = λ p̄: p̄ is the eigenvector of Aᵀ for λ.
    CVec p = left.eigenvectors().col(nearest(left.eigenvalues(), lam)).conjugate();
    p /= std::conj(p.dot(q));  // Eigen's dot conjugates its left side: p.dot(q) = pᴴ q
    // The kernel: the m smallest singular values; right (V0) and left (U0) null vectors.
    Eigen::MatrixXd P0 = Eigen::MatrixXd::Zero(n, n), V0(n, m);
    if (m > 0) {
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
      V0 = svd.matrixV().rightCols(m);
      const Eigen::MatrixXd U0 = svd.matrixU().rightCols(m);
      const Eigen::MatrixXd pairing = U0.transpose() * V0;  // invertible iff the zero eigenvalue is semisimple
      const Eigen::JacobiSVD<Eigen::MatrixXd> ps(pairing);
      r.kernel_condition = ps.singularValues()(0) / ps.singularValues()(m - 1);
      P0 = V0 * pairing.inverse() * U0.transpose();
    }
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd group_inverse = (A + P0).inverse() - P0;
    const Derivatives D(d2, n);
    const CVec qbar = q.conjugate();
    const Vec Bqqbar = D.B(q, qbar).real();  // B(q, q̄) is real
    const CVec Bqq = D.B(q, q);
    const CVec h11 = (-group_inverse * Bqqbar).cast<cplx>();
    const CVec h20 = (cplx(0, 2 * r.omega) * I.cast<cplx>() - A.cast<cplx>()).partialPivLu().solve(Bqq);
    const CVec quadratic = 2.0 * D.B(q, h11) + D.B(qbar, h20);
    auto c1_at = [&](double h) { return 0.5 * p.dot(D.C_qqqbar(q, h) + quadratic); };
    const cplx c1_h = c1_at(opt.third_step), c1_half = c1_at(0.5 * opt.third_step);
    r.c1 = c1_half;
    r.c1_error = std::abs(c1_half - c1_h) / 3;
    r.l1 = c1_half.real() / r.omega;
    // The family's drift and what it does to the growth rate.
    const Vec d = P0 * Bqqbar;
    r.drift_rate = p.dot(D.B(d.cast<cplx>(), q));
    r.drift_coupling = r.drift_rate.real();
    r.q = q;
    r.p = p;
    r.h20 = h20;
    r.h11 = h11.real();
    if (m > 0) {
      r.kernel = V0;
      r.drift = V0.transpose() * d;
      r.eigenvalue_gradient.resize(m);
      for (int j = 0; j < m; ++j) r.eigenvalue_gradient[j] = p.dot(D.B(V0.col(j).cast<cplx>(), q));
      r.growth_gradient = r.eigenvalue_gradient.real();
      const double scale = r.drift.norm() * r.growth_gradient.norm();
      r.alignment = scale > 0 ? r.drift_coupling / scale : 0;
    }
    r.computed = std::isfinite(r.c1.real()) && std::isfinite(r.drift_coupling);
    r.message = r.computed ? "computed" : "a non-finite coefficient";
  } catch (const std::exception& e) {
    r.computed = false;
    r.message = e.what();
  }
  return r;
}

HopfNormalForm spin_hopf_normal_form(const Model& m, const Configuration<double>& X, double c_star,
                                     cplx spin_eigenvalue) noexcept {
  try {
    const Model mc = with_spin_damping(m, c_star);
    const Eigen::MatrixXd A = closed_loop_jacobian(mc, X);
    using D2 = Dual<Dual<double>>;
    const SecondDerivative d2 = [&](const Vec& z0, const Vec& u) {
      Eigen::Matrix<D2, kNz, 1> z;
      for (int i = 0; i < kNz; ++i) z[i] = D2(Dual<double>(z0[i], u[i]), Dual<double>(u[i], 0.0));
      const Eigen::Matrix<D2, kNz, 1> f = chart_field<D2>(mc, X, z);
      Vec out(kNz);
      for (int i = 0; i < kNz; ++i) out[i] = f[i].der.der;
      return out;
    };
    NormalFormOptions opt;
    opt.zero_count = 4;
    opt.amplitude_index = 6;  // δθ_X, the spin angle
    return hopf_normal_form(A, spin_eigenvalue, d2, opt);
  } catch (const std::exception& e) {
    HopfNormalForm r;
    r.message = e.what();
    return r;
  }
}

}  // namespace softpinch::analysis
