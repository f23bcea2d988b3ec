// softpinch.equilibrium (Equilibrium), stability (Stability) and continuation (Branch).
#include <filesystem>
#include <optional>
#include <string>

#include <pybind11/complex.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "interruptible.hpp"
#include "state.hpp"
#include "softpinch/app/hopf_criticality.hpp"
#include "softpinch/app/continuation.hpp"
#include "softpinch/app/equilibrium.hpp"
#include "softpinch/app/stability.hpp"
#include "softpinch/io/initial_state.hpp"
#include "softpinch/io/interrupt.hpp"

namespace softpinch::python {

namespace {

namespace fs = std::filesystem;

analysis::EquilibriumSolver solver_of(const std::string& name) {
  try {
    return analysis::parse_solver(name);
  } catch (const std::invalid_argument&) {
    throw io::ScenarioError("solver = '" + name + "': allowed are ipopt, nlopt");
  }
}

// ---- Equilibrium -----------------------------------------------------------------------

struct Equilibrium {
  io::Scenario scenario;
  app::EquilibriumReport report;
};

Equilibrium equilibrium(const py::object& scenario_arg, const py::object& set, const std::string& solver) {
  const std::string scenario = name_or_path(scenario_arg, "scenario");
  app::EquilibriumRequest req;
  req.scenario = app::resolve_scenario(scenario, set_assignments(set));
  req.options.solver = solver_of(solver);
  req.quiet = true;
  Equilibrium e{req.scenario, {}};
  e.report = interruptible([&] { return app::compute_equilibrium(req); });
  return e;
}

// Its state: the scenario and the search's result, with equilibrium.json (which holds the
// observables at rest, the claims and the comparison, as Python reads them).
py::bytes equilibrium_state(const Equilibrium& e) {
  StateWriter w("Equilibrium");
  w(e.scenario, e.report.dir, e.report.equilibrium, e.report.starting_point, e.report.non_finite, e.report.json);
  return w.bytes();
}

Equilibrium equilibrium_from_state(const py::bytes& state) {
  Equilibrium e;
  StateReader in(state, "Equilibrium");
  in(e.scenario, e.report.dir, e.report.equilibrium, e.report.starting_point, e.report.non_finite, e.report.json)
      .finish();
  return e;
}

// ---- Stability -------------------------------------------------------------------------

struct Stability {
  io::Scenario scenario;
  Model model{Parameters{}};
  app::StabilityResult result;

