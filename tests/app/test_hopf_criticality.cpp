// stability.json's hopf.criticality (app/hopf_criticality.hpp): every field the normal form's,
// the words following the signs, and no block where c_φ* is not located.
#include <cmath>

#include <gtest/gtest.h>

#include "hopf_fixture.hpp"
#include "softpinch/app/hopf_criticality.hpp"

namespace {

using namespace softpinch;
using namespace softpinch::analysis;

TEST(HopfCriticality, TheBlockIsTheNormalFormsWithItsWordsFromTheSigns) {
  const test::PaperEquilibrium& e = test::paper();
  const DampingHopf& h = test::paper_hopf();
  const HopfNormalForm f = spin_hopf_normal_form(e.model, e.X, h.c_star, h.eigenvalue);
  ASSERT_TRUE(f.computed) << f.message;
  const nlohmann::json j = app::hopf_criticality_json(e.model, e.X, h);
  ASSERT_TRUE(j.at("computed").get<bool>());
  EXPECT_EQ(j.at("c1")[0].get<double>(), f.c1.real());
  EXPECT_EQ(j.at("c1")[1].get<double>(), f.c1.imag());
  EXPECT_EQ(j.at("c1_error").get<double>(), f.c1_error);
  EXPECT_EQ(j.at("l1").get<double>(), f.l1);
  EXPECT_EQ(j.at("drift_coupling").get<double>(), f.drift_coupling);
  EXPECT_EQ(j.at("type"), f.c1.real() < 0 ? "supercritical" : "subcritical");
  EXPECT_EQ(j.at("family_case"), f.drift_coupling < 0 ? "elliptic" : "hyperbolic");
  // The drift and the gradient in the chart: the kernel's coordinates mapped back.
  ASSERT_EQ(j.at("drift").size(), 9u);
  ASSERT_EQ(j.at("growth_gradient").size(), 9u);
  const Eigen::VectorXd d = f.kernel * f.drift, g = f.kernel * f.growth_gradient;
  for (int i = 0; i < 9; ++i) {
    EXPECT_EQ(j.at("drift")[static_cast<size_t>(i)].get<double>(), d[i]) << i;
    EXPECT_EQ(j.at("growth_gradient")[static_cast<size_t>(i)].get<double>(), g[i]) << i;
  }
  EXPECT_LT(d.tail<5>().norm(), 1e-6 * d.norm());  // the family's tangent has no velocity
  // The classical orbit exists only where dRe λ/dc and Re c1 have one sign.
  const double ratio = h.re_derivative / f.c1.real();
  if (ratio > 0) {
    EXPECT_NEAR(j.at("orbit_amplitude_coefficient").get<double>(), std::sqrt(ratio), 1e-15 * std::sqrt(ratio));
  } else {
    EXPECT_TRUE(j.at("orbit_amplitude_coefficient").is_null());
    EXPECT_EQ(j.at("orbit_side"), "none");
  }
  DampingHopf unlocated = h;
  unlocated.status = HopfStatus::spin_stable_without_damping;
  EXPECT_TRUE(app::hopf_criticality_json(e.model, e.X, unlocated).is_null());
}

}  // namespace
