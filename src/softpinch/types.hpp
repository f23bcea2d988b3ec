// Fixed-size Eigen types and the configuration of the fingers–object system.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace softpinch {

template <class S> using Vec3 = Eigen::Matrix<S, 3, 1>;
template <class S> using Vec4 = Eigen::Matrix<S, 4, 1>;
template <class S> using Vec5 = Eigen::Matrix<S, 5, 1>;
template <class S> using Vec9 = Eigen::Matrix<S, 9, 1>;
template <class S> using Mat3 = Eigen::Matrix<S, 3, 3>;
template <class S> using Mat4 = Eigen::Matrix<S, 4, 4>;
template <class S> using Mat32 = Eigen::Matrix<S, 3, 2>;
template <class S> using Mat49 = Eigen::Matrix<S, 4, 9>;
template <class S> using Mat95 = Eigen::Matrix<S, 9, 5>;
template <class S> using Row9 = Eigen::Matrix<S, 1, 9>;

// Number of velocity coordinates v = (q̇11, q̇20, q̇21, ẋ, ω) (MODEL.md §8),
// rolling rows, and free velocities ν = (q̇11, q̇20, q̇21, r_Xᵀẋ, ω_X).
inline constexpr int kNv = 9;
inline constexpr int kNc = 4;
inline constexpr int kNfree = 5;

// Configuration X = (q, x, R) with R held as a quaternion.
template <class S>
struct Configuration {
  Vec3<S> q = Vec3<S>::Zero();     // joint angles (q11, q20, q21)             [rad]
  Vec3<S> x = Vec3<S>::Zero();     // object centre of mass, frame components   [m]
  Vec4<S> quat = Vec4<S>::UnitX();  // (w, x, y, z), body to frame; need not be exactly unit: R uses quat/|quat|
};

}  // namespace softpinch
