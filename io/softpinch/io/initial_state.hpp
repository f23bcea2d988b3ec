// From a scenario to what a run starts from: the pose of MODEL.md §15, the model (whose
// controller references q(0)), and the initial state with the scenario's velocities.
// `simulate`, the equilibrium commands and every study sample start here, so a study row
// and a `simulate` run with the same inputs begin from the same bits.
#pragma once

#include "softpinch/closed_loop.hpp"
#include "softpinch/model.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/io/scenario.hpp"

namespace softpinch::io {

struct InitialState {
  Pose pose;
  Model model;
  Vec5<double> nu0;          // free velocities at t = 0 (initial_free_velocity)
  StateVector<double> y0;    // make_state(pose.X, nu0)
};

// The pose of §15 for S. A pose whose compressions are "desired" (Δx_di of Eq. 35, computed
// from f_d, k_i, r_i, l_i) names those inputs and the Δx_di they gave when it fails, as a
// value computed from others must. Throws PoseError.
Pose initial_pose(const Scenario& s);

// Throws PoseError (pose not buildable or not physical, spin rate not settable) and
// InvalidValue (parameters).
InitialState initial_state(const Scenario& s);

}  // namespace softpinch::io
