// softpinch.parameters, parameter_info, desired_compression, simulate (Run) and view.
#include <chrono>
#include <filesystem>
#include <optional>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "interruptible.hpp"
#include "state.hpp"
#include "softpinch/app/view.hpp"
#include "softpinch/io/json_output.hpp"
#include "softpinch/io/trajectory_csv.hpp"
#include "softpinch/model.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/workspace.hpp"

namespace softpinch::python {

namespace {

namespace fs = std::filesystem;

py::dict parameters(const py::object& scenario_arg, const py::object& set) {
  const std::string scenario = name_or_path(scenario_arg, "scenario");
  const io::Scenario s = app::resolve_scenario(scenario, set_assignments(set));
  return to_python(io::parameters_json(s)).cast<py::dict>();
}

py::dict parameter_info() {
  py::dict out;
  for (const io::Setting& st : io::settings()) {
    py::dict d;
    d["table"] = std::string(st.table);
    d["unit"] = std::string(st.unit);
    d["meaning"] = std::string(st.doc);
    switch (st.kind) {
      case io::SettingKind::Real: d["kind"] = "real"; break;
      case io::SettingKind::RealOrDesired: d["kind"] = "real or \"desired\""; break;
      case io::SettingKind::Bool: d["kind"] = "bool"; break;
      case io::SettingKind::Choice: d["kind"] = "choice"; break;
    }
    if (st.kind == io::SettingKind::Choice) {
      py::list choices;
      for (const auto& c : st.choices) choices.append(std::string(c));
      d["allowed"] = choices;
    } else if (st.kind == io::SettingKind::Bool) {
      d["allowed"] = "true or false";
    } else {
      d["allowed"] = std::string(bound_text(st.bound));
    }
    out[py::str(std::string(st.name))] = d;
  }
  return out;
}

py::dict desired_compression(const py::object& scenario_arg, const py::object& set) {
  const std::string scenario = name_or_path(scenario_arg, "scenario");
  const io::Scenario s = app::resolve_scenario(scenario, set_assignments(set));
  const DesiredCompression d = softpinch::desired_compression(s.params);
  py::dict out;
  out["F"] = d.F;
  out["dx_d1"] = d.dx1;
  out["dx_d2"] = d.dx2;
  return out;
}

std::string text_or_empty(const std::optional<double>& v) { return v ? number_text(*v) : ""; }

Run simulate(const py::object& scenario_arg, const py::object& set, std::optional<double> t_end,
             std::optional<double> dt_out, std::optional<std::string> method, std::optional<double> max_steps,
             std::optional<double> max_rows) {
  const std::string scenario = name_or_path(scenario_arg, "scenario");
  std::vector<std::string> sets = set_assignments(set);
  if (method) sets.push_back("method=" + *method);
  io::RunLimits limits;
  if (max_steps) limits.max_steps = io::parse_limit("max_steps", number_text(*max_steps));
  if (max_rows) limits.max_rows = io::parse_limit("max_rows", number_text(*max_rows));
  return run_scenario(app::simulate_scenario(scenario, sets, text_or_empty(t_end), text_or_empty(dt_out), limits));
}

// The columns of trajectory.csv as read-only 1-D views of the recorded rows (strided, one
// value every io::kTrajectoryColumns), whose base owns a share of the recording: no copy,
// and no reference back to the Run (which holds the dict).
py::dict trajectory(const Run& r) {
  if (!r.trajectory_arrays) {
    const std::vector<std::string>& names = io::trajectory_columns();
    const auto nc = static_cast<py::ssize_t>(names.size());
    const auto nr = static_cast<py::ssize_t>(r.recorded->trajectory.size()) / nc;
    constexpr auto w = static_cast<py::ssize_t>(sizeof(double));
    const py::capsule owner(new std::shared_ptr<const app::RecordedRun>(r.recorded), [](void* p) {
      delete static_cast<std::shared_ptr<const app::RecordedRun>*>(p);
    });
    py::array_t<double> rows({nr, nc}, {nc * w, w}, r.recorded->trajectory.data(), owner);
    rows.attr("setflags")(py::arg("write") = false);  // the columns take its flags
    py::dict columns;
    for (py::ssize_t c = 0; c < nc; ++c)
      columns[py::str(names[static_cast<std::size_t>(c)])] =
          py::array_t<double>({nr}, {nc * w}, r.recorded->trajectory.data() + c, rows);
    r.trajectory_arrays = std::move(columns);
  }
  return r.trajectory_arrays.cast<py::dict>();
}

std::string save(const Run& r, const fs::path& dir, bool plot, bool view) {
  app::SimulateOptions opt;
  opt.plot = plot;
  opt.view = view;
  interruptible([&] {
    app::save_recorded_run(r.scenario, *r.recorded, dir, opt);
    if (view) app::write_view(dir);
  });
  return dir.string();
}

std::string view(const fs::path& run_dir, const std::optional<fs::path>& out) {
  return interruptible([&] { return app::write_view(run_dir, out.value_or(fs::path{})).file.string(); });
}

// For benchmarks/python_overhead.py: the seconds of each of REPEATS calls of what simulate
// does in C++ (the scenario resolved and checked, the run recorded), with no Python between,
// on the thread simulate's work runs on (the worker, from the main thread) or, with
// ON_CALLING_THREAD, on the caller's.
std::vector<double> time_simulate_in_cpp(const std::string& scenario, int repeats, bool on_calling_thread) {
  auto work = [&] {
    std::vector<double> seconds;
    for (int k = 0; k < repeats; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const io::Scenario s = app::simulate_scenario(scenario, {}, "", "", io::RunLimits{});
      const app::RecordedRun r = app::record_run(s, true);
      seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (r.trajectory.empty()) throw std::runtime_error("no trajectory");
    }
    return seconds;
  };
  if (!on_calling_thread) return interruptible(work);
  const py::gil_scoped_release no_gil;
  return work();
}

// A Run's state: its scenario and what the run recorded (its final observables and Δx_d are
// those of the run's model, computed again when read back).
py::bytes run_state(const Run& r) {
  StateWriter w("Run");
  w(r.scenario, r.recorded->run, r.recorded->pose, r.recorded->trajectory, r.recorded->summary);
  return w.bytes();
}

Run run_from_state(const py::bytes& state) {
  Run r;
  app::RecordedRun rec;
  StateReader in(state, "Run");
  in(r.scenario, rec.run, rec.pose, rec.trajectory, rec.summary).finish();
  const Model model(r.scenario.params, rec.pose.X.q);
  Workspace<double> ws;
  rec.final_state = observe(model, rec.run.final_state, ws);
  rec.dxd = model.dxd;
  r.recorded = std::make_shared<const app::RecordedRun>(std::move(rec));
  return r;
}

}  // namespace

Run run_scenario(const io::Scenario& s) {
  Run r{s, {}, {}};
  r.recorded = std::make_shared<const app::RecordedRun>(interruptible([&] { return app::record_run(s, true); }));
  return r;
}

void bind_run(py::module_& m) {
  m.def("parameters", &parameters, py::arg("scenario") = "paper", py::arg("set") = py::none(),
        R"(The settings of a scenario, as `softpinch parameters` lists them: a dict name -> value.

scenario: a shipped scenario's name ("paper", "centred", ...) or a .toml path.
set: a dict {NAME: VALUE} (or a list of "NAME=VALUE" strings) applied on top, as --set.
Raises InputError for an unknown scenario, setting or value.)");
  m.def("parameter_info", &parameter_info,
        R"(Every setting: a dict name -> {"table", "unit", "meaning", "kind", "allowed"}.)");
  m.def("desired_compression", &desired_compression, py::arg("scenario") = "paper", py::arg("set") = py::none(),
        R"(The desired tip compressions of Eq. 35: a dict {"F", "dx_d1", "dx_d2"} [N, m, m].)");

  py::class_<Run> run(m, "Run", R"(One closed-loop run held in memory (softpinch.simulate, Study.replay).

status: "held", "contact_lost", "tip_crushed", "off_face", "past_rim" or "integration_failed".
t_stop: when the run stopped [s].
summary: summary.json of the run, as a dict.
trajectory: trajectory.csv's columns (in order) as 1-D float64 arrays, unrounded (the file
    rounds t to 9 and the other columns to 12 significant digits).
save(dir): the files of `softpinch simulate --out dir`.
Pickled (and copied) with its data: scenario, status, summary, trajectory.)");
  run.def_property_readonly(
          "status", [](const Run& r) { return std::string(status_name(r.recorded->run.status)); }, "How the run ended.")
      .def_property_readonly("t_stop", [](const Run& r) { return r.recorded->run.t_end; }, "When the run stopped [s].")
      .def_property_readonly(
          "summary", [](const Run& r) { return file_json(r.recorded->summary); }, "summary.json of the run, as a dict.")
      .def_property_readonly("trajectory", &trajectory,
                             "trajectory.csv's columns, in order, as 1-D float64 arrays (unrounded).")
      .def(
          "to_pandas", [](const Run& r) { return data_frame(trajectory(r)); },
          "The trajectory as a pandas DataFrame, one column per trajectory.csv column (pandas must be installed).")
      .def_property_readonly(
          "scenario", [](const Run& r) { return r.scenario.name; }, "The scenario's name.")
      .def("save", &save, py::arg("dir"), py::arg("plot") = true, py::arg("view") = false,
           R"(Writes DIR/trajectory.csv, summary.json and (plot) transients.png, and (view) view.html:
the files of `softpinch simulate --out DIR`, byte for byte but for summary.json's wall_seconds.
Returns DIR. Raises OSError when DIR cannot be written.)")
      .def("__repr__", [](const Run& r) {
        return "<softpinch.Run " + r.scenario.name + ": " + std::string(status_name(r.recorded->run.status)) +
               " at t = " + number_text(r.recorded->run.t_end) + " s>";
      });
  add_pickling(run, &run_state, &run_from_state, [](const Run& r) {
    return Run{r.scenario, r.recorded, {}};  // the same recording (it never changes), arrays of its own
  });

