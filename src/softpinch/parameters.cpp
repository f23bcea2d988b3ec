#include "softpinch/parameters.hpp"

#include <array>
#include <cmath>
#include <sstream>

#include "softpinch/enum_names.hpp"
#include "softpinch/number_text.hpp"

namespace softpinch {

namespace {
using P = Parameters;
constexpr auto kPos = Bound::Positive;
constexpr auto kNonNeg = Bound::NonNegative;

const std::array kTable = {
    ParameterInfo{"g", "environment", "m/s^2", "gravity, along +y", &P::g, kNonNeg},
    ParameterInfo{"l11", "finger1", "m", "link length of finger 1", &P::l11, kPos},
    ParameterInfo{"m11", "finger1", "kg", "link mass of finger 1", &P::m11, kPos},
    ParameterInfo{"I_XX11", "finger1", "kg m^2", "inertia of link 1 about its own axis (unused)", &P::I_XX11, kPos},
    ParameterInfo{"I_YY11", "finger1", "kg m^2", "transverse inertia of link 1 at its centre of mass", &P::I_YY11, kPos},
    ParameterInfo{"l21", "finger2", "m", "link length of finger 2", &P::l21, kPos},
    ParameterInfo{"m21", "finger2", "kg", "link mass of finger 2", &P::m21, kPos},
    ParameterInfo{"I_XX21", "finger2", "kg m^2", "inertia of link 2 about its own axis", &P::I_XX21, kPos},
    ParameterInfo{"I_YY21", "finger2", "kg m^2", "transverse inertia of link 2 at its centre of mass", &P::I_YY21, kPos},
    ParameterInfo{"r0", "finger2", "m", "link radius (enters through the inertias only)", &P::r0, kPos},
    ParameterInfo{"L", "finger2", "m", "distance from O to the root O' of finger 2", &P::L, kPos},
    ParameterInfo{"r1", "tips", "m", "tip radius of finger 1", &P::r1, kPos},
    ParameterInfo{"r2", "tips", "m", "tip radius of finger 2", &P::r2, kPos},
    ParameterInfo{"k1", "tips", "N/m^2", "tip stiffness of finger 1", &P::k1, kPos},
    ParameterInfo{"k2", "tips", "N/m^2", "tip stiffness of finger 2", &P::k2, kPos},
    ParameterInfo{"c_delta1", "tips", "N s/m^2", "tip viscosity of finger 1", &P::c_delta1, kNonNeg},
    ParameterInfo{"c_delta2", "tips", "N s/m^2", "tip viscosity of finger 2", &P::c_delta2, kNonNeg},
    ParameterInfo{"M", "object", "kg", "object mass", &P::M, kPos},
    ParameterInfo{"I_XX", "object", "kg m^2", "object inertia about X", &P::I_XX, kPos},
    ParameterInfo{"I_YY", "object", "kg m^2", "object inertia about Y", &P::I_YY, kPos},
    ParameterInfo{"I_ZZ", "object", "kg m^2", "object inertia about Z", &P::I_ZZ, kPos},
    ParameterInfo{"l1", "object", "m", "centre of mass to the face touched by finger 1", &P::l1, kPos},
    ParameterInfo{"l2", "object", "m", "centre of mass to the face touched by finger 2", &P::l2, kPos},
    ParameterInfo{"h", "object", "m", "face height (Y)", &P::h, kPos},
    ParameterInfo{"d", "object", "m", "face depth (Z)", &P::d, kPos},
    ParameterInfo{"c_phi", "object", "N m s", "spin viscosity about the frame x-axis", &P::c_phi, kNonNeg},
    ParameterInfo{"f_d", "controller", "N", "desired internal force", &P::f_d, kPos},
    ParameterInfo{"c1", "controller", "N m s", "joint damping of q11", &P::c1, kNonNeg},
    ParameterInfo{"c20", "controller", "N m s", "joint damping of q20", &P::c20, kNonNeg},
    ParameterInfo{"c2", "controller", "N m s", "joint damping of q21", &P::c2, kNonNeg},
    ParameterInfo{"gamma_M", "controller", "m^2/(kg s^2)", "mass-estimator gain", &P::gamma_M, kPos},
    ParameterInfo{"gamma_N1", "controller", "s^2/kg", "estimator gain of N1", &P::gamma_N1, kPos},
    ParameterInfo{"gamma_N2", "controller", "s^2/kg", "estimator gain of N2", &P::gamma_N2, kPos},
    ParameterInfo{"gamma_N02", "controller", "s^2/kg", "estimator gain of N02", &P::gamma_N02, kPos},
    ParameterInfo{"M_hat0", "controller", "kg", "initial mass estimate", &P::M_hat0, Bound::Any},
    ParameterInfo{"N_hat1_0", "controller", "N", "initial estimate of N1", &P::N_hat1_0, Bound::Any},
    ParameterInfo{"N_hat2_0", "controller", "N", "initial estimate of N2", &P::N_hat2_0, Bound::Any},
    ParameterInfo{"N_hat02_0", "controller", "N", "initial estimate of N02", &P::N_hat02_0, Bound::Any},
};

}  // namespace

std::span<const ParameterInfo> parameter_table() { return kTable; }

constexpr Named<Bound> kBoundNames[] = {
    {Bound::Positive, "a finite number > 0"}, {Bound::NonNegative, "a finite number >= 0"},
    {Bound::Any, "a finite number"}};

std::string_view bound_text(Bound b) { return name_in(kBoundNames, b, ""); }

InvalidValue::InvalidValue(std::string key, std::string value, std::string allowed)
    : std::invalid_argument(key + " = " + value + ": allowed is " + allowed), key_(std::move(key)) {}

void validate(const Parameters& p) {
  for (const auto& info : kTable) {
    const double v = p.*info.member;
    const bool ok = std::isfinite(v) && (info.bound == Bound::Any ||
                                         (info.bound == Bound::Positive ? v > 0 : v >= 0));
    if (!ok) throw InvalidValue(std::string(info.name), format_number(v), std::string(bound_text(info.bound)));
  }
  // The rim and face geometry need compressions below the tip radius and faces apart.
  if (p.l1 + p.l2 + p.r1 + p.r2 >= p.L + p.l11 + p.l21)
    throw InvalidValue("L", format_number(p.L),
                       "L + l11 + l21 > l1 + l2 + r1 + r2 (the fingers must reach around the object)");
}

}  // namespace softpinch
