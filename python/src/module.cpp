// The Python module softpinch._core; softpinch/__init__.py re-exports it.
#include <filesystem>

#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "softpinch/app/view.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/scenario.hpp"
#include "softpinch/parameters.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/stop_request.hpp"
#include "softpinch/studies/study_design.hpp"

namespace {

PyObject* g_input_error = nullptr;

}  // namespace

PYBIND11_MODULE(_core, m) {
  namespace py = pybind11;
  using namespace softpinch;
  m.doc() = "softpinch's compiled core: the functions and classes that softpinch re-exports.";
  m.attr("__version__") = SOFTPINCH_VERSION;

  g_input_error = PyErr_NewExceptionWithDoc(
      "softpinch.InputError",
      "Bad input: a scenario, study, setting or value that is not allowed. The message is the command "
      "line's one line: it names the setting, the value and what is allowed.",
      PyExc_ValueError, nullptr);
  m.add_object("InputError", py::handle(g_input_error));
  // Most specific first: each C++ error as the Python exception a user catches.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Interrupted&) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
    } catch (const io::OutputError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const std::filesystem::filesystem_error& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const io::ScenarioError& e) {
      PyErr_SetString(g_input_error, e.what());
    } catch (const studies::StudyError& e) {
      PyErr_SetString(g_input_error, e.what());
    } catch (const InvalidValue& e) {
      PyErr_SetString(g_input_error, e.what());
    } catch (const PoseError& e) {
      PyErr_SetString(g_input_error, e.what());
    } catch (const app::ViewError& e) {
      PyErr_SetString(g_input_error, e.what());
    }
  });

  python::bind_run(m);
  python::bind_analysis(m);
  python::bind_study(m);
  python::bind_track(m);
}
