// Finger kinematics (MODEL.md §2) and rotations (§1): link axes and tip centres against
// the elementary rotations, Jacobians and J̇q̇ against central finite differences, and the
// tips' angular velocities against the derivative of the link frames' rotation matrices.
#include <cstdint>
#include <random>

#include <gtest/gtest.h>

#include "softpinch/kinematics.hpp"
#include "softpinch/rotation.hpp"
#include "test_support.hpp"

namespace softpinch {
namespace {

using test::D;
using test::kFdStep;
using test::kFdTol;

// Closed forms compared with closed forms: rounding only.
constexpr double kRoundTol = 1e-14;
// log ∘ exp through atan2 and a division by |sin|: a few ε on angles up to ~3.5 rad.
constexpr double kLogTol = 1e-13;
constexpr int kSamples = 50;

Vec3<double> random_q(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  return Vec3<double>(u(rng), u(rng), u(rng));
}

FingerKinematics<double> kin(const Parameters& p, const Vec3<double>& q) {
  FingerKinematics<double> k;
  compute_finger_kinematics(p, q, k);
  return k;
}

// CHECK(p, q, qd, k) at kSamples random joint angles q (random_q) drawn from SEED, with
// rates qd ∈ (−1, 1)³ drawn after each q when WITH_RATES (zero otherwise), at the default
// parameters p and with k = kin(p, q). A fatal failure ends the loop.
template <class Check>
void for_random_joints(std::uint64_t seed, bool with_rates, Check&& check) {
  const Parameters p;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < kSamples; ++n) {
    const Vec3<double> q = random_q(rng);
    Vec3<double> qd = Vec3<double>::Zero();
    if (with_rates) qd = Vec3<double>(u(rng), u(rng), u(rng));
    check(p, q, qd, kin(p, q));
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(Rotation, MatrixOfExpIsRodriguesAndOrthonormal) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.7, 1.7);  // |θ| < 1.7·√3 < π
  for (int n = 0; n < kSamples; ++n) {
    const Vec3<double> th(u(rng), u(rng), u(rng));
    const double a = th.norm();
    const Vec3<double> e = th / a;
    Mat3<double> K;
    K << 0, -e.z(), e.y(), e.z(), 0, -e.x(), -e.y(), e.x(), 0;
    const Mat3<double> rodrigues = Mat3<double>::Identity() + std::sin(a) * K + (1 - std::cos(a)) * K * K;
    // Scale the quaternion: R uses quat/|quat|.
    const Mat3<double> R = rotation_matrix(Vec4<double>(2.5 * quaternion_exp(th)));
    EXPECT_LT((R - rodrigues).cwiseAbs().maxCoeff(), kRoundTol);
    EXPECT_LT((R.transpose() * R - Mat3<double>::Identity()).cwiseAbs().maxCoeff(), kRoundTol);
    EXPECT_NEAR(R.determinant(), 1.0, kRoundTol);
    EXPECT_LT((quaternion_log(quaternion_exp(th)) - th).norm(), kLogTol) << "log ∘ exp = id for |θ| < π";
  }
}

// Exp(θ) = (cos(a/2), sin(a/2)/a · θ), a = |θ|, and its derivative along d, both written
// out in long double, across the series branch of quaternion_exp (a < 0.1) and beyond.
TEST(Rotation, ExpAndItsDerivativeNearZero) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double a : {0.0, 1e-12, 1e-6, 1e-3, 0.02, 0.0999, 0.1001, 0.7, 2.5}) {
    for (int n = 0; n < 5; ++n) {
      const Vec3<double> e = Vec3<double>(u(rng), u(rng), u(rng)).normalized();
      const Vec3<double> d(u(rng), u(rng), u(rng));
      const Vec3<double> th = a * e;
      Vec3<D> thd;
      for (int i = 0; i < 3; ++i) thd[i] = D(th[i], d[i]);
      const Vec4<D> q = quaternion_exp(thd);
      using LD = long double;
      LD c, s, dc, ds_coef;  // Exp = (c, s θ); d/dt = (dc, s d + ds_coef θ)
      const LD al = a, proj = a > 0 ? LD(th.dot(d)) / al : 0;  // d|θ|/dt
      if (a > 0) {
        c = std::cos(al / 2);
        s = std::sin(al / 2) / al;
        dc = -std::sin(al / 2) / 2 * proj;
        ds_coef = (al / 2 * std::cos(al / 2) - std::sin(al / 2)) / (al * al) * proj;
      } else {
        c = 1; s = 0.5L; dc = 0; ds_coef = 0;
      }
      EXPECT_NEAR(q[0].val, double(c), kRoundTol) << "a = " << a;
      EXPECT_NEAR(q[0].der, double(dc), kRoundTol) << "a = " << a;
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(q[1 + i].val, double(s * th[i]), kRoundTol) << "a = " << a;
        EXPECT_NEAR(q[1 + i].der, double(s * d[i] + ds_coef * th[i]), kRoundTol) << "a = " << a;
      }
    }
  }
}

TEST(Rotation, QuaternionRateIsBodyAngularVelocityAndPlusIsBodyIncrement) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < kSamples; ++n) {
    const Vec4<double> quat = quaternion_exp(Vec3<double>(2 * u(rng), 2 * u(rng), 2 * u(rng)));
    const Vec3<double> w(u(rng), u(rng), u(rng));
    // dR/dt = R [ω]× (MODEL.md §1), with the quaternion moving at quaternion_rate.
    const Vec4<double> qr = quaternion_rate(quat, w);
    Vec4<D> qd;
    for (int i = 0; i < 4; ++i) qd[i] = D(quat[i], qr[i]);
    const auto [R, Rdot] = test::frame_rate(rotation_matrix(qd));
    Mat3<double> W;
    W << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
    EXPECT_LT((Rdot - R * W).cwiseAbs().maxCoeff(), kRoundTol);
    // quat ⊞ θ = R Exp([θ]×): a body increment.
    const Vec3<double> th = 0.3 * w;
    const Mat3<double> Rplus = rotation_matrix(quaternion_plus(quat, th));
    EXPECT_LT((Rplus - R * rotation_matrix(quaternion_exp(th))).cwiseAbs().maxCoeff(), kRoundTol);
  }
}

