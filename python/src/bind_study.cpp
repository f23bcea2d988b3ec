// softpinch.study (Study): a parameter study run into a folder, resumably, as `softpinch
// study` runs it; its rows as arrays, its statistics, and the replay of one sample.
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "interruptible.hpp"
#include "state.hpp"
#include "softpinch/app/study.hpp"
#include "softpinch/app/study_replay.hpp"
#include "softpinch/io/interrupt.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/stop_request.hpp"

namespace softpinch::python {

namespace {

namespace fs = std::filesystem;

struct Study {
  studies::StudyDesign design;
  fs::path study_file;            // the design's file, absolute, and
  std::vector<std::string> sets;  // the settings on top: what a pickle loads the design from
  fs::path dir;
  studies::StudyRunSummary run;
  app::StudyMaps maps;
};

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw io::OutputError("cannot read " + file.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Study study(const py::object& study_arg, const py::object& set, std::optional<int> threads, std::optional<fs::path> out,
            bool fresh, bool plot, const py::object& progress, std::optional<double> max_samples,
            std::optional<double> max_steps) {
  app::StudyRequest req;
  req.study = name_or_path(study_arg, "study");
  req.sets = set_assignments(set);
  if (threads) req.threads = std::to_string(*threads);  // checked by the app: 1 to 4096
  if (out) req.out = out->string();
  if (max_samples) req.max_samples = number_text(*max_samples);  // checked by the app, as --max-samples
  if (max_steps) req.max_steps = number_text(*max_steps);
  req.fresh = fresh;
  req.plot = plot;
  // progress: False, True (the command's line on stderr) or a callable(done, total, rate)
  // (softpinch/__init__.py makes a tqdm bar one). The callable runs on the computing thread,
  // with the GIL taken; what it raises stops the study (its finished samples are kept).
  std::exception_ptr raised;
  if (PyCallable_Check(progress.ptr())) {
    req.progress = [&progress, &raised](const studies::StudyProgress& p) {
      const py::gil_scoped_acquire gil;
      if (raised) return;
      try {
        progress(p.done, p.total, p.rate);
      } catch (py::error_already_set&) {
        raised = std::current_exception();
        request_stop(SIGINT);
      }
    };
  } else if (py::isinstance<py::bool_>(progress)) {
    req.quiet = !progress.cast<bool>();
  } else {
    throw io::ScenarioError("progress " + py::repr(progress).cast<std::string>() +
                            ": allowed is True, False or a callable(done, total, rate)");
  }
  req.warning = [](const std::string& w) { std::fprintf(stderr, "softpinch: warning: %s\n", w.c_str()); };
  Study st;
  interruptible([&] {
    app::StudyReport r = app::study(req);
    if (raised) std::rethrow_exception(raised);
    if (r.summary.outcome == studies::StudyOutcome::interrupted) throw Interrupted();  // the folder is resumable
    if (r.summary.outcome == studies::StudyOutcome::failed) throw std::runtime_error(r.summary.message);
    st.study_file = fs::absolute(r.design.source);
    st.sets = req.sets;
    st.design = std::move(r.design);
    st.dir = std::move(r.dir);
    st.run = std::move(r.summary);
    if (r.maps) st.maps = std::move(*r.maps);
  });
  return st;
}

// Its state: the design's file, settings and hash (the design is loaded again from them, and
// refused if the file now gives another), the folder (the rows stay there), the run's summary
// and the maps drawn.
py::bytes study_state(const Study& st) {
  StateWriter w("Study");
  const studies::StudyRunSummary& r = st.run;
  w(st.study_file, st.sets, studies::design_hash(st.design), st.dir, r.outcome, r.total, r.resumed, r.evaluated,
    r.threads, r.ranks, r.worker, r.abandoned, r.shard, r.wall_seconds, r.message, r.statistics, r.parallel,
    st.maps.written, st.maps.images, st.maps.message);
  return w.bytes();
}

Study study_from_state(const py::bytes& state) {
  Study st;
  StateReader in(state, "Study");
  studies::StudyRunSummary& r = st.run;
  std::string hash;
  in(st.study_file, st.sets, hash, st.dir, r.outcome, r.total, r.resumed, r.evaluated, r.threads, r.ranks, r.worker,
     r.abandoned, r.shard, r.wall_seconds, r.message, r.statistics, r.parallel, st.maps.written, st.maps.images,
     st.maps.message)
      .finish();
  st.design = studies::load_study(st.study_file.string(), st.sets);
  if (studies::design_hash(st.design) != hash)
    throw studies::StudyError("a pickled study of " + st.study_file.string() + ": the file now gives design " +
                              studies::design_hash(st.design) + ", the pickled study is of design " + hash +
                              " (the study file or its scenario changed)");
  return st;
}

py::dict samples(const Study& st) {
  return csv_columns(read_text(st.dir / "samples.csv"), {"sample"});
}

}  // namespace

void bind_study(py::module_& m) {
  py::class_<Study> study_class(m, "Study", R"(A parameter study run into a folder (softpinch.study).

dir: the folder; samples: samples.csv's columns (numbers as float64, text as object arrays);
to_pandas(): the same as a pandas DataFrame; summary: study.json; replay(i): sample i's Run.
Pickled (and copied) as its design and folder: the rows stay in the folder, read from there.)");
  study_class.def_property_readonly("dir", [](const Study& s) { return s.dir.string(); }, "The study's folder.")
      .def_property_readonly("name", [](const Study& s) { return s.design.name; }, "The study's name.")
      .def_property_readonly("samples", &samples, "samples.csv's columns, as arrays.")
      .def(
          "to_pandas", [](const Study& s) { return data_frame(samples(s)); },
          "samples.csv as a pandas DataFrame (pandas must be installed).")
      .def(
          "sensitivity",
          [](const Study& s) {
            if (!s.design.sensitivity.active())
              throw io::ScenarioError("study " + s.design.name + " has no [sensitivity] table: no indices to give");
            return data_frame(csv_columns(read_text(s.dir / "sensitivity.csv"), {"n_used"}));
          },
          R"(The sensitivity indices as a DataFrame, one row per output and input (sensitivity.csv):
Sobol' S1 and ST with their bootstrap intervals (S1_low, S1_high, ...), or Morris mu, mu_star
(with its interval) and sigma; n_used the rows each estimate used. Needs pandas.)")
      .def_property_readonly(
          "summary", [](const Study& s) { return to_python(nlohmann::json::parse(read_text(s.dir / "study.json"))); },
          "study.json, as a dict.")
      .def_property_readonly(
          "images", [](const Study& s) { return s.maps.images; }, "The pictures drawn (maps, basins).")
      .def(
          "replay",
          [](const Study& s, std::int64_t i) { return run_scenario(app::replay_scenario(s.design, i)); },
          py::arg("i"),
          "Sample I run again as a simulation of its scenario (as `softpinch study --sample I`): a Run.")
      .def("__repr__", [](const Study& s) {
        return "<softpinch.Study " + s.design.name + ": " + std::to_string(s.design.sample_count()) + " samples in " +
               s.dir.string() + ">";
      });
  add_pickling(study_class, &study_state, &study_from_state);
  m.def("study", &study, py::arg("study"), py::arg("set") = py::none(), py::arg("threads") = py::none(),
        py::arg("out") = py::none(), py::arg("fresh") = false, py::arg("plot") = true, py::arg("progress") = false,
        py::arg("max_samples") = py::none(), py::arg("max_steps") = py::none(),
        R"(Runs a study (`softpinch study`): a shipped name or a .toml path, into OUT (default out/STUDY).

As the command line: a folder of the same design is resumed, one of another design refused
(fresh=True starts over); Ctrl-C raises KeyboardInterrupt and keeps the finished samples.
threads: None for every core; results are the same for any number. plot: draw the maps.
progress: False; True, a tqdm bar where tqdm is installed (else the command's line on
stderr); "stderr", the command's line; or a callable(done, total, rate) called about every
0.5 s and at the end (samples, samples, samples/s).
max_samples, max_steps: the cost limits (as --max-samples, --max-steps), checked before any work.)");
}

}  // namespace softpinch::python
