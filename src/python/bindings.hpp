#pragma once
// The `auger._auger` extension module (pybind11): one bind_* function per area, each in its own file. Bindings only
// convert between Python and the C++ libraries; the pure-Python package (src/python/auger/) turns DataFrames and
// arrays into the plain lists and arrays these functions take.
#include <pybind11/pybind11.h>

#include <string>
#include <utility>
#include <vector>

#include "auger/io/json.hpp"

namespace auger::python {

namespace py = pybind11;

/// A named numeric column as the Python side passes it: (name, values).
using Column = std::pair<std::string, std::vector<double>>;

void bind_errors(py::module_& m);
void bind_reduced(py::module_& m);
void bind_doe_rsm(py::module_& m);
void bind_discrepancy(py::module_& m);
void bind_dem_records(py::module_& m);

/// The Python object that json.loads gives for this JSON (dicts keep the key order; null is None).
py::object to_python(const io::Json& json);

}  // namespace auger::python
