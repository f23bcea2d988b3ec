// Linearised stability of the closed loop at an equilibrium (MODEL.md §13).
//
// The state near X* is z = (δ, ν) ∈ R¹⁴: a chart X = X* ⊞ δ of the configuration (9) and
// the free velocities ν (5). With R = R* Exp(δθ), dδθ/dt = J_r⁻¹(δθ) ω, so
//   ż = F(z) = (q̇, ẋ, J_r⁻¹(δθ) ω, ν̇),   v = N(X) ν,
// and J = ∂F/∂z at z = 0 is taken exactly with dual numbers through closed_loop_rhs.
// Four eigenvalues are zero (the tangent of the equilibrium family); X* is asymptotically
// stable on the family when the other ten have negative real parts. The spin mode is the
// non-zero mode with the largest share of its kinetic energy in ω_X (the spin about the
// opposition axis).
#pragma once

#include <complex>
#include <string_view>

#include "softpinch/closed_loop.hpp"

namespace softpinch::analysis {

inline constexpr int kNz = 14;
using Matrix14 = Eigen::Matrix<double, kNz, kNz>;
using Vector14 = Eigen::Matrix<double, kNz, 1>;
using ComplexVector14 = Eigen::Matrix<std::complex<double>, kNz, 1>;
using ComplexMatrix14 = Eigen::Matrix<std::complex<double>, kNz, kNz>;

// F(z) at the chart around X (exposed for tests and the finite-difference check).
Vector14 closed_loop_field(const Model& m, const Configuration<double>& X, const Vector14& z);

// ∂F/∂z at z = 0, exact.
Matrix14 closed_loop_jacobian(const Model& m, const Configuration<double>& X);

// The same by central differences with step h on every coordinate.
Matrix14 closed_loop_jacobian_fd(const Model& m, const Configuration<double>& X, double h = 1e-6);

enum class Verdict { stable_on_family, marginal, unstable };
std::string_view verdict_name(Verdict v);

// An oscillatory spin mode is a conjugate pair λ = −ζω_n ± iω_n√(1−ζ²): ω_n = |λ|,
// ζ = −Re λ/|λ|. Past critical damping it splits into two real eigenvalues λ1, λ2 (the
// two with the largest spin shares): ω_n = √(λ1 λ2), ζ = −(λ1 + λ2)/(2ω_n) > 1.
struct SpinMode {
  std::complex<double> eigenvalue = 0;  // the slowest member (Im ≥ 0)
  std::complex<double> partner = 0;     // its conjugate, or the other real eigenvalue when overdamped
  double frequency_hz = 0;              // damped frequency |Im λ| / 2π (0 when overdamped)
  double natural_frequency_hz = 0;      // ω_n / 2π
  double damping_ratio = 0;             // ζ
  double spin_share = 0;                // share of the mode's kinetic energy in the spin ω_X
  int index = -1;                       // into StabilityReport::eigenvalues; −1 when none
};

struct StabilityOptions {
  double zero_tolerance = 1e-9;  // |λ| ≤ zero_tolerance · max |λ| counts as zero
  double fd_step = 1e-6;         // step of the finite-difference check of J
};

struct StabilityReport {
  Matrix14 jacobian = Matrix14::Zero();
  ComplexVector14 eigenvalues = ComplexVector14::Zero();   // sorted by descending real part
  ComplexMatrix14 eigenvectors = ComplexMatrix14::Zero();  // columns, in the order of eigenvalues
  int zero_count = 0;
  double zero_tolerance = 0;     // absolute: zero_tolerance option × max |λ|
  Verdict verdict = Verdict::marginal;
  double spectral_abscissa = 0;  // largest real part of the non-zero eigenvalues
  SpinMode spin;
  double rest_residual = 0;      // |F(0)|_∞: how far X* is from rest
  double jacobian_fd_error = 0;  // max |J − J_fd| / max |J|
};

StabilityReport analyse_stability(const Model& m, const Configuration<double>& X, const StabilityOptions& opt = {});

}  // namespace softpinch::analysis
