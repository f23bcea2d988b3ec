// The initial pose builder of MODEL.md §15: the six equations hold at the returned pose
// (checked with the library's residual and with the geometry recomputed independently),
// for several specs including rotated R(0); unreachable and invalid specs are refused.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"
#include "test_support.hpp"

namespace softpinch {
namespace {

// The project's bound on the pose residual [m].
constexpr double kPoseResidualTol = 1e-12;
// Rotation matrices from two constructions: rounding of O(1) entries.
constexpr double kRotRoundTol = 1e-15;

std::vector<PoseSpec> specs() {
  std::vector<PoseSpec> out;
  out.push_back(PoseSpec{});  // the paper scenario
  PoseSpec centred;           // the second scenario: contacts centred in Z
  centred.mean_Z = 0;
  out.push_back(centred);
  PoseSpec rotated;  // a rotated R(0), unequal compressions, contacts off centre
  rotated.rot0 = Vec3<double>(0.2, -0.1, 0.05);
  rotated.dx1 = 2.0e-3;
  rotated.dx2 = 3.5e-3;
  rotated.dY = 1.5e-3;
  rotated.dZ = -2e-3;
  rotated.mean_Y = 4e-3;
  rotated.mean_Z = 3e-3;
  out.push_back(rotated);
  PoseSpec tilted;  // turned about the frame y and z axes
  tilted.rot0 = Vec3<double>(0.0, 0.3, -0.08);
  tilted.mean_Y = -6e-3;
  out.push_back(tilted);
  PoseSpec spun;  // turned about the opposition axis
  spun.rot0 = Vec3<double>(0.6, 0.0, 0.0);
  out.push_back(spun);
  return out;
}

TEST(Pose, ResidualsVanishAtTheReturnedPose) {
  const Parameters p;
  const DesiredCompression dxd = desired_compression(p);
  for (const PoseSpec& spec : specs()) {
    const Pose pose = build_initial_pose(p, spec);
    EXPECT_LE(pose.residual, kPoseResidualTol);
    PoseSpec filled = spec;  // NaN compressions mean Δx_di
    if (std::isnan(filled.dx1)) filled.dx1 = dxd.dx1;
    if (std::isnan(filled.dx2)) filled.dx2 = dxd.dx2;
    const auto r = pose_residual<double>(p, filled, pose.X.quat, pose.X.q, pose.X.x);
    EXPECT_LE(r.cwiseAbs().maxCoeff(), kPoseResidualTol);
    // The orientation is R(0) = Exp(rot0) itself.
    const Mat3<double> R0 = Eigen::AngleAxisd(spec.rot0.norm(), spec.rot0.norm() > 0 ? spec.rot0.normalized()
                                                                                       : Vec3<double>::UnitX())
                                .toRotationMatrix();
    EXPECT_LT((rotation_matrix(pose.X.quat) - R0).cwiseAbs().maxCoeff(), kRotRoundTol);
    // The same six conditions, from the geometry written out in the tests.
    const test::IndependentContact c = test::independent_contact(p, pose.X);
    EXPECT_NEAR(c.dx1, filled.dx1, kPoseResidualTol);
    EXPECT_NEAR(c.dx2, filled.dx2, kPoseResidualTol);
    EXPECT_NEAR(c.Y1 - c.Y2, filled.dY, kPoseResidualTol);
    EXPECT_NEAR(c.Z1 - c.Z2, filled.dZ, kPoseResidualTol);
    EXPECT_NEAR(0.5 * (c.Y1 + c.Y2), filled.mean_Y, kPoseResidualTol);
    EXPECT_NEAR(0.5 * (c.Z1 + c.Z2), filled.mean_Z, kPoseResidualTol);
    // And the pose is physical (MODEL.md §4).
    const Model m(p, pose.X.q);
    FingerKinematics<double> k;
    compute_finger_kinematics(p, pose.X.q, k);
    ContactGeometry<double> geo;
    compute_contact_geometry(p, k, pose.X, geo);
    for (double margin : physical_margins(m, geo).value) EXPECT_GT(margin, 0);
  }
}

TEST(Pose, RandomSpecsWithRandomParameters) {
  std::mt19937_64 rng(71);
  int built = 0;
  for (int n = 0; n < 40; ++n) {
    const Parameters p = test::random_parameters(rng);
    const PoseSpec spec = test::random_pose_spec(rng, p);
    try {
      const Pose pose = build_initial_pose(p, spec);
      EXPECT_LE(pose.residual, kPoseResidualTol);
      EXPECT_LE(pose_residual<double>(p, spec, pose.X.quat, pose.X.q, pose.X.x).cwiseAbs().maxCoeff(),
                kPoseResidualTol);
      ++built;
    } catch (const PoseError&) {
      // out of reach: allowed, but it must be rare for specs this close to the default
    }
  }
  EXPECT_GE(built, 35);
}

TEST(Pose, UnreachablePoseThrowsPoseError) {
  const Parameters p;
  PoseSpec far;  // contacts 0.2 m apart along the faces: no finger reaches that
  far.dY = 0.2;
  EXPECT_THROW(build_initial_pose(p, far), PoseError);
  PoseSpec off;  // Newton converges, but the contacts lie beyond the face (|Y_i| > h/2)
  off.mean_Y = 0.024;
  EXPECT_THROW(build_initial_pose(p, off), PoseError);
  PoseSpec rim;  // the object turned so far that finger 2 touches past its rim
  rim.rot0 = Vec3<double>(0, 0, 0.1);
  EXPECT_THROW(build_initial_pose(p, rim), PoseError);
}

TEST(Pose, CompressionsOutsideTheTipAreInvalid) {
  const Parameters p;
  for (double dx : {p.r1, 1.5 * p.r1, 0.0, -1e-3}) {
    for (const char* key : {"dx1_0", "dx2_0"}) {
      PoseSpec s;
      (key[2] == '1' ? s.dx1 : s.dx2) = dx;
      try {
        build_initial_pose(p, s);
        ADD_FAILURE() << key << " = " << dx << " accepted";
      } catch (const InvalidValue& e) {
        EXPECT_EQ(e.key(), key);
      }
    }
  }
}

}  // namespace
}  // namespace softpinch
