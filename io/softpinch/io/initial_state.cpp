#include "softpinch/io/initial_state.hpp"

namespace softpinch::io {

InitialState initial_state(const Scenario& s) {
  const Pose pose = build_initial_pose(s.params, resolved_pose(s));
  const Vec5<double> nu0 = initial_free_velocity(s.params, pose.X, s.velocity);
  return InitialState{pose, Model(s.params, pose.X.q), nu0, make_state(pose.X, nu0)};
}

}  // namespace softpinch::io
