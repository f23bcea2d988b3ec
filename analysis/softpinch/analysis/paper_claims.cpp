#include "softpinch/analysis/paper_claims.hpp"

#include <algorithm>
#include <cmath>

namespace softpinch::analysis {

bool Claim::holds() const { return std::abs(value) <= tolerance; }

RestPointClaims rest_point_claims(const Observables& o, const DesiredCompression& dxd, double M) {
  return {{o.dx1 - dxd.dx1, kCompressionTolerance * dxd.dx1, "m"},
          {o.dx2 - dxd.dx2, kCompressionTolerance * dxd.dx2, "m"},
          {o.Y1 - o.Y2, kFaceOffsetTolerance, "m"},
          {o.Z1 - o.Z2, kFaceOffsetTolerance, "m"},
          {o.M_hat - M, kMassTolerance * M, "kg"}};
}

void DecreaseAlongRun::add(double t, const Observables& o) {
  if (samples_ == 0) paper_first_ = o.paper_potential;
  if (samples_ > 0) {
    if (o.paper_potential - prev_paper_ > paper_max_rise_) {
      paper_max_rise_ = o.paper_potential - prev_paper_;
      paper_max_rise_at_ = t;
    }
    energy_max_rise_ = std::max(energy_max_rise_, o.energy - prev_energy_);
  }
  prev_paper_ = o.paper_potential;
  prev_energy_ = o.energy;
  paper_last_ = o.paper_potential;
  ++samples_;
}

}  // namespace softpinch::analysis
