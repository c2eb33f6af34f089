#pragma once
// One function per concept, each adding its classes and functions to the module.
#include <pybind11/pybind11.h>

namespace form::py {
void bind_config(pybind11::module_& m);
void bind_scan(pybind11::module_& m);
void bind_estimator(pybind11::module_& m);
void bind_io(pybind11::module_& m);
void bind_eval(pybind11::module_& m);
void bind_sim(pybind11::module_& m);
}  // namespace form::py
