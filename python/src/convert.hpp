// Between C++ results and Python values: JSON as dicts and lists, vectors and tables as
// numpy arrays (built here, never element by element in Python), and the `set` argument.
#pragma once

#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace softpinch::python {

namespace py = pybind11;

// The JSON value as Python: objects as dicts (in the JSON's order), arrays as lists.
py::object to_python(const nlohmann::json& j);

// An output file's JSON as Python, exactly as the file holds it: non-finite numbers as
// "nan"/"inf" and, for an object, the key "non_finite" listing them (io::flag_as_written);
// with KEY, only that block of it (as the file holds it: no "non_finite" of its own).
py::object file_json(nlohmann::json j, const char* key = nullptr);

// A copy of DATA[0 .. N) as a 1-D float64 array.
py::array_t<double> float_array(const double* data, std::size_t n);

template <int N>
py::array_t<double> float_array(const Eigen::Matrix<double, N, 1>& v) {
  return float_array(v.data(), static_cast<std::size_t>(v.size()));
}

// A 1-D object array of N items (None), and its item K set to the str TEXT.
py::array object_array(std::size_t n);
void set_text(py::array& a, std::size_t k, const std::string& text);

// Rows of NAMES.size() values one after another, as a dict NAME -> 1-D float64 array.
py::dict column_arrays(const std::vector<std::string>& names, const std::vector<double>& rows);

// A CSV text (header, then rows; quoted fields as samples.csv writes them) as a dict of its
// columns in order: INTEGER columns as int64, a column whose every field is a number (or
// empty: NaN) as float64, any other as an object array of str.
py::dict csv_columns(std::string_view text, const std::set<std::string>& integer = {});

// The same columns, row by row: a list of dicts.
py::list csv_rows(std::string_view text, const std::set<std::string>& integer = {});

// `set`: None, a dict {NAME: VALUE} (numbers written exactly, booleans as true/false) or a
// list of "NAME=VALUE" strings, as --set assignments in order. Throws io::ScenarioError.
std::vector<std::string> set_assignments(const py::object& set);

// pandas.DataFrame(COLUMNS) (a dict of equal-length arrays); raises ImportError without pandas.
py::object data_frame(const py::dict& columns);

// A scenario's or study's name, or a path to its file: a str or an os.PathLike; anything else
// raises InputError naming ARG.
std::string name_or_path(const py::object& value, const char* arg);

// A number as the command line would take it: the shortest text that reads back exactly.
std::string number_text(double v);

}  // namespace softpinch::python
