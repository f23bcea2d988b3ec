// Physical and controller parameters (MODEL.md §14) and their table of names, units and
// allowed ranges. Names follow MODEL.md and are unique: the scenario files, --set and the
// JSON outputs all use them.
#pragma once

#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace softpinch {

struct Parameters {
  double g = 9.81;  // gravity along +y [m/s²]
  // Finger 1 (one joint about z through O), MODEL.md §2
  double l11 = 0.040;       // link length [m]
  double m11 = 0.043;       // link mass, tip included [kg]
  double I_XX11 = 5.375e-7; // inertia about the link's own axis [kg m²] (finger 1 never turns about it)
  double I_YY11 = 6.002e-6; // inertia about a transverse axis through the centre of mass [kg m²]
  // Finger 2 (saddle joint at O'), MODEL.md §2
  double l21 = 0.040;
  double m21 = 0.060;
  double I_XX21 = 7.5e-7;
  double I_YY21 = 8.375e-6;
  double r0 = 0.005;  // link radius [m] (enters only through the inertias above)
  double L = 0.063;   // distance O to O' [m]
  // Soft hemispherical tips, MODEL.md §5
  double r1 = 0.010, r2 = 0.010;            // tip radii [m]
  double k1 = 3.0e5, k2 = 3.0e5;            // stiffness [N/m²]
  double c_delta1 = 1000, c_delta2 = 1000;  // viscosity [N s/m²]
  // Object, MODEL.md §3
  double M = 0.040;                          // mass [kg]
  double I_XX = 1.133e-5, I_YY = 6.0e-6, I_ZZ = 1.133e-5;  // body inertia [kg m²]
  double l1 = 0.015, l2 = 0.015;             // distance from the centre of mass to the faces [m]
  double h = 0.050, d = 0.030;               // face height (Y) and depth (Z) [m]
  double c_phi = 0.001;                      // spin viscosity about the frame x-axis [N m s]
  // Controller, MODEL.md §9
  double f_d = 1.0;                          // internal force [N]
  double c1 = 0.001, c2 = 0.001, c20 = 0.006;  // joint damping [N m s]
  double gamma_M = 0.050;
  double gamma_N1 = 5.0e-4, gamma_N2 = 5.0e-4, gamma_N02 = 5.0e-4;
  double M_hat0 = 0.020;                     // initial mass estimate [kg]
  double N_hat1_0 = 0, N_hat2_0 = 0, N_hat02_0 = 0;  // initial estimates [N]
  // Off by default (MODEL.md §9): add the fingers' own gravity torques g_i(q_i) to u_i.
  bool gravity_compensation = false;
};

enum class Bound { Positive, NonNegative, Any };

struct ParameterInfo {
  std::string_view name;
  std::string_view group;  // table of the scenario file it lives in
  std::string_view unit;
  std::string_view doc;
  double Parameters::*member;
  Bound bound;
};

// Every real parameter, in a stable order. gravity_compensation is the one boolean.
std::span<const ParameterInfo> parameter_table();

// Thrown for a value out of its allowed range; what() is one line naming key, value, range.
class InvalidValue : public std::invalid_argument {
 public:
  InvalidValue(std::string key, std::string value, std::string allowed);
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// Checks every bound of the table; throws InvalidValue for the first one broken.
void validate(const Parameters& p);

std::string_view bound_text(Bound b);

}  // namespace softpinch
