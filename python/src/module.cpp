// The Python module softpinch._core; softpinch/__init__.py re-exports it.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>

#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "interruptible.hpp"
#include "softpinch/app/view.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/scenario.hpp"
#include "softpinch/parameters.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/stop_request.hpp"
#include "softpinch/studies/study_design.hpp"

namespace {

PyObject* g_input_error = nullptr;

// The command's one-line messages name its flags (--max-steps); from Python they name the
// keyword that does the same (max_steps). Only flags that are keywords of the module's
// functions are renamed, and not inside a command quoted in backquotes; the others (e.g.
// --plot-only) are the command's alone.
std::string with_python_keywords(std::string m) {
  static constexpr const char* kKeywords[] = {
      "t_end",  "dt_out", "max_steps", "max_rows", "max_samples", "threads", "out",      "fresh",     "set",
      "method", "at",     "param",     "ds_max",   "ds",          "phase",   "window",   "tolerance", "envelope",
      "from_simulation", "amplitude"};
  for (const char* keyword : kKeywords) {
    std::string flag = std::string("--") + keyword;
    for (char& c : flag) c = c == '_' ? '-' : c;
    for (std::size_t at = m.find(flag); at != std::string::npos; at = m.find(flag, at)) {
      const std::size_t end = at + flag.size();
      const bool whole = end == m.size() || !(std::isalnum(static_cast<unsigned char>(m[end])) || m[end] == '-');
      // A command quoted in backquotes (`softpinch simulate --out DIR`) keeps its flags.
      const bool quoted = std::count(m.begin(), m.begin() + static_cast<std::ptrdiff_t>(at), '`') % 2 == 1;
      if (!whole || quoted) {
        at = end;
        continue;
      }
      m.replace(at, flag.size(), keyword);
      at += std::string_view(keyword).size();
    }
  }
  return m;
}

// One line, as the command's: a newline inside a value the message shows is written \n.
void set_input_error(const char* message) {
  std::string line = with_python_keywords(message);
  for (std::size_t at = line.find('\n'); at != std::string::npos; at = line.find('\n', at + 2)) line.replace(at, 1, "\\n");
  PyErr_SetString(g_input_error, line.c_str());
}

// OSError(errno, message, filename) becomes the subclass of that errno (FileNotFoundError,
// PermissionError, ...), so `except FileNotFoundError` and e.errno, e.filename work.
void set_os_error(const char* message, int error_number, const std::filesystem::path& path) {
  namespace py = pybind11;
  if (error_number == 0) {
    PyErr_SetString(PyExc_OSError, message);
    return;
  }
  const py::object filename = path.empty() ? py::none() : py::object(py::str(path.string()));
  const py::object e = py::handle(PyExc_OSError)(error_number, message, filename);
  PyErr_SetObject(reinterpret_cast<PyObject*>(Py_TYPE(e.ptr())), e.ptr());
}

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
      set_os_error(e.what(), e.error_number(), e.path());
    } catch (const std::filesystem::filesystem_error& e) {
      const bool system = e.code().category() == std::generic_category() || e.code().category() == std::system_category();
      set_os_error(e.what(), system ? e.code().value() : 0, e.path1());
    } catch (const io::ScenarioError& e) {
      set_input_error(e.what());
    } catch (const studies::StudyError& e) {
      set_input_error(e.what());
    } catch (const InvalidValue& e) {
      set_input_error(e.what());
    } catch (const PoseError& e) {
      set_input_error(e.what());
    } catch (const app::ViewError& e) {
      set_input_error(e.what());
    }
  });

  m.def("stop", &python::stop_running_calls,
        R"(Asks every softpinch call running now, in any thread, to stop: each raises KeyboardInterrupt
within a second (an interrupted study keeps its finished samples). Returns False, asking
nothing, when no call runs. Ctrl-C does the same only while the main thread is in a call.)");
  python::bind_run(m);
  python::bind_analysis(m);
  python::bind_study(m);
  python::bind_track(m);
  python::bind_orbit(m);
}
