#pragma once
/// \file Conversions between the libraries' Eigen fields and NumPy arrays, JSON and Python
/// objects, and the callback plumbing shared by the bindings.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "geometry/stl.hpp"

namespace hmps::python {

namespace py = pybind11;

/// A 3×n field times `scale` as a new (n, 3) float64 array.
inline py::array_t<double> rows_of(const Eigen::Matrix3Xd& x, double scale = 1) {
  py::array_t<double> a({static_cast<py::ssize_t>(x.cols()), py::ssize_t(3)});
  auto r = a.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < x.cols(); ++i)
    for (int c = 0; c < 3; ++c) r(i, c) = x(c, i) * scale;
  return a;
}

/// An (n, 3) array (any float dtype, any strides) times `scale` as a 3×n field.
inline Eigen::Matrix3Xd field_of(const py::array_t<double, py::array::forcecast>& a,
                                 const char* name, double scale = 1) {
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw py::value_error(std::string(name) + " must have shape (n, 3)");
  const auto r = a.unchecked<2>();
  Eigen::Matrix3Xd x(3, a.shape(0));
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (int c = 0; c < 3; ++c) x(c, i) = r(i, c) * scale;
  return x;
}

/// A vector as a new 1-D array of T.
template <class T, class V>
py::array_t<T> vector_of(const V& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  auto r = a.template mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < static_cast<py::ssize_t>(v.size()); ++i) r(i) = static_cast<T>(v[i]);
  return a;
}

/// A JSON value as a Python object (through the json module: dicts, lists, floats, ints, str).
inline py::object to_python(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

/// A surface as {vertices (m, 3), faces (k, 3), ok, checks}: the Surface of python/hmps.
inline py::dict mesh_dict(const geometry::TriangleMesh& mesh, bool ok, py::object checks) {
  py::array_t<double> v({static_cast<py::ssize_t>(mesh.vertices.size()), py::ssize_t(3)});
  auto vr = v.mutable_unchecked<2>();
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int c = 0; c < 3; ++c) vr(i, c) = mesh.vertices[i][c];
  py::array_t<int> f({static_cast<py::ssize_t>(mesh.triangles.size()), py::ssize_t(3)});
  auto fr = f.mutable_unchecked<2>();
  for (size_t i = 0; i < mesh.triangles.size(); ++i)
    for (int c = 0; c < 3; ++c) fr(i, c) = mesh.triangles[i][c];
  return py::dict(py::arg("vertices") = v, py::arg("faces") = f, py::arg("ok") = ok,
                  py::arg("checks") = checks);
}

/// Runs Python callbacks from a solve that has released the GIL: each call takes the GIL,
/// looks for a pending Ctrl-C, and keeps the first exception (a callback's, KeyboardInterrupt)
/// to be raised once the solve has returned; after one, every later call asks to stop.
class Callbacks {
 public:
  /// Calls f() under the GIL; false when the run should stop (f asked to, or raised).
  template <class F>
  bool call(F&& f) {
    py::gil_scoped_acquire gil;
    if (error_) return false;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      return f();
    } catch (...) {
      error_ = std::current_exception();
      return false;
    }
  }
  /// Raises the kept exception, if any (call with the GIL held).
  void rethrow() {
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  }
  bool failed() const { return static_cast<bool>(error_); }

 private:
  std::exception_ptr error_;
};

/// Sets the OpenMP thread count for one call (0 or less: leave it) and restores it after.
class ThreadScope {
 public:
  explicit ThreadScope(int threads);
  ~ThreadScope();
  ThreadScope(const ThreadScope&) = delete;
  ThreadScope& operator=(const ThreadScope&) = delete;

 private:
  int previous_ = 0;
};

void bind_inputs(py::module_& m);
void bind_runs(py::module_& m);

}  // namespace hmps::python
