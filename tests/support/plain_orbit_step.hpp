// The return of a plain field on R³ to the section y = 0 with its monodromy, as the orbit
// tests' closed-form problems give it to orbit_shooting.hpp (a ReturnStep). The Jacobian is
// by central differences of step 1e-6: exact to rounding for the polynomial fields, far below
// the comparisons' tolerances for the others.
#pragma once

#include <string>

#include "softpinch/analysis/orbit_shooting.hpp"
#include "softpinch/analysis/variational_return.hpp"

namespace softpinch::test {

// FIELD(v) → f(v).
template <class Field>
analysis::ReturnStep plain_orbit_step(const Field& field, const Eigen::Vector3d& y,
                                      const analysis::VariationalControl& control) {
  using Vec3d = Eigen::Vector3d;
  using Mat3d = Eigen::Matrix3d;
  auto f = [&](const Vec3d& v, Vec3d& out) { out = field(v); };
  auto J = [&](const Vec3d& v, Mat3d& out) {
    for (int j = 0; j < 3; ++j) {
      Vec3d d = Vec3d::Zero();
      d[j] = 1e-6;
      out.col(j) = (field(Vec3d(v + d)) - field(Vec3d(v - d))) / 2e-6;
    }
  };
  const auto r = analysis::variational_return<3, 3>(f, J, [](Vec3d&) {}, [](const Vec3d&) { return std::string(); },
                                                    y, Mat3d(Mat3d::Identity()), 1, control);
  analysis::ReturnStep st;
  st.ok = r.returned;
  st.failure = r.failure;
  st.period = r.period;
  st.residual = r.y - y;
  st.monodromy = r.phi;
  st.field_start = field(y);
  st.field_return = field(r.y);
  return st;
}

}  // namespace softpinch::test
