// Physical and controller parameters (MODEL.md §14) and their table of names, units and
// allowed ranges. Names follow MODEL.md and are unique: the scenario files, --set and the
// JSON outputs all use them.
#pragma once

#include <array>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace softpinch {

// T is double everywhere except where an analysis differentiates with respect to a
// parameter: then T is a dual number (cast_parameters).
template <class T>
struct BasicParameters {
  T g = 9.81;  // gravity along +y [m/s²]
  // Finger 1 (one joint about z through O), MODEL.md §2
  T l11 = 0.040;       // link length [m]
  T m11 = 0.043;       // link mass, tip included [kg]
  T I_XX11 = 5.375e-7; // inertia about the link's own axis [kg m²] (finger 1 never turns about it)
  T I_YY11 = 6.002e-6; // inertia about a transverse axis through the centre of mass [kg m²]
  // Finger 2 (saddle joint at O'), MODEL.md §2
  T l21 = 0.040;
  T m21 = 0.060;
  T I_XX21 = 7.5e-7;
  T I_YY21 = 8.375e-6;
  T r0 = 0.005;  // link radius [m] (enters only through the inertias above)
  T L = 0.063;   // distance O to O' [m]
  // Soft hemispherical tips, MODEL.md §5
  T r1 = 0.010, r2 = 0.010;            // tip radii [m]
  T k1 = 3.0e5, k2 = 3.0e5;            // stiffness [N/m²]
  T c_delta1 = 1000, c_delta2 = 1000;  // viscosity [N s/m²]
  // Object, MODEL.md §3
  T M = 0.040;                          // mass [kg]
  T I_XX = 1.133e-5, I_YY = 6.0e-6, I_ZZ = 1.133e-5;  // body inertia [kg m²]
  T l1 = 0.015, l2 = 0.015;             // distance from the centre of mass to the faces [m]
  T h = 0.050, d = 0.030;               // face height (Y) and depth (Z) [m]
  T c_phi = 0.001;                      // spin viscosity about the frame x-axis [N m s]
  // Controller, MODEL.md §9
  T f_d = 1.0;                          // internal force [N]
  T c1 = 0.001, c2 = 0.001, c20 = 0.006;  // joint damping [N m s]
  T gamma_M = 0.050;
  T gamma_N1 = 5.0e-4, gamma_N2 = 5.0e-4, gamma_N02 = 5.0e-4;
  T M_hat0 = 0.020;                     // initial mass estimate [kg]
  T N_hat1_0 = 0, N_hat2_0 = 0, N_hat02_0 = 0;  // initial estimates [N]
  // Off by default (MODEL.md §9): add the fingers' own gravity torques g_i(q_i) to u_i.
  bool gravity_compensation = false;
};
using Parameters = BasicParameters<double>;

// Calls f(name, field) for every real parameter of p, in the order of parameter_table()
// (a test checks the two lists against each other). P is BasicParameters<T>, const or not.
template <class P, class F>
void for_each_parameter(P& p, F&& f) {
  f("g", p.g);
  f("l11", p.l11);
  f("m11", p.m11);
  f("I_XX11", p.I_XX11);
  f("I_YY11", p.I_YY11);
  f("l21", p.l21);
  f("m21", p.m21);
  f("I_XX21", p.I_XX21);
  f("I_YY21", p.I_YY21);
  f("r0", p.r0);
  f("L", p.L);
  f("r1", p.r1);
  f("r2", p.r2);
  f("k1", p.k1);
  f("k2", p.k2);
  f("c_delta1", p.c_delta1);
  f("c_delta2", p.c_delta2);
  f("M", p.M);
  f("I_XX", p.I_XX);
  f("I_YY", p.I_YY);
  f("I_ZZ", p.I_ZZ);
  f("l1", p.l1);
  f("l2", p.l2);
  f("h", p.h);
  f("d", p.d);
  f("c_phi", p.c_phi);
  f("f_d", p.f_d);
  f("c1", p.c1);
  f("c20", p.c20);
  f("c2", p.c2);
  f("gamma_M", p.gamma_M);
  f("gamma_N1", p.gamma_N1);
  f("gamma_N2", p.gamma_N2);
  f("gamma_N02", p.gamma_N02);
  f("M_hat0", p.M_hat0);
  f("N_hat1_0", p.N_hat1_0);
  f("N_hat2_0", p.N_hat2_0);
  f("N_hat02_0", p.N_hat02_0);
}

// p with every real parameter converted to S (gravity_compensation copied).
template <class S, class T>
BasicParameters<S> cast_parameters(const BasicParameters<T>& p) {
  BasicParameters<S> out;
  out.gravity_compensation = p.gravity_compensation;
  std::array<double, 38> values{};
  int i = 0;
  for_each_parameter(p, [&](std::string_view, const double& v) { values[i++] = v; });
  i = 0;
  for_each_parameter(out, [&](std::string_view, S& v) { v = S(values[i++]); });
  return out;
}

// Sets the real parameter called name to value; false when there is none of that name.
template <class T>
bool set_parameter(BasicParameters<T>& p, std::string_view name, const T& value) {
  bool found = false;
  for_each_parameter(p, [&](std::string_view n, T& field) {
    if (n == name) {
      field = value;
      found = true;
    }
  });
  return found;
}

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