  const analysis::StabilityReport& report() const {
    if (!result.report)
      throw std::runtime_error("the equilibrium did not converge (" + result.equilibrium.message +
                               "): there is no linearisation; see .equilibrium_status");
    return *result.report;
  }
};

Stability stability(const py::object& at, const py::object& set) {
  app::StabilityRequest req;
  req.quiet = true;
  std::vector<std::string> sets = set_assignments(set);
  if (py::isinstance<Equilibrium>(at)) {
    const Equilibrium& e = at.cast<const Equilibrium&>();
    req.scenario = e.scenario;
    for (const auto& a : sets) io::apply_setting(req.scenario, a);
    io::validate_scenario(req.scenario);
    req.at_point = e.report.equilibrium.X;
  } else {
    const std::string text = py::str(at);
    if (fs::path(text).extension() == ".json") {  // a stored equilibrium, as --at
      req.scenario = app::resolve_scenario("paper", sets);
      req.at = text;
    } else {
      req.scenario = app::resolve_scenario(text, sets);
    }
  }
  Stability st;
  st.scenario = req.scenario;
  st.result = interruptible([&] { return app::analyse_request(req); });
  const Pose pose = io::initial_pose(req.scenario);
  st.model = Model(req.scenario.params, pose.X.q);
  return st;
}

// Its state: the scenario, the equilibrium and its linearisation, stability.json; the model
// is the scenario's at its pose, made again as stability() makes it.
py::bytes stability_state(const Stability& st) {
  StateWriter w("Stability");
  const app::StabilityResult& r = st.result;
  w(st.scenario, r.dir, r.equilibrium, r.equilibrium_source, r.report, r.sweep_files, r.json_non_finite,
    r.sweep_non_finite, r.json);
  return w.bytes();
}

Stability stability_from_state(const py::bytes& state) {
  Stability st;
  StateReader in(state, "Stability");
  app::StabilityResult& r = st.result;
  in(st.scenario, r.dir, r.equilibrium, r.equilibrium_source, r.report, r.sweep_files, r.json_non_finite,
     r.sweep_non_finite, r.json)
      .finish();
  st.model = Model(st.scenario.params, io::initial_pose(st.scenario).X.q);
  return st;
}

py::array_t<std::complex<double>> eigenvalues(const Stability& st) {
  const auto& ev = st.report().eigenvalues;
  py::array_t<std::complex<double>> a(ev.size());
  for (int i = 0; i < ev.size(); ++i) a.mutable_data()[i] = ev[i];
  return a;
}

py::array_t<std::complex<double>> eigenvectors(const Stability& st) {
  const auto& V = st.report().eigenvectors;
  py::array_t<std::complex<double>> a({V.rows(), V.cols()});
  auto w = a.mutable_unchecked<2>();
  for (int i = 0; i < V.rows(); ++i)
    for (int j = 0; j < V.cols(); ++j) w(i, j) = V(i, j);
  return a;
}

py::dict hopf(const Stability& st, const std::string& parameter) {
  app::check_hopf_parameter(parameter);
  const Configuration<double> X = st.result.equilibrium.X;
  st.report();
  const analysis::DampingHopf h = interruptible([&] {
    analysis::DampingHopf out = analysis::locate_damping_hopf_with_error(st.model, X);
    io::throw_if_interrupted();
    return out;
  });
  nlohmann::json j = app::hopf_json(h);
  j["criticality"] = interruptible([&] { return app::hopf_criticality_json(st.model, X, h); });
  return file_json({{"hopf", j}}, "hopf").cast<py::dict>();
}

py::dict sweep(const Stability& st, const std::string& name, const std::vector<double>& values) {
  st.report();
  const std::vector<analysis::StabilityReport> reports =
      interruptible([&] { return app::sweep_reports(st.model, st.result.equilibrium.X, name, values); });
  const std::size_t n = reports.size();
  py::array verdict = object_array(n);
  py::array_t<std::int64_t> zero_count(static_cast<py::ssize_t>(n));
  std::vector<double> rows;
  const std::vector<std::string> names = {"spectral_abscissa", "spin_re", "spin_im", "spin_frequency_hz",
                                          "spin_natural_frequency_hz", "spin_damping_ratio", "spin_share",
                                          "jacobian_fd_error"};
  for (std::size_t k = 0; k < n; ++k) {
    const analysis::StabilityReport& r = reports[k];
    set_text(verdict, k, std::string(analysis::verdict_name(r.verdict)));
    zero_count.mutable_data()[k] = r.zero_count;
    for (double v : {r.spectral_abscissa, r.spin.eigenvalue.real(), r.spin.eigenvalue.imag(), r.spin.frequency_hz,
                     r.spin.natural_frequency_hz, r.spin.damping_ratio, r.spin.spin_share, r.jacobian_fd_error})
      rows.push_back(v);
  }
  py::dict out;
  out[py::str(name)] = float_array(values.data(), values.size());
  out["verdict"] = verdict;
  out["zero_count"] = zero_count;
  for (const auto& [k, v] : column_arrays(names, rows)) out[k] = v;
  return out;
}

// ---- Branch ----------------------------------------------------------------------------

// What a Branch read back from a pickle holds of its result: branch.csv's and
// special_points.csv's text and their row counts (its result keeps status, message and end).
struct BranchRows {
  std::string points_csv, special_csv;
  std::uint64_t points = 0, special = 0;
};

struct Branch {
  app::ContinuationRequest request;
  app::ContinuationOptionsText text;  // what the request was made from
  app::ContinuationOutputOptions outputs;
  app::ContinuationResult result;
  std::optional<BranchRows> restored;
};

std::string points_csv(const Branch& b) {
  return b.restored ? b.restored->points_csv : app::branch_csv(b.request, b.result);
}
std::string special_csv(const Branch& b) {
  return b.restored ? b.restored->special_csv : app::special_points_csv(b.request, b.result);
}
std::uint64_t point_count(const Branch& b) { return b.restored ? b.restored->points : b.result.branch.points.size(); }
std::uint64_t special_count(const Branch& b) {
  return b.restored ? b.restored->special : b.result.branch.special.size();
}

const std::set<std::string> kBranchIntegers = {"index", "stable", "zeros_ok", "newton_iterations",
                                               "refined", "iterations", "after_point", "located"};

Branch continuation(const py::object& scenario_arg, const std::string& param, double start, double stop,
                    const py::object& set, const std::string& phase, const std::string& phase_at,
                    std::optional<double> ds, std::optional<double> ds_max, std::optional<long long> max_steps,
                    const std::string& solver, std::optional<double> path_tol) {
  const io::Scenario s = app::resolve_scenario(name_or_path(scenario_arg, "scenario"), set_assignments(set));
  app::ContinuationOptionsText text;
  text.param = param + "=" + number_text(start) + ":" + number_text(stop);
  if (ds) text.ds = number_text(*ds);
  if (ds_max) text.ds_max = number_text(*ds_max);
  if (max_steps) text.max_steps = std::to_string(*max_steps);
  if (path_tol) text.path_tol = number_text(*path_tol);
  text.solver = solver;
  text.phase = phase;
  text.phase_at = phase_at;
  Branch b;
  b.text = text;
  b.outputs.quiet = true;
  b.request = app::continuation_request(s, text, b.outputs);
  b.result = interruptible([&] {
    app::ContinuationResult r = app::run_continuation(b.request);
    io::throw_if_interrupted();
    return r;
  });
  // Refused as the command refuses them (exit 2): a setting that does not move X_d, a start
  // that is not a grasp.
  if (b.result.status == app::ContinuationStatus::setting_not_in_balance)
    throw io::ScenarioError("param " + param + ": " + b.result.message);
  if (b.result.status == app::ContinuationStatus::start_not_physical) throw io::ScenarioError(b.result.message);
  return b;
}

std::string save_branch(Branch& b, const fs::path& dir, bool plot, bool hopf_curve) {
  if (b.result.status != app::ContinuationStatus::done)
    throw std::runtime_error("the continuation did not run (" + std::string(app::continuation_status_name(b.result.status)) +
                             ": " + b.result.message + "): nothing to save");
  if (b.restored) {  // read back from a pickle: the branch again (the same numbers), checked against its rows
    app::ContinuationResult r = interruptible([&] {
      app::ContinuationResult out = app::run_continuation(b.request);
      io::throw_if_interrupted();
      return out;
    });
    if (app::branch_csv(b.request, r) != b.restored->points_csv)
      throw std::runtime_error("the branch computed again to save it differs from the pickled one: nothing saved");
    b.result = std::move(r);
    b.restored.reset();
  }
  app::ContinuationOutputOptions opt = b.outputs;
  opt.plot = plot;
  opt.hopf_curve = hopf_curve;
  interruptible([&] { app::write_continuation(b.request, opt, b.result, dir); });
  return dir.string();
}

template <class A, class T>
void text_fields(A& a, T& t) {
  a(t.param, t.ds, t.ds_max, t.max_steps, t.path_tol, t.solver, t.phase, t.phase_at, t.observable, t.hopf_curve,
    t.over, t.at);
}

// Its state: the scenario and the options' texts (the request is made from them again), the
// status, message and end, and the two files' rows.
py::bytes branch_state(const Branch& b) {
  StateWriter w("Branch");
  w(b.request.scenario);
  text_fields(w, b.text);
  w(b.result.status, b.result.message, b.result.branch.end, points_csv(b), special_csv(b), point_count(b),
    special_count(b));
  return w.bytes();
}

Branch branch_from_state(const py::bytes& state) {
  Branch b;
  StateReader in(state, "Branch");
  io::Scenario s;
  in(s);
  text_fields(in, b.text);
  BranchRows& rows = b.restored.emplace();
  in(b.result.status, b.result.message, b.result.branch.end, rows.points_csv, rows.special_csv, rows.points,
     rows.special)
      .finish();
  b.outputs.quiet = true;
  b.request = app::continuation_request(s, b.text, b.outputs);
  return b;
}

void bind_equilibrium(py::module_& m) {
  py::class_<Equilibrium> equilibrium_class(m, "Equilibrium", R"(X_d, the rest point the closed loop reaches (softpinch.equilibrium).

q, x, quaternion: the joint angles [rad], the object's centre [m] and its orientation (w, x, y, z).
status: "converged", "not_converged" or "failed"; failure names why; balance_residual |N^T grad V|.
claims: the paper's claims at X_d; as_dict(): equilibrium.json; save(dir) writes it.
Pickled (and copied) with its data; a copy is an Equilibrium to linearise at as the original.)");
  equilibrium_class.def_property_readonly("q", [](const Equilibrium& e) { return float_array(e.report.equilibrium.X.q); },
                             "Joint angles q11, q20, q21 [rad].")
      .def_property_readonly("x", [](const Equilibrium& e) { return float_array(e.report.equilibrium.X.x); },
                             "Object centre of mass, frame [m].")
      .def_property_readonly(
          "quaternion", [](const Equilibrium& e) { return float_array(e.report.equilibrium.X.quat); },
          "Object orientation (w, x, y, z), body to frame.")
      .def_property_readonly(
          "status",
          [](const Equilibrium& e) { return std::string(analysis::equilibrium_status_name(e.report.equilibrium.status)); },
          "converged, not_converged or failed.")
      .def_property_readonly(
          "converged", [](const Equilibrium& e) { return e.report.equilibrium.converged; }, "Whether X_d converged.")
      .def_property_readonly(
          "failure",
          [](const Equilibrium& e) {
            return std::string(analysis::equilibrium_failure_name(e.report.equilibrium.failure));
          },
          "Why it failed (none when it did not).")
      .def_property_readonly(
          "message", [](const Equilibrium& e) { return e.report.equilibrium.message; }, "The search's last word.")
      .def_property_readonly(
          "balance_residual", [](const Equilibrium& e) { return e.report.equilibrium.balance_residual; },
          "|N(X)^T grad V(X)| at X_d.")
      .def_property_readonly(
          "claims", [](const Equilibrium& e) { return file_json(e.report.json, "paper_claims"); },
          "The paper's claims at X_d (equilibrium.json's paper_claims).")
      .def("as_dict", [](const Equilibrium& e) { return file_json(e.report.json); }, "equilibrium.json, as a dict.")
      .def(
          "save",
          [](Equilibrium& e, const fs::path& dir) {
            interruptible([&] { app::write_equilibrium(e.report, dir); });
            return dir.string();
          },
          py::arg("dir"), "Writes DIR/equilibrium.json (as `softpinch equilibrium --out DIR`). Returns DIR.")
      .def("__repr__", [](const Equilibrium& e) {
        return "<softpinch.Equilibrium " + e.scenario.name + ": " +
               std::string(analysis::equilibrium_status_name(e.report.equilibrium.status)) + ", balance residual " +
               number_text(e.report.equilibrium.balance_residual) + ">";
      });
  add_pickling(equilibrium_class, &equilibrium_state, &equilibrium_from_state);
  m.def("equilibrium", &equilibrium, py::arg("scenario") = "paper", py::arg("set") = py::none(),
        py::arg("solver") = "ipopt",
        R"(X_d by the minimising movement from the scenario's pose, polished (`softpinch equilibrium`).

solver: "ipopt" or "nlopt". A search that does not converge returns with its status; it does
not raise. Raises InputError for bad input and KeyboardInterrupt on Ctrl-C.)");
}

void bind_stability(py::module_& m) {
  py::class_<Stability> stability_class(m, "Stability", R"(The linearised closed loop at an equilibrium (softpinch.stability).

eigenvalues (complex, by descending real part), eigenvectors (columns), verdict,
spectral_abscissa, spin_mode (dict); hopf("c_phi") locates the Hopf point c_phi*;
sweep(name, values) linearises with one setting changed; as_dict(): stability.json.
Pickled (and copied) with its data; hopf() and sweep() work on a copy as on the original.)");
  stability_class.def_property_readonly(
          "equilibrium_status",
          [](const Stability& s) { return std::string(analysis::equilibrium_status_name(s.result.equilibrium.status)); },
          "The equilibrium's status; without convergence there is no linearisation.")
      .def_property_readonly(
          "jacobian",
          [](const Stability& s) {
            const auto& J = s.report().jacobian;
            py::array_t<double> a({J.rows(), J.cols()});
            auto w = a.mutable_unchecked<2>();
            for (int i = 0; i < J.rows(); ++i)
              for (int j = 0; j < J.cols(); ++j) w(i, j) = J(i, j);
            return a;
          },
          "The 14 x 14 Jacobian of the closed loop's reduced state at the equilibrium (MODEL.md §13).")
      .def_property_readonly("eigenvalues", &eigenvalues, "The 14 eigenvalues, by descending real part.")
      .def_property_readonly("eigenvectors", &eigenvectors, "The eigenvectors, as columns in the eigenvalues' order.")
      .def_property_readonly(
          "verdict", [](const Stability& s) { return std::string(analysis::verdict_name(s.report().verdict)); },
          "stable_on_family, marginal or unstable.")
      .def_property_readonly(
          "spectral_abscissa", [](const Stability& s) { return s.report().spectral_abscissa; },
          "The largest real part of the non-zero eigenvalues [1/s].")
      .def_property_readonly(
          "spin_mode", [](const Stability& s) { return file_json(s.result.json, "spin_mode"); },
          "The spin mode: eigenvalue, frequency_hz, damping_ratio, ...")
      .def_property_readonly(
          "equilibrium", [](const Stability& s) { return file_json(s.result.json, "equilibrium"); },
          "The equilibrium linearised at (stability.json's block).")
      .def("hopf", &hopf, py::arg("parameter") = "c_phi",
           "The Hopf point of the spin mode in PARAMETER (c_phi): a dict as stability.json's hopf.")
      .def("sweep", &sweep, py::arg("name"), py::arg("values"),
           R"(The linearisation with setting NAME at each of VALUES (a setting that leaves X_d where it
is, e.g. c_phi): a dict of arrays, stability_sweep.csv's columns.)")
      .def("as_dict", [](const Stability& s) { return file_json(s.result.json); }, "stability.json, as a dict.")
      .def("__repr__", [](const Stability& s) {
        if (!s.result.report) return "<softpinch.Stability " + s.scenario.name + ": no converged equilibrium>";
        const analysis::StabilityReport& r = *s.result.report;
        return "<softpinch.Stability " + s.scenario.name + ": " + std::string(analysis::verdict_name(r.verdict)) +
               ", spectral abscissa " + number_text(r.spectral_abscissa) + " /s, spin " +
               number_text(r.spin.frequency_hz) + " Hz>";
      });
  add_pickling(stability_class, &stability_state, &stability_from_state);
  m.def("stability", &stability, py::arg("at") = "paper", py::arg("set") = py::none(),
        R"(Linearises the closed loop at an equilibrium (`softpinch stability`).

at: a scenario's name or .toml path (its X_d is found), an Equilibrium, or a stored
equilibrium's .json (equilibrium.json or a simulation's summary.json, polished; as --at).)");
}

void bind_continuation(py::module_& m) {
  py::class_<Branch> branch_class(m, "Branch", R"(An equilibrium branch along one setting (softpinch.continuation).

status, message, end; points: branch.csv's columns as arrays; special_points: folds and Hopf
points as dicts (special_points.csv's rows); save(dir): the files of `softpinch continuation`.
Pickled (and copied) with its data: points, special points, status; save() on an unpickled
Branch runs the continuation again (the same numbers) to write every file.)");
  branch_class.def_property_readonly(
          "status", [](const Branch& b) { return std::string(app::continuation_status_name(b.result.status)); },
          "done, or why the branch did not run.")
      .def_property_readonly("message", [](const Branch& b) { return b.result.message; }, "Why, when not done.")
      .def_property_readonly(
          "end", [](const Branch& b) { return std::string(analysis::branch_end_name(b.result.branch.end)); },
          "How the branch ended (reached_end, max_steps, ...).")
      .def_property_readonly(
          "points",
          [](const Branch& b) { return csv_columns(points_csv(b), kBranchIntegers); },
          "branch.csv's columns, as arrays.")
      .def(
          "to_pandas",
          [](const Branch& b) {
            return data_frame(csv_columns(points_csv(b), kBranchIntegers));
          },
          "branch.csv as a pandas DataFrame, one row per branch point (pandas must be installed).")
      .def_property_readonly(
          "special_points",
          [](const Branch& b) { return csv_rows(special_csv(b), kBranchIntegers); },
          "The folds and Hopf points, as dicts (special_points.csv's rows).")
      .def("save", &save_branch, py::arg("dir"), py::arg("plot") = true, py::arg("hopf_curve") = false,
           "Writes the branch's files into DIR (with hopf_curve, the curve c_phi*(setting) too). Returns DIR.")
      .def("__repr__", [](const Branch& b) {
        return "<softpinch.Branch " + b.request.parameter.name + ": " +
               std::string(app::continuation_status_name(b.result.status)) + ", " +
               std::to_string(point_count(b)) + " points, " + std::to_string(special_count(b)) + " special, ended " +
               std::string(analysis::branch_end_name(b.result.branch.end)) + ">";
      });
  add_pickling(branch_class, &branch_state, &branch_from_state);
  m.def("continuation", &continuation, py::arg("scenario") = "paper", py::arg("param") = "k", py::arg("start"),
        py::arg("stop"), py::arg("set") = py::none(), py::arg("phase") = "rolling", py::arg("phase_at") = "midpoint",
        py::arg("ds") = py::none(), py::arg("ds_max") = py::none(), py::arg("max_steps") = py::none(),
        py::arg("solver") = "ipopt", py::arg("path_tol") = py::none(),
        R"(Follows X_d along setting PARAM from START to STOP (`softpinch continuation`), with the
linearisation at every point, folds and Hopf points. path_tol: the largest error of the
branch's own path (as --path-tol; None: its default); each special point carries PARAM_error.
A branch that does not reach its end returns with its status; it does not raise.)");
}

}  // namespace

void bind_analysis(py::module_& m) {
  bind_equilibrium(m);
  bind_stability(m);
  bind_continuation(m);
}

}  // namespace softpinch::python
