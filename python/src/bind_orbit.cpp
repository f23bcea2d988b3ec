// softpinch.orbit: a periodic orbit of the spin, or the return map's drift per period
// (app/orbit.hpp), as a dict: the summary, one period's columns and the multipliers.
#include <complex>
#include <filesystem>
#include <optional>
#include <string>

#include <pybind11/complex.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "interruptible.hpp"
#include "softpinch/app/orbit.hpp"
#include "softpinch/app/orbit_files.hpp"

namespace softpinch::python {

namespace {

namespace fs = std::filesystem;

py::dict orbit(const py::object& scenario_arg, const py::object& set, std::optional<double> from_simulation,
               const py::object& at, std::optional<double> amplitude, std::optional<double> tolerance,
               const std::optional<fs::path>& out, bool plot) {
  app::OrbitRequest req;
  req.scenario = name_or_path(scenario_arg, "scenario");
  req.sets = set_assignments(set);
  if (from_simulation) req.from_simulation = number_text(*from_simulation);
  if (!at.is_none()) req.at = name_or_path(at, "at");
  if (amplitude) req.amplitude = number_text(*amplitude);
  if (tolerance) req.tolerance = number_text(*tolerance);
  req.plot = plot && out.has_value();
  req.quiet = true;
  const app::OrbitReport rep = interruptible([&] { return out ? app::orbit_into(req, *out) : app::orbit_run(req); });
  std::vector<double> rows;
  for (const auto& [t, y] : rep.period) {
    const std::vector<double> v = app::orbit_period_values(*rep.model, y, t);
    rows.insert(rows.end(), v.begin(), v.end());
  }
  py::array_t<std::complex<double>> values(static_cast<py::ssize_t>(rep.solve.multipliers.size()));
  py::list kinds;
  for (size_t i = 0; i < rep.solve.multipliers.size(); ++i) {
    values.mutable_at(i) = rep.solve.multipliers[i].value;
    kinds.append(std::string(analysis::multiplier_kind_name(rep.solve.multipliers[i].kind)));
  }
  py::dict d;
  d["summary"] = file_json(rep.summary);
  d["period"] = column_arrays(app::orbit_period_columns(), rows);
  d["multipliers"] = values;
  d["multiplier_kinds"] = kinds;
  return d;
}

}  // namespace

void bind_orbit(py::module_& m) {
  using namespace pybind11::literals;
  m.def("orbit", &orbit, "scenario"_a = "paper", "set"_a = py::none(), "from_simulation"_a = py::none(),
        "at"_a = py::none(), "amplitude"_a = py::none(), "tolerance"_a = py::none(), "out"_a = py::none(),
        "plot"_a = true,
        "A periodic orbit of the spin, or the return map's drift per period where none closes (softpinch "
        "orbit): {'summary': orbit.json, 'period': {column: array} as orbit.csv, 'multipliers': complex array, "
        "'multiplier_kinds': ['time' | 'family' | 'nontrivial', ...]}. Starts from the scenario's state (after "
        "from_simulation seconds), or from a swing of amplitude rad along the spin mode of X_d (or of the "
        "equilibrium file at). With out=DIR the files are written there too (and the picture, unless plot=False).");
}

}  // namespace softpinch::python
