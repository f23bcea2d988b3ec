// Shared helpers of the physics tests: the default scenario, random physical states,
// motion on the configuration manifold (X ⊞ h v), dual-number seeding and a few
// independent re-statements of MODEL.md formulas.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/closed_loop.hpp"
#include "softpinch/dual.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/rotation.hpp"
#include "softpinch/simulator.hpp"
#include "softpinch/simulator.hpp"

namespace softpinch::test {

using D = Dual<double>;

// The paper scenario (MODEL.md §14–15): Parameters{}, PoseSpec{}, zero velocities.
struct Scenario {
  Parameters p;
  Pose pose;
  Model model;
  StateVector<double> y0;

  explicit Scenario(const Parameters& params = Parameters{}, const PoseSpec& spec = PoseSpec{},
                    const Vec5<double>& nu0 = Vec5<double>::Zero())
      : p(params), pose(build_initial_pose(params, spec)), model(params, pose.X.q),
        y0(make_state(pose.X, nu0)) {}
};

// X ⊞ h v: q + h q̇, x + h ẋ, quat ⊗ Exp(h ω) (body increment, MODEL.md §1).
inline Configuration<double> config_plus(const Configuration<double>& X, const Vec9<double>& v, double h) {
  Configuration<double> Y;
  Y.q = X.q + h * v.head<3>();
  Y.x = X.x + h * v.segment<3>(3);
  Y.quat = quaternion_plus(X.quat, Vec3<double>(h * v.tail<3>()));
  return Y;
}

// The configuration as duals whose derivative part is the tangent of the motion with
// velocity v: (q̇, ẋ, dquat/dt = ½ quat ⊗ (0, ω)).
inline Configuration<D> dual_config(const Configuration<double>& X, const Vec9<double>& v) {
  Configuration<D> Y;
  const Vec4<double> qr = quaternion_rate(X.quat, Vec3<double>(v.tail<3>()));
  for (int i = 0; i < 3; ++i) {
    Y.q[i] = D(X.q[i], v[i]);
    Y.x[i] = D(X.x[i], v[3 + i]);
  }
  for (int i = 0; i < 4; ++i) Y.quat[i] = D(X.quat[i], qr[i]);
  return Y;
}

// A whole state vector as duals with tangent ydot.
inline StateVector<D> dual_state(const StateVector<double>& y, const StateVector<double>& ydot) {
  StateVector<D> yd;
  for (int i = 0; i < kNy; ++i) yd[i] = D(y[i], ydot[i]);
  return yd;
}

template <int N>
Eigen::Matrix<double, N, 1> values(const Eigen::Matrix<D, N, 1>& a) {
  Eigen::Matrix<double, N, 1> r;
  for (int i = 0; i < N; ++i) r[i] = a[i].val;
  return r;
}
template <int N>
Eigen::Matrix<double, N, 1> derivatives(const Eigen::Matrix<D, N, 1>& a) {
  Eigen::Matrix<double, N, 1> r;
  for (int i = 0; i < N; ++i) r[i] = a[i].der;
  return r;
}

// Central differences of the geometry along X ⊞ h v (kinematics, contact, rolling rows):
// lengths ≲ 0.05 m and rates |q̇|, |ω| ≤ 1, |ẋ| ≤ 0.01. With h = 1e-5 the truncation
// ≈ h² · 0.05 / 6 and the rounding ≈ ε · 0.05 / h are both ≈ 1e-12 (in the compared
// quantity's units, m/s or m/s²): 1e-10 leaves ~100×.
inline constexpr double kFdStep = 1e-5;
inline constexpr double kFdTol = 1e-10;

// The value and derivative parts of a dual rotation matrix: R and Ṙ of a frame moving
// along the duals' direction.
struct FrameRate {
  Mat3<double> R, Rdot;
};
inline FrameRate frame_rate(const Mat3<D>& Rd) {
  FrameRate f;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      f.R(i, j) = Rd(i, j).val;
      f.Rdot(i, j) = Rd(i, j).der;
    }
  return f;
}

// Right-handed elementary rotations, written out here (independent of the library).
template <class S>
Mat3<S> Rx(const S& a) {
  using std::cos; using std::sin;
  Mat3<S> R;
  R << S(1), S(0), S(0), S(0), cos(a), -sin(a), S(0), sin(a), cos(a);
  return R;
}
template <class S>
Mat3<S> Rz(const S& a) {
  using std::cos; using std::sin;
  Mat3<S> R;
  R << cos(a), -sin(a), S(0), sin(a), cos(a), S(0), S(0), S(0), S(1);
  return R;
}

