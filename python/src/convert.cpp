#include "convert.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "softpinch/io/csv.hpp"
#include "softpinch/io/json_output.hpp"
#include "softpinch/io/number_format.hpp"
#include "softpinch/io/scenario.hpp"
#include "softpinch/studies/study_run.hpp"

namespace softpinch::python {

py::object to_python(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get_ref<const std::string&>());
    case nlohmann::json::value_t::array: {
      py::list out;
      for (const auto& v : j) out.append(to_python(v));
      return out;
    }
    case nlohmann::json::value_t::object: {
      py::dict out;
      for (const auto& [k, v] : j.items()) out[py::str(k)] = to_python(v);
      return out;
    }
    default: return py::none();
  }
}

py::object file_json(nlohmann::json j, const char* key) {
  io::flag_as_written(j);
  return to_python(key ? j.at(key) : j);
}

py::array_t<double> float_array(const double* data, std::size_t n) {
  py::array_t<double> a(static_cast<py::ssize_t>(n));
  std::copy_n(data, n, a.mutable_data());
  return a;
}

py::array object_array(std::size_t n) {
  return py::array(py::dtype("O"), std::vector<py::ssize_t>{static_cast<py::ssize_t>(n)});
}

void set_text(py::array& a, std::size_t k, const std::string& text) {
  auto** items = static_cast<PyObject**>(a.mutable_data());
  PyObject* old = items[k];
  items[k] = py::str(text).release().ptr();
  Py_XDECREF(old);
}

py::dict column_arrays(const std::vector<std::string>& names, const std::vector<double>& rows) {
  const std::size_t nc = names.size(), nr = nc ? rows.size() / nc : 0;
  py::dict out;
  for (std::size_t c = 0; c < nc; ++c) {
    py::array_t<double> a(static_cast<py::ssize_t>(nr));
    double* d = a.mutable_data();
    for (std::size_t r = 0; r < nr; ++r) d[r] = rows[r * nc + c];
    out[py::str(names[c])] = a;
  }
  return out;
}

namespace {

using io::CsvTable;

bool read_double(const std::string& s, double& v) {
  if (s.empty()) {
    v = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);  // also nan, inf, -inf as the writers spell them
  return end == s.c_str() + s.size();
}

bool read_integer(const std::string& s, std::int64_t& v) {
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}

py::object column(const CsvTable& t, std::size_t c, bool integer) {
  const std::size_t n = t.rows.size();
  if (integer) {
    py::array_t<std::int64_t> a(static_cast<py::ssize_t>(n));
    bool ok = true;
    for (std::size_t r = 0; r < n && ok; ++r) ok = read_integer(t.rows[r][c], a.mutable_data()[r]);
    if (ok) return a;
  }
  py::array_t<double> a(static_cast<py::ssize_t>(n));
  bool ok = true;
  for (std::size_t r = 0; r < n && ok; ++r) ok = read_double(t.rows[r][c], a.mutable_data()[r]);
  if (ok) return a;
  py::array s = object_array(n);
  for (std::size_t r = 0; r < n; ++r) set_text(s, r, t.rows[r][c]);
  return s;
}

}  // namespace

py::dict csv_columns(std::string_view text, const std::set<std::string>& integer) {
  const CsvTable t = io::parse_csv(text);
  py::dict out;
  for (std::size_t c = 0; c < t.names.size(); ++c) out[py::str(t.names[c])] = column(t, c, integer.count(t.names[c]) > 0);
  return out;
}

py::list csv_rows(std::string_view text, const std::set<std::string>& integer) {
  const py::dict columns = csv_columns(text, integer);
  py::list rows;
  const std::size_t n = io::parse_csv(text).rows.size();
  for (std::size_t r = 0; r < n; ++r) {
    py::dict row;
    for (const auto& [name, values] : columns) {
      // A number column's element is a numpy scalar (.item() gives the Python number); a text
      // column's is already a str.
      py::object v = values.cast<py::array>().attr("__getitem__")(r);
      row[name] = py::hasattr(v, "item") ? v.attr("item")() : v;
    }
    rows.append(row);
  }
  return rows;
}

std::string number_text(double v) { return io::format_number(v); }

std::vector<std::string> set_assignments(const py::object& set) {
  std::vector<std::string> out;
  if (set.is_none()) return out;
  if (py::isinstance<py::dict>(set)) {
    for (const auto& [key, item] : set.cast<py::dict>()) {
      const std::string name = py::str(key);
      const py::object value = py::reinterpret_borrow<py::object>(item);
      // Python's and numpy's scalars alike (np.int64, np.float32, np.bool_): by the number
      // ABCs, and a numpy bool by its dtype's kind.
      const py::module_ numbers = py::module_::import("numbers");
      const bool numpy_bool = py::hasattr(value, "dtype") && py::hasattr(value, "item") &&
                              py::str(value.attr("dtype").attr("kind")).cast<std::string>() == "b";
      std::string text;
      if (py::isinstance<py::bool_>(value) || numpy_bool) text = py::bool_(value).cast<bool>() ? "true" : "false";
      else if (py::isinstance(value, numbers.attr("Integral"))) text = py::str(py::int_(value));
      else if (py::isinstance(value, numbers.attr("Real"))) text = number_text(py::float_(value).cast<double>());
      else if (py::isinstance<py::str>(value)) text = value.cast<std::string>();
      else
        throw io::ScenarioError("set[" + name + "] = " + std::string(py::str(py::repr(value))) +
                                ": allowed is a number, a bool or a str");
      out.push_back(name + "=" + text);
    }
    return out;
  }
  if (py::isinstance<py::str>(set) || !py::isinstance<py::iterable>(set))
    throw io::ScenarioError("set = " + std::string(py::str(py::repr(set))) +
                            ": allowed is a dict {NAME: VALUE} or a list of \"NAME=VALUE\" strings");
  for (const auto& item : set) {
    if (!py::isinstance<py::str>(item))
      throw io::ScenarioError("set: the item " + std::string(py::str(py::repr(item))) +
                              " is not a \"NAME=VALUE\" string (allowed is a dict or a list of such strings)");
    out.push_back(item.cast<std::string>());
  }
  return out;
}

std::string name_or_path(const py::object& value, const char* arg) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::hasattr(value, "__fspath__")) return py::str(py::module_::import("os").attr("fspath")(value));
  throw io::ScenarioError(std::string(arg) + " = " + std::string(py::str(py::repr(value))) +
                          ": allowed is a name or a path (str or os.PathLike)");
}

py::object data_frame(const py::dict& columns) {
  return py::module_::import("pandas").attr("DataFrame")(columns, py::arg("copy") = true);
}

}  // namespace softpinch::python
