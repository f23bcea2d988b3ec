// The paper's scenario built once for every benchmark: model, initial state, and the
// state a given time into the run.
#pragma once

#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"

namespace softpinch::bench {

struct PaperFixture {
  Parameters p;
  Pose pose = build_initial_pose(p, PoseSpec{});
  Model model{p, pose.X.q};
  StateVector<double> y0 = make_state(pose.X, Vec5<double>(Vec5<double>::Zero()));

  StateVector<double> state_at(double t) const {
    SimulationOptions opt;
    opt.t_end = t;
    opt.dt_out = 0;
    return simulate(model, y0, opt).final_state;
  }
};

inline const PaperFixture& paper_fixture() {
  static const PaperFixture f;
  return f;
}

}  // namespace softpinch::bench
