#include "softpinch/app/hopf_criticality.hpp"

#include <cmath>

#include "softpinch/io/json_output.hpp"

namespace softpinch::app {

namespace {

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json numbers(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(number_or_null(v[i]));
  return a;
}

}  // namespace

nlohmann::json criticality_json(const analysis::HopfNormalForm& f, const analysis::DampingHopf& h) {
  if (!f.computed) return {{"computed", false}, {"message", f.message}};
  const double cubic = f.c1.real();
  // The small orbit of the classical Hopf formula (the member held fixed): A² = dRe λ/dc ·
  // (c − c*) / (−Re c1), so A = coefficient · √(c* − c) on the side where it is positive.
  const double ratio = h.re_derivative / cubic;
  return {{"computed", true},
          {"amplitude", "spin angle (body x rotation) [rad]"},
          {"omega", number_or_null(f.omega)},
          {"c1", {number_or_null(f.c1.real()), number_or_null(f.c1.imag())}},
          {"c1_error", number_or_null(f.c1_error)},
          {"l1", number_or_null(f.l1)},
          {"type", cubic < 0 ? "supercritical" : "subcritical"},
          {"orbit_amplitude_coefficient", ratio > 0 ? number_or_null(std::sqrt(ratio)) : nlohmann::json(nullptr)},
          {"orbit_side", ratio > 0 ? (h.re_derivative < 0 ? "c_phi < c_phi_star" : "c_phi > c_phi_star") : "none"},
          {"drift_coupling", number_or_null(f.drift_coupling)},
          {"family_case", f.drift_coupling < 0 ? "elliptic" : "hyperbolic"},
          {"alignment", number_or_null(f.alignment)},
          // In the chart's configuration coordinates (q11, q20, q21, x, y, z, θX, θY, θZ): the
          // kernel's basis is arbitrary, these are not.
          {"drift", numbers(Eigen::VectorXd((f.kernel * f.drift).head(9)))},
          {"growth_gradient", numbers(Eigen::VectorXd((f.kernel * f.growth_gradient).head(9)))},
          {"kernel_condition", number_or_null(f.kernel_condition)},
          {"message", f.message}};
}

nlohmann::json hopf_criticality_json(const Model& m, const Configuration<double>& X, const analysis::DampingHopf& h) {
  if (h.status != analysis::HopfStatus::located) return nullptr;
  return criticality_json(analysis::spin_hopf_normal_form(m, X, h.c_star, h.eigenvalue), h);
}

}  // namespace softpinch::app
