#include "softpinch/io/initial_state.hpp"

#include <cmath>
#include <string>

#include "softpinch/io/number_format.hpp"

namespace softpinch::io {

Pose initial_pose(const Scenario& s) {
  const PoseSpec spec = resolved_pose(s);
  try {
    return build_initial_pose(s.params, spec);
  } catch (const PoseError& e) {
    // Only when an input of Eq. 35 was set: then the compression it derives may be the cause.
    const bool d1 = std::isnan(s.pose.dx1), d2 = std::isnan(s.pose.dx2);
    if ((!d1 && !d2) || !sets_desired_compression_input(s)) throw;
    std::string from = " (the initial compressions ";
    from += d1 && d2 ? "dx1_0, dx2_0 are" : d1 ? "dx1_0 is" : "dx2_0 is";
    from += " \"desired\": " + desired_compression_inputs(s) + " give dx_d1 = " + format_number(spec.dx1) +
            " m, dx_d2 = " + format_number(spec.dx2) + " m, Eq. 35)";
    throw PoseError(e.what() + from);
  }
}

InitialState initial_state(const Scenario& s) {
  const Pose pose = initial_pose(s);
  const Vec5<double> nu0 = initial_free_velocity(s.params, pose.X, s.velocity);
  return InitialState{pose, Model(s.params, pose.X.q), nu0, make_state(pose.X, nu0)};
}

}  // namespace softpinch::io