// vee of a (nearly) skew matrix: [w]× ↦ w.
inline Vec3<double> vee(const Mat3<double>& W) {
  return Vec3<double>(0.5 * (W(2, 1) - W(1, 2)), 0.5 * (W(0, 2) - W(2, 0)), 0.5 * (W(1, 0) - W(0, 1)));
}

// Contact geometry of MODEL.md §4 written out directly from the frame vectors.
struct IndependentContact {
  Mat3<double> R;
  Vec3<double> x01, x02;     // tip centres
  double dx1, dx2, Y1, Y2, Z1, Z2;
  Vec3<double> xc1, xc2;     // contact points x_i = x0i − (−1)^i (r_i − Δx_i) r_X
};

inline IndependentContact independent_contact(const Parameters& p, const Configuration<double>& X) {
  IndependentContact c;
  c.R = rotation_matrix(X.quat);  // quaternion → matrix is checked on its own in test_kinematics
  const Vec3<double> rX = c.R.col(0), rY = c.R.col(1), rZ = c.R.col(2);
  c.x01 = p.l11 * (Rz(X.q[0]) * Vec3<double>::UnitY());
  c.x02 = Vec3<double>(p.L, 0, 0) + p.l21 * (Rx(X.q[1]) * Rz(X.q[2]) * Vec3<double>::UnitY());
  c.dx1 = p.r1 + p.l1 + (c.x01 - X.x).dot(rX);
  c.dx2 = p.r2 + p.l2 - (c.x02 - X.x).dot(rX);
  c.Y1 = (c.x01 - X.x).dot(rY); c.Z1 = (c.x01 - X.x).dot(rZ);
  c.Y2 = (c.x02 - X.x).dot(rY); c.Z2 = (c.x02 - X.x).dot(rZ);
  c.xc1 = c.x01 + (p.r1 - c.dx1) * rX;   // −(−1)^1 = +1
  c.xc2 = c.x02 - (p.r2 - c.dx2) * rX;   // −(−1)^2 = −1
  return c;
}

// Random parameters around the defaults: unequal stiffnesses, radii and dampings.
inline Parameters random_parameters(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Parameters p;
  p.k1 = 1.5e5 + 3.0e5 * u(rng);
  p.k2 = 1.5e5 + 3.0e5 * u(rng);
  p.r1 = 0.009 + 0.003 * u(rng);
  p.r2 = 0.009 + 0.003 * u(rng);
  p.c_delta1 = 2000 * u(rng);
  p.c_delta2 = 2000 * u(rng);
  p.c_phi = 0.002 * u(rng);
  p.c1 = 0.002 * u(rng);
  p.c2 = 0.002 * u(rng);
  p.c20 = 0.01 * u(rng);
  p.f_d = 0.5 + 1.5 * u(rng);
  p.M = 0.02 + 0.04 * u(rng);
  p.I_XX = 0.8e-5 + 0.6e-5 * u(rng);
  p.I_YY = 0.4e-5 + 0.4e-5 * u(rng);
  p.I_ZZ = 0.8e-5 + 0.6e-5 * u(rng);
  p.M_hat0 = 0.01 + 0.03 * u(rng);
  p.N_hat1_0 = 0.02 * (u(rng) - 0.5);
  p.N_hat2_0 = 0.02 * (u(rng) - 0.5);
  p.N_hat02_0 = 0.02 * (u(rng) - 0.5);
  p.gamma_M = 0.03 + 0.04 * u(rng);
  p.gravity_compensation = u(rng) < 0.3;
  return p;
}

// A random pose spec within the physical limits (MODEL.md §4, §15).
inline PoseSpec random_pose_spec(std::mt19937_64& rng, const Parameters& p) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const DesiredCompression dxd = desired_compression(p);
  PoseSpec s;
  // Turning about the frame z-axis tilts the faces towards one tip's rim (finger 2 touches
  // 83° from its axis by default), so that component stays small.
  s.rot0 = Vec3<double>(0.3 * u(rng), 0.15 * u(rng), 0.03 * u(rng));
  s.dx1 = dxd.dx1 * (1.0 + 0.4 * u(rng));
  s.dx2 = dxd.dx2 * (1.0 + 0.4 * u(rng));
  s.dY = 2e-3 * u(rng);
  s.dZ = 3e-3 * u(rng);
  s.mean_Y = 6e-3 * u(rng);
  s.mean_Z = 6e-3 * u(rng);
  return s;
}

