// The compiled part of the Python package hmps (python/hmps/__init__.py is the user's API):
// exceptions, thread scope, and the bindings of inputs.cpp and runs.cpp.
#include <omp.h>

#include "io/json.hpp"
#include "python/convert.hpp"

namespace hmps::python {

ThreadScope::ThreadScope(int threads) : previous_(omp_get_max_threads()) {
  if (threads > 0) omp_set_num_threads(threads);
}
ThreadScope::~ThreadScope() { omp_set_num_threads(previous_); }

}  // namespace hmps::python

PYBIND11_MODULE(_hmps, m) {
  namespace py = pybind11;
  using namespace hmps;
  m.doc() = "hmps: particle-based structural form finding (compiled part; use `import hmps`)";
  m.attr("__version__") = HMPS_VERSION;
  // bad input: hmps.InputError (a ValueError) with the JSON path in .path, as the CLI's exit 2
  static py::exception<io::InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const io::InputError& e) {
      const py::object type = py::reinterpret_borrow<py::object>(input_error);
      py::object instance = type(e.what());
      instance.attr("path") = e.path().empty() ? std::string("/") : e.path();
      PyErr_SetObject(input_error.ptr(), instance.ptr());
    }
  });
  python::bind_inputs(m);
  python::bind_runs(m);
}
