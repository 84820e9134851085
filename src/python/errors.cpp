// auger's typed errors as Python exceptions: auger.Error (a RuntimeError) and its subclasses InputError (also a
// ValueError, with the attributes where, what and fix), ModelError, NumericalError and IoError. The message is the
// C++ what() text unchanged.
#include <exception>

#include "auger/core/error.hpp"
#include "bindings.hpp"

namespace auger::python {

namespace {

/// The exception classes live as long as the interpreter (one reference is kept here on purpose).
struct ErrorTypes {
  PyObject* error = nullptr;
  PyObject* input = nullptr;
  PyObject* model = nullptr;
  PyObject* numerical = nullptr;
  PyObject* io = nullptr;
};
ErrorTypes types;

PyObject* new_type(py::module_& m, const char* name, const char* doc, const py::tuple& bases) {
  const std::string qualified = std::string("auger.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (type == nullptr) throw py::error_already_set();
  m.add_object(name, py::handle(type));
  return type;
}

void raise(PyObject* type, const std::string& message, const InputError* input) {
  try {
    py::object exception = py::reinterpret_borrow<py::object>(type)(message);
    if (input != nullptr) {
      exception.attr("where") = input->where();
      exception.attr("what") = input->what_wrong();
      exception.attr("fix") = input->fix();
    }
    PyErr_SetObject(type, exception.ptr());
  } catch (py::error_already_set& e) {
    e.restore();
  }
}

void translate(std::exception_ptr pending) {  // NOLINT(performance-unnecessary-value-param): pybind11 signature
  try {
    if (pending) std::rethrow_exception(pending);
  } catch (const InputError& e) {
    raise(types.input, e.what(), &e);
  } catch (const ModelError& e) {
    raise(types.model, e.what(), nullptr);
  } catch (const NumericalError& e) {
    raise(types.numerical, e.what(), nullptr);
  } catch (const IoError& e) {
    raise(types.io, e.what(), nullptr);
  } catch (const Error& e) {
    raise(types.error, e.what(), nullptr);
  }
}

}  // namespace

void bind_errors(py::module_& m) {
  const py::handle runtime_error(PyExc_RuntimeError), value_error(PyExc_ValueError);
  types.error = new_type(m, "Error", "Base of every error auger raises on purpose.", py::make_tuple(runtime_error));
  const py::handle error(types.error);
  types.input = new_type(m, "InputError",
                         "Bad input: a file, key, value or argument that cannot be used as given. Attributes: where "
                         "(file and position or argument), what (what is wrong), fix (what to do).",
                         py::make_tuple(error, value_error));
  types.model =
      new_type(m, "ModelError", "A model or design that cannot be evaluated (aliased terms, singular design).",
               py::make_tuple(error));
  types.numerical =
      new_type(m, "NumericalError", "A numerical failure: NaN, divergence, a solver that did not converge.",
               py::make_tuple(error));
  types.io = new_type(m, "IoError", "A file that cannot be read or written.", py::make_tuple(error));
  py::register_exception_translator(&translate);
}

}  // namespace auger::python
