// The paper equilibrium shared by the linearisation tests (stability, Hopf and their outputs):
// the paper scenario (Parameters{}, PoseSpec{}) and the polished end of a long, tightly
// integrated run from its pose: an exact rest point whose undamped spin mode grows
// (Re λ ≈ 1.8e-3 /s). Built once per test program.
#pragma once

#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"
#include "test_support.hpp"

namespace softpinch::test {

struct PaperEquilibrium : Scenario {  // p, pose, model, y0 of the paper scenario
  Configuration<double> X;

  PaperEquilibrium() {
    SimulationOptions opt;
    opt.t_end = 30;
    opt.dt_out = 0;
    opt.control.rtol = 1e-11;
    opt.control.atol = 1e-13;
    X = analysis::polish_equilibrium(model, configuration_of(simulate(model, y0, opt).final_state)).X;
  }

  // The model with other parameters, the same q0 (the estimators' reference).
  template <class Change>
  Model changed(Change&& change) const {
    Parameters q = p;
    change(q);
    return Model(q, pose.X.q);
  }
  // At k1 = k2 = k.
  Model at_stiffness(double k) const {
    return changed([k](Parameters& q) { q.k1 = q.k2 = k; });
  }
  // At spin viscosity c_phi.
  Model with_c_phi(double c_phi) const {
    return changed([c_phi](Parameters& q) { q.c_phi = c_phi; });
  }
};

inline const PaperEquilibrium& paper() {
  static const PaperEquilibrium e;
  return e;
}

}  // namespace softpinch::test
