// softpinch.track: the family track of a motion (app/track.hpp) as a dict of column arrays.
#include <filesystem>
#include <optional>
#include <string>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "interruptible.hpp"
#include "softpinch/app/track.hpp"
#include "softpinch/app/track_files.hpp"

namespace softpinch::python {

namespace {

namespace fs = std::filesystem;

py::dict track(const py::object& scenario_arg, const py::object& set, std::optional<double> t_end,
               std::optional<double> window, std::optional<double> dt_out, bool envelope,
               std::optional<double> tolerance, const std::optional<fs::path>& out, bool plot) {
  app::TrackRequest req;
  req.scenario = name_or_path(scenario_arg, "scenario");
  req.sets = set_assignments(set);
  if (t_end) req.t_end = number_text(*t_end);
  if (window) req.window = number_text(*window);
  if (dt_out) req.dt_out = number_text(*dt_out);
  if (tolerance) req.tolerance = number_text(*tolerance);
  req.envelope = envelope;
  req.plot = plot && out.has_value();
  req.quiet = true;
  const app::TrackReport rep =
      interruptible([&] { return out ? app::track_into(req, *out) : app::track_run(req); });
  std::vector<double> rows;
  rows.reserve(rep.rows.size() * app::track_columns().size());
  for (const auto& r : rep.rows) {
    const std::vector<double> v = app::track_values(r);
    rows.insert(rows.end(), v.begin(), v.end());
  }
  py::dict d;
  d["rows"] = column_arrays(app::track_columns(), rows);
  d["summary"] = file_json(rep.summary);
  return d;
}

}  // namespace

void bind_track(py::module_& m) {
  using namespace pybind11::literals;
  m.def("track", &track, "scenario"_a = "paper", "set"_a = py::none(), "t_end"_a = py::none(),
        "window"_a = py::none(), "dt_out"_a = py::none(), "envelope"_a = false, "tolerance"_a = py::none(),
        "out"_a = py::none(), "plot"_a = true,
        "Where on the equilibrium family a motion is, window by window (softpinch track): "
        "{'rows': {column: array} as family_track.csv, 'summary': track.json}. With out=DIR the files "
        "are written there too (and the picture, unless plot=False). envelope=True follows the envelope "
        "of the returns to the spin section instead of simulating every period.");
}

}  // namespace softpinch::python
