// The pieces of the module, one file each: runs (parameters, simulate, Run, view), analysis
// (equilibrium, stability, continuation) and studies. module.cpp calls the bind_ functions.
#pragma once

#include <memory>
#include <string>

#include <pybind11/pybind11.h>

#include "softpinch/app/simulate.hpp"
#include "softpinch/io/scenario.hpp"

namespace softpinch::python {

namespace py = pybind11;

// A run held in memory (the value of softpinch.simulate and Study.replay). What it recorded
// never changes once made, and is shared: by copies of the Run, and by the arrays of
// Run.trajectory, which are views of its rows (no number copied) and keep them alive.
struct Run {
  io::Scenario scenario;
  std::shared_ptr<const app::RecordedRun> recorded;
  // Run.trajectory, built on first use and kept (its arrays read-only, so the one copy stays
  // what the run recorded).
  mutable py::object trajectory_arrays;
};

// The closed-loop run of S (checked), the GIL released and Ctrl-C honoured.
Run run_scenario(const io::Scenario& s);

void bind_run(py::module_& m);
void bind_analysis(py::module_& m);
void bind_study(py::module_& m);
void bind_track(py::module_& m);
void bind_orbit(py::module_& m);

}  // namespace softpinch::python
