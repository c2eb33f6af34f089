// The extension module `form._form`; the package `form` (python/form/__init__.py) re-exports it.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "form/error.hpp"

PYBIND11_MODULE(_form, m) {
  m.doc() = "FORM LiDAR odometry (Fixed-Lag Odometry with Reparative Mapping): C++ core bindings";
  m.attr("__version__") = FORM_VERSION;
  // form::Error -> form.Error (a RuntimeError), same message.
  pybind11::register_exception<form::Error>(m, "Error", PyExc_RuntimeError);
  form::py::bind_config(m);
  form::py::bind_scan(m);
  form::py::bind_estimator(m);
  form::py::bind_io(m);
  form::py::bind_eval(m);
  form::py::bind_sim(m);
}