TEST(Kinematics, AxesAndTipCentresAreTheElementaryRotations) {
  for_random_joints(1, false, [](const Parameters& p, const Vec3<double>& q, const Vec3<double>&,
                                 const FingerKinematics<double>& k) {
    const Vec3<double> a1 = test::Rz(q[0]) * Vec3<double>::UnitY();
    const Vec3<double> a2 = test::Rx(q[1]) * test::Rz(q[2]) * Vec3<double>::UnitY();
    EXPECT_LT((k.a1 - a1).norm(), kRoundTol);
    EXPECT_LT((k.a2 - a2).norm(), kRoundTol);
    EXPECT_LT((k.x01 - p.l11 * a1).norm(), kRoundTol);
    EXPECT_LT((k.x02 - (Vec3<double>(p.L, 0, 0) + p.l21 * a2)).norm(), kRoundTol);
  });
  // Joint angle zero points both links straight down (+y).
  const FingerKinematics<double> k0 = kin(Parameters{}, Vec3<double>::Zero());
  EXPECT_EQ(k0.a1, Vec3<double>::UnitY());
  EXPECT_EQ(k0.a2, Vec3<double>::UnitY());
}

TEST(Kinematics, JacobiansMatchCentralDifferences) {
  for_random_joints(2, false, [](const Parameters& p, const Vec3<double>& q, const Vec3<double>&,
                                 const FingerKinematics<double>& k) {
    for (int j = 0; j < 3; ++j) {
      const Vec3<double> e = kFdStep * Vec3<double>::Unit(j);
      const FingerKinematics<double> kp = kin(p, q + e), km = kin(p, q - e);
      const Vec3<double> d01 = (kp.x01 - km.x01) / (2 * kFdStep);
      const Vec3<double> d02 = (kp.x02 - km.x02) / (2 * kFdStep);
      if (j == 0) {
        EXPECT_LT((k.J01 - d01).norm(), kFdTol);
        EXPECT_LT(d02.norm(), kFdTol) << "x02 does not depend on q11";
      } else {
        EXPECT_LT((k.J02.col(j - 1) - d02).norm(), kFdTol) << "column " << j - 1;
        EXPECT_LT(d01.norm(), kFdTol) << "x01 does not depend on q2";
      }
    }
  });
}

TEST(Kinematics, TipBiasAccelerationsMatchCentralDifferences) {
  for_random_joints(3, true, [](const Parameters& p, const Vec3<double>& q, const Vec3<double>& qd,
                                const FingerKinematics<double>& k) {
    const FingerKinematics<double> kp = kin(p, q + kFdStep * qd), km = kin(p, q - kFdStep * qd);
    // J̇ q̇ = d/dh [J(q + h q̇) q̇] at h = 0.
    const Vec3<double> fd1 = (kp.J01 * qd[0] - km.J01 * qd[0]) / (2 * kFdStep);
    const Vec3<double> fd2 = (kp.J02 * qd.tail<2>() - km.J02 * qd.tail<2>()) / (2 * kFdStep);
    EXPECT_LT((tip_bias_acceleration_1(p, k, qd) - fd1).norm(), kFdTol);
    EXPECT_LT((tip_bias_acceleration_2(p, k, qd) - fd2).norm(), kFdTol);
    // Ẇ2 q̇2 = d/dh [ω_f2(q + h q̇, q̇)] (W1 is constant).
    const Vec3<double> fdw = (tip_angular_velocity_2(kp, qd) - tip_angular_velocity_2(km, qd)) / (2 * kFdStep);
    EXPECT_LT((tip_angular_bias_2(k, qd) - fdw).norm(), kFdTol / p.l21) << "rad/s², no length factor";
  });
}

// [ω_f]× = Ṙ Rᵀ of the link frames Rz(q11) and Rx(q20) Rz(q21), differentiated exactly
// with dual numbers through the elementary rotations written out in the test.
TEST(Kinematics, TipAngularVelocitiesAreLinkFrameRates) {
  for_random_joints(4, true, [](const Parameters&, const Vec3<double>& q, const Vec3<double>& qd,
                                const FingerKinematics<double>& k) {
    const D q11(q[0], qd[0]), q20(q[1], qd[1]), q21(q[2], qd[2]);
    const Mat3<D> R1 = test::Rz(q11);
    const Mat3<D> R2 = test::Rx(q20) * test::Rz(q21);
    for (int f = 0; f < 2; ++f) {
      const auto [R, Rdot] = test::frame_rate(f == 0 ? R1 : R2);
      const Mat3<double> W = Rdot * R.transpose();
      EXPECT_LT((W + W.transpose()).cwiseAbs().maxCoeff(), kRoundTol) << "Ṙ Rᵀ is skew";
      const Vec3<double> w = test::vee(W);
      const Vec3<double> lib = f == 0 ? tip_angular_velocity_1(qd) : tip_angular_velocity_2(k, qd);
      EXPECT_LT((lib - w).norm(), kRoundTol) << "finger " << f + 1;
    }
  });
}

}  // namespace
}  // namespace softpinch
