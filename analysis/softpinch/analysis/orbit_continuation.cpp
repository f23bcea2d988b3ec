#include "softpinch/analysis/orbit_continuation.hpp"

#include "softpinch/enum_names.hpp"

namespace softpinch::analysis {

constexpr Named<OrbitSpecialKind> kOrbitSpecialKindNames[] = {{OrbitSpecialKind::fold, "fold"},
                                                              {OrbitSpecialKind::period_doubling, "period_doubling"}};

std::string_view orbit_special_kind_name(OrbitSpecialKind k) { return name_in(kOrbitSpecialKindNames, k); }

double period_doubling_test(const std::vector<FloquetMultiplier>& multipliers) {
  double product = 1;
  for (const FloquetMultiplier& m : multipliers)
    if (m.kind == MultiplierKind::nontrivial && m.value.imag() == 0) product *= m.value.real() + 1;
  return product;
}

}  // namespace softpinch::analysis
