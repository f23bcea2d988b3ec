// The pickled state of the module's result objects: their data as bytes, written and read
// field by field (numbers and enums bit for bit, text, arrays, JSON as CBOR), behind a tag
// that names the class and the module's version, so that a state of another class or version
// is refused with a message instead of being misread.
#pragma once

#include <array>
#include <complex>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <pybind11/pybind11.h>

#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/analysis/stability.hpp"
#include "softpinch/io/scenario.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/simulator.hpp"

namespace softpinch::python {

namespace py = pybind11;

template <class T>
concept Eigen_fixed = std::is_base_of_v<Eigen::EigenBase<T>, T> && T::SizeAtCompileTime > 0;
template <class T>
concept Plain = std::is_trivially_copyable_v<T> && !std::is_base_of_v<Eigen::EigenBase<T>, T>;

class StateWriter;
class StateReader;

// The fields of the structs a state holds, one list for writing and reading (A is a
// StateWriter with const members or a StateReader).
template <class A, class T>
void fields(A& a, T& c) requires std::is_same_v<std::remove_const_t<T>, Configuration<double>> {
  a(c.q, c.x, c.quat);
}
template <class A, class T>
void fields(A& a, T& p) requires std::is_same_v<std::remove_const_t<T>, Pose> {
  a(p.X, p.iterations, p.residual);
}
template <class A, class T>
void fields(A& a, T& r) requires std::is_same_v<std::remove_const_t<T>, SimulationResult> {
  a(r.status, r.failed_check, r.failure_message, r.t_end, r.steps, r.rejected_steps, r.rhs_evaluations,
    r.wall_seconds, r.energy_initial, r.energy_final, r.dissipated, r.energy_identity_error,
    r.max_energy_identity_error, r.max_energy_increase, r.max_constraint_residual, r.max_rim_angle_deg,
    r.energy_tolerance, r.constraint_tolerance, r.stiff_steps, r.ros34pw2_steps, r.method_switches, r.recorded_switches,
    r.final_state);
}
template <class A, class T>
void fields(A& a, T& e) requires std::is_same_v<std::remove_const_t<T>, analysis::Equilibrium> {
  a(e.status, e.failure, e.X, e.lambda, e.balance_residual, e.iterations, e.polish_iterations, e.solver,
    e.wall_seconds, e.converged, e.message, e.subproblem_iterations, e.newton_steps, e.solver_steps, e.flow_time,
    e.max_step_gradient, e.extrapolation_correction, e.trace);
}
template <class A, class T>
void fields(A& a, T& r) requires std::is_same_v<std::remove_const_t<T>, analysis::StabilityReport> {
  a(r.jacobian, r.eigenvalues, r.eigenvectors, r.zero_count, r.zero_tolerance, r.verdict, r.spectral_abscissa,
    r.spin.eigenvalue, r.spin.partner, r.spin.frequency_hz, r.spin.natural_frequency_hz, r.spin.damping_ratio,
    r.spin.spin_share, r.spin.index, r.rest_residual, r.jacobian_fd_error);
}

class StateWriter {
 public:
  // TAG names the class ("Run", ...).
  explicit StateWriter(std::string_view tag);

  template <class... T>
  StateWriter& operator()(const T&... values) {
    (put(values), ...);
    return *this;
  }
  py::bytes bytes() const { return py::bytes(out_); }

 private:
  void raw(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  template <Plain T>
  void put(const T& v) {
    raw(&v, sizeof v);
  }
  template <Eigen_fixed T>
  void put(const T& m) {
    raw(m.data(), sizeof(typename T::Scalar) * static_cast<std::size_t>(T::SizeAtCompileTime));
  }
  void put(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    raw(s.data(), s.size());
  }
  void put(const std::filesystem::path& p) { put(p.string()); }
  void put(const nlohmann::json& j);
  void put(const io::Scenario& s);
  template <class T>
  void put(const std::vector<T>& v) {
    put(static_cast<std::uint64_t>(v.size()));
    for (const T& x : v) put(x);
  }
  template <class T>
  void put(const std::optional<T>& v) {
    put(v.has_value());
    if (v) put(*v);
  }
  template <class... T>
  void put(const std::variant<T...>& v) {
    put(static_cast<std::uint64_t>(v.index()));
    std::visit([this](const auto& x) { put(x); }, v);
  }
  template <class T>
  void put(const T& v) requires(!Plain<T> && !Eigen_fixed<T>) {
    fields(*this, v);
  }

  std::string out_;
};

class StateReader {
 public:
  // STATE must carry TAG and this module's version; else InputError says what it holds.
  StateReader(const py::bytes& state, std::string_view tag);

  template <class... T>
  StateReader& operator()(T&... values) {
    (take(values), ...);
    return *this;
  }
  // Raises unless every byte was read.
  void finish() const;

 private:
  void raw(void* p, std::size_t n);
  template <Plain T>
  void take(T& v) {
    raw(&v, sizeof v);
  }
  template <Eigen_fixed T>
  void take(T& m) {
    raw(m.data(), sizeof(typename T::Scalar) * static_cast<std::size_t>(T::SizeAtCompileTime));
  }
  void take(std::string& s);
  void take(std::filesystem::path& p) {
    std::string s;
    take(s);
    p = s;
  }
  void take(nlohmann::json& j);
  void take(io::Scenario& s);
  std::size_t count();
  template <class T>
  void take(std::vector<T>& v) {
    v.resize(count());
    for (T& x : v) take(x);
  }
  template <class T>
  void take(std::optional<T>& v) {
    bool has = false;
    take(has);
    v.reset();
    if (has) take(v.emplace());
  }
  template <std::size_t K = 0, class... T>
  void take_alternative(std::variant<T...>& v, std::size_t index) {
    if constexpr (K < sizeof...(T)) {
      if (index != K) return take_alternative<K + 1>(v, index);
      take(v.template emplace<K>());
    } else {
      corrupt();
    }
  }
  template <class... T>
  void take(std::variant<T...>& v) {
    std::uint64_t index = 0;
    take(index);
    take_alternative(v, static_cast<std::size_t>(index));
  }
  template <class T>
  void take(T& v) requires(!Plain<T> && !Eigen_fixed<T>) {
    fields(*this, v);
  }
  [[noreturn]] void corrupt() const;

  std::string in_;
  std::size_t at_ = 0;
  std::string tag_;
};

// Pickling for class C: __getstate__ GET(const T&) -> bytes and __setstate__ SET(bytes) -> T;
// copy.copy and copy.deepcopy as COPY(const T&) -> T, the C++ object copied (no pickle between).
template <class T, class Get, class Set, class Copy>
void add_pickling(py::class_<T>& c, Get get, Set set, Copy copy) {
  c.def(py::pickle(get, set));
  c.def("__copy__", copy);
  c.def("__deepcopy__", [copy](const T& x, const py::object&) { return copy(x); }, py::arg("memo"));
}
template <class T, class Get, class Set>
void add_pickling(py::class_<T>& c, Get get, Set set) {
  add_pickling(c, get, set, [](const T& x) { return T(x); });
}

}  // namespace softpinch::python
