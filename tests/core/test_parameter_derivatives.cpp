// Derivatives with respect to a parameter: a model of dual numbers (cast_model) carries
// ∂/∂p exactly through every stage of the core. Checked against central differences of
// the double model for every real parameter, on the potential, the closed-loop right-hand
// side, the desired compressions and the derived constants; and the parameter list against
// the parameter table.
#include <cmath>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "softpinch/closed_loop.hpp"
#include "softpinch/energy.hpp"
#include "test_support.hpp"

namespace softpinch {
namespace {

using test::D;

TEST(ParameterDerivatives, ParameterListMatchesTable) {
  Parameters p;
  std::vector<std::string> names;
  std::vector<const double*> fields;
  for_each_parameter(p, [&](std::string_view n, double& v) {
    names.emplace_back(n);
    fields.push_back(&v);
  });
  const auto table = parameter_table();
  ASSERT_EQ(names.size(), table.size());
  for (size_t i = 0; i < table.size(); ++i) {
    EXPECT_EQ(names[i], table[i].name);
    EXPECT_EQ(fields[i], &(p.*table[i].member)) << names[i];
  }
}

TEST(ParameterDerivatives, CastKeepsEveryValue) {
  Parameters p;
  int i = 0;
  for_each_parameter(p, [&](std::string_view, double& v) { v = 1.0 + 0.01 * ++i; });
  p.gravity_compensation = true;
  const BasicParameters<D> pd = cast_parameters<D>(p);
  EXPECT_TRUE(pd.gravity_compensation);
  std::vector<double> a, b;
  for_each_parameter(p, [&](std::string_view, const double& v) { a.push_back(v); });
  for_each_parameter(pd, [&](std::string_view, const D& v) {
    b.push_back(v.val);
    EXPECT_EQ(v.der, 0.0);
  });
  EXPECT_EQ(a, b);
  EXPECT_FALSE(set_parameter(p, "no_such", 1.0));
  EXPECT_TRUE(set_parameter(p, "k2", 7.0));
  EXPECT_EQ(p.k2, 7.0);
}

// Quantities of the model at a fixed state y, as a vector: V, the closed-loop ẏ, Δx_d1,
// Δx_d2, H1, Ip, fd_over_r, y0_sum0 and the §4 margins.
template <class T>
std::vector<T> quantities(const BasicModel<T>& m, const StateVector<double>& y) {
  const StateVector<T> yt = y.cast<T>();
  Workspace<T> ws;
  StateVector<T> ydot;
  closed_loop_rhs(m, yt, ws, ydot);
  std::vector<T> out;
  out.push_back(potential_energy(m, configuration_of(yt), ws));
  for (int i = 0; i < ydot.size(); ++i) out.push_back(ydot[i]);
  out.insert(out.end(), {m.dxd.dx1, m.dxd.dx2, m.H1, m.Ip, m.fd_over_r, m.y0_sum0});
  const auto margins = contact_margins(m.p, ws.geo);
  for (int i = 0; i < margins.size(); ++i) out.push_back(margins[i]);
  return out;
}

TEST(ParameterDerivatives, EveryParameterAgainstCentralDifferences) {
  const test::Scenario sc;
  // A moving, deformed state near the paper's pose: every term of ẏ is non-zero.
  // Joint angles off q(0), so that the estimators' terms are non-zero too.
  StateVector<double> y = sc.y0;
  y.segment<3>(StateIndex::q) += Vec3<double>(2e-3, -1e-3, 1.5e-3);
  y.segment<5>(StateIndex::nu) << 0.3, -0.2, 0.25, 0.01, -0.02;
  const std::set<std::string> unused = {"r0", "I_XX11"};  // documented as not entering the model
  int checked = 0;
  for (const ParameterInfo& info : parameter_table()) {
    const double p0 = sc.model.p.*info.member;
    BasicModel<D> md = cast_model<D>(sc.model);
    BasicParameters<D> pd = md.p;
    set_parameter(pd, info.name, D(p0, 1.0));
    md = BasicModel<D>(pd, sc.model.q0);
    const std::vector<D> exact = quantities(md, y);
    // Central differences with a relative step; the error is O(h²) plus rounding O(ε/h).
    const double h = 1e-5 * (p0 != 0 ? std::abs(p0) : 1.0);
    Parameters pp = sc.model.p, pm = sc.model.p;
    pp.*info.member = p0 + h;
    pm.*info.member = p0 - h;
    const std::vector<double> fp = quantities(Model(pp, sc.model.q0), y);
    const std::vector<double> fm = quantities(Model(pm, sc.model.q0), y);
    const std::vector<double> plain = quantities(sc.model, y);
    double scale = 0, err = 0, size = 0;
    for (size_t i = 0; i < exact.size(); ++i) {
      const double fd = (fp[i] - fm[i]) / (2 * h);
      // Each quantity relative to its own size, so small rates weigh as much as V.
      const double ref = std::max(std::abs(exact[i].val), 1e-300);
      err = std::max(err, std::abs(exact[i].der - fd) * std::abs(p0 != 0 ? p0 : 1.0) / ref);
      scale = std::max(scale, std::abs(exact[i].der) * std::abs(p0 != 0 ? p0 : 1.0) / ref);
      size = std::max(size, std::abs(exact[i].val - plain[i]) / ref);
    }
    EXPECT_LT(size, 1e-14) << info.name << ": the dual model's values differ from the double model's";
    EXPECT_LT(err, 1e-6) << info.name << " (largest relative sensitivity " << scale << ")";
    if (unused.count(std::string(info.name))) EXPECT_EQ(scale, 0.0) << info.name;
    else EXPECT_GT(scale, 0.0) << info.name << " moves nothing";
    ++checked;
  }
  EXPECT_EQ(checked, 38);
}

}  // namespace
}  // namespace softpinch
