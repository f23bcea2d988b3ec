// The closed loop's return map of the spin section Σ = { ω_X = ν₅ = 0 } (section_return.hpp)
// as an orbit problem for orbit_shooting.hpp (docs/spin_fate.md, "Periodic orbits and the
// return map's drift").
//
// Tangent coordinates δ ∈ R¹⁴ at a state y: (δq, δx, δθ, δν), y ⊞ δ = (X ⊞ δ_X, ν + δν), the
// chart of stability.hpp; Σ is δ₁₃ = 0. The monodromy is L(y_T) Φ E(y0), Φ = ∂y(T)/∂y(0) of the
// 16-component state from its variational equations (variational_return.hpp, the exact
// Jacobian closed_loop_state_jacobian), E the chart's derivative at y0 (∂quat/∂δθ = ½ quat ⊗
// (0, e_j)) and L its left inverse at y_T (δθ = 2 Im(quat̄ ⊗ δquat)).
//
// The five pins are what tells the members and the swing apart at a turning point: the
// contacts' offsets and midpoint on the faces (dY, dZ, Zc: a spin about the line of the
// contacts leaves them), the spin angle (the member's plus the swing) and the energy E. Their
// change over a period is the drift: the member's, and the energy the period dissipates. The
// family's four directions (the trivial multipliers' eigenvectors in the limit of a small
// swing) are the tangent of the family at the point's member (period_member).
#pragma once

#include <optional>

#include "softpinch/analysis/family_member.hpp"
#include "softpinch/analysis/orbit_shooting.hpp"
#include "softpinch/analysis/section_return.hpp"
#include "softpinch/analysis/variational_return.hpp"
#include "softpinch/simulator.hpp"

namespace softpinch::analysis {

inline constexpr int kOrbitPins = 5;  // dY, dZ, Zc, spin angle, E

class ClosedLoopOrbitProblem {
 public:
  using Point = StateVector<double>;

  ClosedLoopOrbitProblem(const Model& m, const VariationalControl& control) : m_(&m), control_(control) {}

  int dimension() const { return 14; }
  int section_coordinate() const { return 13; }
  Eigen::VectorXd scale() const;  // rad, m / 0.01, rad, and 1 for ν
  Point retract(const Point& y, const Eigen::VectorXd& delta) const;
  Eigen::VectorXd difference(const Point& y, const Point& z) const;  // state_difference
  ReturnStep step(const Point& y) const;
  Eigen::VectorXd pins(const Point& y) const;
  Eigen::MatrixXd pin_gradient(const Point& y) const;  // central differences, step 1e-6 scaled
  Eigen::MatrixXd family(const Point& y) const;

  const Model& model() const { return *m_; }
  const VariationalControl& control() const { return control_; }

 private:
  const Model* m_;
  VariationalControl control_;
};

// The member a motion from Y on Σ swings about (docs/spin_fate.md): the member of the mean
// configuration over its period to the next return, the time average taken in the chart at Y.
FamilyMember period_member(const Model& m, const StateVector<double>& y);

// δ with y ⊞ δ = z (configuration through the chart's logarithm, ν by difference).
Eigen::VectorXd state_difference(const StateVector<double>& y, const StateVector<double>& z);

// The state at the equilibrium X displaced along the spin mode (stability.hpp's eigenvector)
// to a swing of AMPLITUDE in the spin angle, at its turning point (ν₅ = 0). The mode is
// looked for at the model's c_φ; nullopt when X has no oscillatory spin mode.
std::optional<StateVector<double>> spin_mode_start(const Model& m, const Configuration<double>& X, double amplitude);

}  // namespace softpinch::analysis
