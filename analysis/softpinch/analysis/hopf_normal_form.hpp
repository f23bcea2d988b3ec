// The criticality of a Hopf point on a family of equilibria (docs/stability.md, "The Hopf
// point's criticality"; Kuznetsov, Elements of Applied Bifurcation Theory, 3rd ed., §3.5 and
// §5.4, for the projection formula; Fiedler, Liebscher & Alexander, J. Differential
// Equations 167 (2000), for the family).
//
// At an equilibrium x* of ẋ = F(x) whose Jacobian A has a simple pair ±iω, an m-fold
// semisimple zero (the tangent of an m-dimensional family of equilibria) and the rest off
// the imaginary axis, write x = x* + z q + z̄ q̄ + w + …, A q = iω q, w in the kernel. The
// normal form to third order is
//   ż = (iω + σ(w)) z + c1 |z|² z + …,    ẇ = d |z|² + …,    σ(w) = Re λ(x* + w),
// with, for B and C the second and third derivatives of F at x*, p the left eigenvector
// (pᴴ A = iω pᴴ) normalised by pᴴ q = 1, P0 the spectral projector on the kernel and A# the
// group inverse (A inverted on its range, 0 on the kernel):
//   c1 = ½ pᴴ [ C(q, q, q̄) − 2 B(q, A# B(q, q̄)) + B(q̄, (2iω − A)⁻¹ B(q, q)) ],
//   d  = P0 B(q, q̄)                (the family's drift: real),
//   κ  = Re pᴴ B(d, q)             (dσ/dt = κ |z|²: how the drift moves the growth rate).
// Without a family (m = 0) c1 is Kuznetsov's and ℓ1 = Re c1 / ω his first Lyapunov
// coefficient. With one, the kernel part of B(q, q̄) does not feed c1 but drives the member:
// κ < 0 is the elliptic case of Fiedler–Liebscher–Alexander (a growing oscillation drifts to
// members where it decays; the motions near x* go from one member to another), κ > 0 the
// hyperbolic one. Re c1 < 0 (supercritical) says the oscillation decays at the cubic rate
// wherever σ = 0 holds.
//
// B comes exact from the caller (dual numbers); C(u, u, u) by the central difference of
// B_{±h u}(u, u), O(h²), at h and h/2: the two give c1's error estimate.
#pragma once

#include <complex>
#include <functional>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "softpinch/analysis/stability.hpp"

namespace softpinch::analysis {

// d²/dt² F(z0 + t u) at t = 0: the second derivative of the field at z0, along u, twice.
using SecondDerivative = std::function<Eigen::VectorXd(const Eigen::VectorXd& z0, const Eigen::VectorXd& u)>;

struct NormalFormOptions {
  int zero_count = 0;          // m, the family's dimension
  int amplitude_index = 0;     // q is scaled so that q[amplitude_index] = ½: |z| is that coordinate's amplitude
  double third_step = 1e-3;    // h of the third derivative, in units of |z| (the coordinate's)
};

struct HopfNormalForm {
  bool computed = false;
  std::string message;  // why not, or how well (the kernel's and the pair's checks)
  double omega = std::numeric_limits<double>::quiet_NaN();  // Im λ [rad/s]
  double re_lambda = std::numeric_limits<double>::quiet_NaN();  // Re λ at x* (0 at the Hopf point) [1/s]
  std::complex<double> c1 = std::numeric_limits<double>::quiet_NaN();  // at h/2
  double c1_error = std::numeric_limits<double>::quiet_NaN();  // |c1(h/2) − c1(h)| / 3: the O(h²) estimate
  double l1 = std::numeric_limits<double>::quiet_NaN();        // Re c1 / ω
  double drift_coupling = std::numeric_limits<double>::quiet_NaN();  // κ [1/s² per unit |z|²]
  // dλ/dt = drift_rate |z|² (κ its real part; the imaginary part moves the frequency).
  std::complex<double> drift_rate = std::numeric_limits<double>::quiet_NaN();
  double drift_coupling_error = 0;  // κ uses B only: rounding
  // The drift d and the gradient g of σ along the kernel, in an orthonormal basis of it;
  // alignment = κ / (|g| |d|): −1 straight down the gradient, 0 along the neutral surface.
  Eigen::MatrixXd kernel;  // that basis (n × m, orthonormal columns)
  Eigen::VectorXcd q, p;   // the mode (q[amplitude_index] = ½) and its adjoint (pᴴ q = 1): z = pᴴ x
  // dλ along each kernel direction (pᴴ B(v_j, q); growth_gradient is its real part), and the
  // centre manifold's quadratic terms x = z q + z̄ q̄ + ½ h20 z² + h11 |z|² + ½ h̄20 z̄² + w: a
  // start x = 2 Re(z0 q) lies on the member w = −Re(P0 h20 z0²), not on x* itself.
  Eigen::VectorXcd eigenvalue_gradient, h20;
  Eigen::VectorXd h11;
  Eigen::VectorXd drift, growth_gradient;
  double alignment = std::numeric_limits<double>::quiet_NaN();
  double kernel_condition = std::numeric_limits<double>::quiet_NaN();  // of the left/right kernel pairing
};

// At x* with Jacobian A, for the eigenvalue of A nearest LAMBDA.
HopfNormalForm hopf_normal_form(const Eigen::MatrixXd& A, std::complex<double> lambda, const SecondDerivative& d2,
                                const NormalFormOptions& opt) noexcept;

// The spin mode's at the equilibrium X of m with c_φ = c_star (its Hopf point,
// locate_damping_hopf): the chart of stability.hpp, the family's four directions factored
// out, |z| the amplitude of the spin angle δθ_X [rad].
HopfNormalForm spin_hopf_normal_form(const Model& m, const Configuration<double>& X, double c_star,
                                     std::complex<double> spin_eigenvalue) noexcept;

}  // namespace softpinch::analysis
