// The pieces of the module, one file each: runs (parameters, simulate, Run, view), analysis
// (equilibrium, stability, continuation) and studies. module.cpp calls the bind_ functions.
#pragma once

#include <string>

#include <pybind11/pybind11.h>

#include "softpinch/app/simulate.hpp"
#include "softpinch/io/scenario.hpp"

namespace softpinch::python {

namespace py = pybind11;

// A run held in memory (the value of softpinch.simulate and Study.replay).
struct Run {
  io::Scenario scenario;
  app::RecordedRun recorded;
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
