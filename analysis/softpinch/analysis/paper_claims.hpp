// The paper's convergence claims (Eq. 35–55) checked at a rest point and along a run, with
// the tolerances that decide whether each one holds.
//
// At X_d the paper claims Δx_i → Δx_di (Eq. 35), Y1 − Y2 → 0 and Z1 − Z2 → 0 (the contacts
// face each other), and M̂ → M (the mass estimate); along a run, that ΔP + W decreases
// monotonically (Eq. 54–55). A claim "holds" when |value| is at most its tolerance.
#pragma once

#include <string_view>

#include "softpinch/desired_compression.hpp"
#include "softpinch/observables.hpp"

namespace softpinch::analysis {

inline constexpr double kCompressionTolerance = 1e-3;  // relative to Δx_di
inline constexpr double kFaceOffsetTolerance = 1e-5;   // [m], for Y1 − Y2 and Z1 − Z2
inline constexpr double kMassTolerance = 1e-3;         // relative to M
// ΔP + W "decreases monotonically" when no sample exceeds the previous one by more than
// this (energies are ~0.03 J; rounding is ~1e-17 J).
inline constexpr double kMonotoneTolerance = 1e-13;    // [J]

struct Claim {
  double value = 0;       // what should go to 0
  double tolerance = 0;   // in the same unit
  std::string_view unit;
  bool holds() const;     // |value| <= tolerance
};

// The claims at a rest point with observables O, of a model with Δx_d DXD and mass M.
struct RestPointClaims {
  Claim dx1_to_dxd1, dx2_to_dxd2, Y1_minus_Y2_to_0, Z1_minus_Z2_to_0, M_hat_to_M;
};
RestPointClaims rest_point_claims(const Observables& o, const DesiredCompression& dxd, double M);

// ΔP + W and E along a run, sample by sample: the largest rise between two samples.
class DecreaseAlongRun {
 public:
  void add(double t, const Observables& o);

  int samples() const { return samples_; }
  double paper_max_rise() const { return paper_max_rise_; }        // [J]
  double paper_max_rise_at() const { return paper_max_rise_at_; }  // [s]
  double energy_max_rise() const { return energy_max_rise_; }      // [J]
  double paper_first() const { return paper_first_; }
  double paper_last() const { return paper_last_; }
  bool paper_decreases() const { return paper_max_rise_ <= kMonotoneTolerance; }
  bool energy_decreases() const { return energy_max_rise_ <= kMonotoneTolerance; }

 private:
  int samples_ = 0;
  double prev_paper_ = 0, prev_energy_ = 0;
  double paper_max_rise_ = 0, paper_max_rise_at_ = 0, energy_max_rise_ = 0;
  double paper_first_ = 0, paper_last_ = 0;
};

}  // namespace softpinch::analysis