// Random free velocity ν of realistic size: joint rates ~0.1–1 rad/s, ~0.01 m/s, spin ~1 rad/s.
inline Vec5<double> random_nu(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return Vec5<double>(u(rng), u(rng), u(rng), 0.01 * u(rng), u(rng));
}

// A random velocity v ∈ R⁹, not admissible in general.
inline Vec9<double> random_v(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec9<double> v;
  for (int i = 0; i < 3; ++i) v[i] = u(rng);
  for (int i = 3; i < 6; ++i) v[i] = 0.01 * u(rng);
  for (int i = 6; i < 9; ++i) v[i] = u(rng);
  return v;
}

// A random physical state: random pose (build_initial_pose), random ν, optionally random
// parameters; the model's reference angles q(0) are moved off the pose so that the
// estimators N̂, M̂ are not at their initial values.
struct RandomState {
  Parameters p;
  Pose pose;
  Model model;
  StateVector<double> y;
};

inline RandomState random_state(std::mt19937_64& rng, bool random_params) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (;;) {
    const Parameters p = random_params ? random_parameters(rng) : Parameters{};
    try {
      const Pose pose = build_initial_pose(p, random_pose_spec(rng, p));
      const Vec3<double> q0 = pose.X.q + 0.02 * Vec3<double>(u(rng), u(rng), u(rng));
      RandomState s{p, pose, Model(p, q0), make_state(pose.X, random_nu(rng), 0.01 * (u(rng) + 1.0))};
      return s;
    } catch (const PoseError&) {
      // an unreachable random spec: draw again
    }
  }
}

// CHECK(s, rng) at COUNT random states drawn one after another from SEED, every second one
// with random parameters too; the check draws what else it needs from the same RNG, so each
// test sees the states (and draws) it saw when it wrote this loop itself. A fatal failure
// ends the loop as it would in the test's own body.
template <class Check>
void for_random_states(std::uint64_t seed, int count, Check&& check) {
  std::mt19937_64 rng(seed);
  for (int n = 0; n < count; ++n) {
    check(random_state(rng, n % 2 == 1), rng);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

// X as the shortest text that reads back as X (for RecordProperty; io's formatter is a layer
// above the core).
inline std::string shortest(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

// Default run options (dopri5 at rtol 1e-8, atol 1e-10) but for the run's length and its
// sample spacing (0: no samples).
inline SimulationOptions sim_options(double t_end, double dt_out) {
  SimulationOptions opt;
  opt.t_end = t_end;
  opt.dt_out = dt_out;
  return opt;
}

// A run with every sample it produced (t and the state), for the simulator's tests.
struct Sampled {
  SimulationResult result;
  std::vector<double> t;
  std::vector<StateVector<double>> y;
};

inline Sampled run(const Model& m, const StateVector<double>& y0, const SimulationOptions& opt) {
  Sampled s;
  s.result = simulate(m, y0, opt, [&](double t, const StateVector<double>& y) {
    s.t.push_back(t);
    s.y.push_back(y);
  });
  return s;
}

// The margins of MODEL.md §4 at y.
inline Margins margins_at(const Model& m, const StateVector<double>& y) {
  Workspace<double> ws;
  compute_positions(m, configuration_of(y), ws);
  return physical_margins(m, ws.geo);
}

// d/dt of margin j at y along the admissible motion (central difference along X ⊞ h v).
inline double margin_rate(const Model& m, const StateVector<double>& y, int j) {
  Workspace<double> ws;
  evaluate_state(m, y, ws);
  const Configuration<double> X = configuration_of(y);
  constexpr double h = 1e-7;
  const Vec5<double> rest = Vec5<double>::Zero();
  return (margins_at(m, make_state(config_plus(X, ws.v, h), rest)).value[j] -
          margins_at(m, make_state(config_plus(X, ws.v, -h), rest)).value[j]) /
         (2 * h);
}

}  // namespace softpinch::test
