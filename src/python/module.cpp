// PYBIND11_MODULE of `auger._auger`: the areas' bindings and the JSON conversion they share.
#include "bindings.hpp"

namespace auger::python {

py::object to_python(const io::Json& json) {
  // Through the text form: nlohmann writes doubles with round-trip precision, so the numbers are the CLI's bit for bit.
  return py::module_::import("json").attr("loads")(json.dump());
}

}  // namespace auger::python

PYBIND11_MODULE(_auger, m) {
  m.doc() =
      "auger's C++ libraries (reduced model, DOE/RSM, discrepancy analysis, DEM run records); use the `auger` "
      "package, which wraps this module for pandas DataFrames and NumPy arrays.";
  auger::python::bind_errors(m);
  auger::python::bind_reduced(m);
  auger::python::bind_doe_rsm(m);
  auger::python::bind_discrepancy(m);
  auger::python::bind_dem_records(m);
}