  m.def("simulate", &simulate, py::arg("scenario") = "paper", py::arg("set") = py::none(),
        py::arg("t_end") = py::none(), py::arg("dt_out") = py::none(), py::arg("method") = py::none(),
        py::arg("max_steps") = py::none(), py::arg("max_rows") = py::none(),
        R"(Simulates the closed loop (`softpinch simulate`) and returns the Run, held in memory.

scenario: a shipped name or a .toml path; set: settings as --set (a dict or "NAME=VALUE" list);
t_end, dt_out: end time and sample spacing [s] (default: the scenario's);
method: "auto", "dopri5", "dop853", "rk4", "rodas4" or "ros34pw2"; max_steps, max_rows: the limits on
integration steps and on the samples held (as --max-steps, --max-rows; default 1e8 and 1e6).
A run whose own checks fail returns with status "integration_failed"; it does not raise.
Raises InputError for bad input and KeyboardInterrupt on Ctrl-C (within a second).)");
  m.def("_time_simulate_in_cpp", &time_simulate_in_cpp, py::arg("scenario"), py::arg("repeats"),
        py::arg("on_calling_thread") = false,
        "For benchmarks/python_overhead.py: seconds of each C++ call that simulate makes, without Python.");
  m.def("view", &view, py::arg("run_dir"), py::arg("out") = py::none(),
        R"(Writes the 3-D view of a saved run (`softpinch view`): RUN_DIR/view.html, or OUT. Returns its path.)");
}

}  // namespace softpinch::python
