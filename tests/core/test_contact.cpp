// Contact geometry (MODEL.md §4, Eq. 4–7): compressions, face coordinates, contact points
// and rim angles against the formulas written out in the test, and the gradients G_i of
// Δx_i against central differences along X ⊞ h v (orientation moved on SO(3)).
#include <random>

#include <gtest/gtest.h>

#include "softpinch/contact.hpp"
#include "softpinch/observables.hpp"
#include "test_support.hpp"

namespace softpinch {
namespace {

using test::kFdStep;
using test::kFdTol;

// Closed forms against closed forms on lengths ≤ 0.1 m: rounding only.
constexpr double kRoundTol = 1e-15;
// cos θ_i is a quotient of lengths ~1e-3 m: rounding ≈ ε / 1e-3 relative to those lengths.
constexpr double kCosTol = 1e-13;
// Entries of G_i are up to ~1 (r_X components): rounding on O(1) numbers.
constexpr double kUnitRoundTol = 1e-14;
constexpr int kStates = 40;

ContactGeometry<double> geometry(const Parameters& p, const Configuration<double>& X) {
  FingerKinematics<double> k;
  compute_finger_kinematics(p, X.q, k);
  ContactGeometry<double> c;
  compute_contact_geometry(p, k, X, c);
  return c;
}

TEST(Contact, GeometryMatchesModelFormulas) {
  test::for_random_states(21, kStates, [](const test::RandomState& s, std::mt19937_64&) {
    const Parameters& p = s.p;
    const Configuration<double> X = configuration_of(s.y);
    const ContactGeometry<double> c = geometry(p, X);
    const test::IndependentContact ref = test::independent_contact(p, X);
    EXPECT_NEAR(c.dx1, ref.dx1, kRoundTol);
    EXPECT_NEAR(c.dx2, ref.dx2, kRoundTol);
    EXPECT_NEAR(c.Y1, ref.Y1, kRoundTol);
    EXPECT_NEAR(c.Y2, ref.Y2, kRoundTol);
    EXPECT_NEAR(c.Z1, ref.Z1, kRoundTol);
    EXPECT_NEAR(c.Z2, ref.Z2, kRoundTol);
    EXPECT_LT((c.xc1 - ref.xc1).norm(), kRoundTol);
    EXPECT_LT((c.xc2 - ref.xc2).norm(), kRoundTol);
    // The contact point O_i has body coordinates ((−1)^i l_i, Y_i, Z_i).
    EXPECT_LT((ref.R.transpose() * (ref.xc1 - X.x) - Vec3<double>(-p.l1, ref.Y1, ref.Z1)).norm(), kRoundTol);
    EXPECT_LT((ref.R.transpose() * (ref.xc2 - X.x) - Vec3<double>(p.l2, ref.Y2, ref.Z2)).norm(), kRoundTol);
    // It lies on the tip sphere: |x_i − x0i| = r_i − Δx_i.
    EXPECT_NEAR((ref.xc1 - ref.x01).norm(), p.r1 - ref.dx1, kRoundTol);
    EXPECT_NEAR((ref.xc2 - ref.x02).norm(), p.r2 - ref.dx2, kRoundTol);
    // cos θ_i = (x_i − x0i)ᵀ a_i / |x_i − x0i|, a_i the link axis.
    FingerKinematics<double> k;
    compute_finger_kinematics(p, X.q, k);
    EXPECT_NEAR(c.cos_rim1, (ref.xc1 - ref.x01).normalized().dot(k.a1), kCosTol);
    EXPECT_NEAR(c.cos_rim2, (ref.xc2 - ref.x02).normalized().dot(k.a2), kCosTol);
  });
}

// MODEL.md §4: in the default pose finger 2 touches 83° from its link axis, finger 1 well inside.
TEST(Contact, DefaultPoseRimAngles) {
  const test::Scenario sc;
  const ContactGeometry<double> c = geometry(sc.p, sc.pose.X);
  EXPECT_GT(rim_angle_deg(c.cos_rim2), 83.0);
  EXPECT_LT(rim_angle_deg(c.cos_rim2), 84.0);
  EXPECT_LT(rim_angle_deg(c.cos_rim1), 83.0);
}

// Δẋ_i = G_i v for any v ∈ R⁹ (not only admissible ones), X moving as X ⊞ h v.
TEST(Contact, CompressionGradientsMatchCentralDifferencesOnSO3) {
  test::for_random_states(22, kStates, [](const test::RandomState& s, std::mt19937_64& rng) {
    const Configuration<double> X = configuration_of(s.y);
    const ContactGeometry<double> c = geometry(s.p, X);
    for (int trial = 0; trial < 3; ++trial) {
      const Vec9<double> v = test::random_v(rng);
      const ContactGeometry<double> cp = geometry(s.p, test::config_plus(X, v, kFdStep));
      const ContactGeometry<double> cm = geometry(s.p, test::config_plus(X, v, -kFdStep));
      EXPECT_NEAR(c.G1.dot(v), (cp.dx1 - cm.dx1) / (2 * kFdStep), kFdTol);
      EXPECT_NEAR(c.G2.dot(v), (cp.dx2 - cm.dx2) / (2 * kFdStep), kFdTol);
    }
    // Column by column, so that a wrong entry cannot hide behind a cancellation.
    for (int j = 0; j < kNv; ++j) {
      const Vec9<double> e = Vec9<double>::Unit(j);
      const ContactGeometry<double> cp = geometry(s.p, test::config_plus(X, e, kFdStep));
      const ContactGeometry<double> cm = geometry(s.p, test::config_plus(X, e, -kFdStep));
      EXPECT_NEAR(c.G1(j), (cp.dx1 - cm.dx1) / (2 * kFdStep), kFdTol) << "entry " << j;
      EXPECT_NEAR(c.G2(j), (cp.dx2 - cm.dx2) / (2 * kFdStep), kFdTol) << "entry " << j;
    }
  });
}

// R is built from quat/|quat|: the geometry does not see the quaternion's scale.
TEST(Contact, QuaternionScaleIsIrrelevant) {
  std::mt19937_64 rng(23);
  const test::RandomState s = test::random_state(rng, false);
  Configuration<double> X = configuration_of(s.y);
  const ContactGeometry<double> c = geometry(s.p, X);
  X.quat *= 1.7;
  const ContactGeometry<double> c2 = geometry(s.p, X);
  EXPECT_NEAR(c.dx1, c2.dx1, kRoundTol);
  EXPECT_NEAR(c.Z2, c2.Z2, kRoundTol);
  EXPECT_LT((c.G1 - c2.G1).norm(), kUnitRoundTol);
}

}  // namespace
}  // namespace softpinch
