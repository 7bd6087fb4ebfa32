#pragma once
// Options structs in Python: a class whose fields are the C++ struct's, built with keyword
// arguments (`DampedLeastSquaresOptions(max_iterations=50)`), its defaults the C++ struct's own
// (written once, there), an unknown keyword refused with the list of fields.

#include <memory>
#include <string>

#include <pybind11/pybind11.h>

namespace hudor {
// Hidden, as pybind11's own namespace is: its types hold Python objects.
namespace python __attribute__((visibility("hidden"))) {

namespace py = pybind11;

namespace internal {

inline std::string field_names(const py::handle& type) {
  std::string names;
  for (const py::handle name : py::reinterpret_steal<py::list>(PyObject_Dir(type.ptr()))) {
    const std::string n = py::str(name);
    if (n.empty() || n[0] == '_') continue;
    if (!py::isinstance(py::getattr(type, name), py::module_::import("builtins").attr("property"))) continue;
    names += (names.empty() ? "" : ", ") + n;
  }
  return names;
}

}  // namespace internal

/// Sets the fields of a bound options object from keyword arguments; TypeError for a name that is
/// not a field, naming the class and its fields.
inline void set_fields(const py::object& self, const py::kwargs& kwargs) {
  const py::handle type = py::type::handle_of(self);
  const py::object property = py::module_::import("builtins").attr("property");
  for (const auto& item : kwargs) {
    const py::object attr = py::getattr(type, item.first, py::none());
    if (!py::isinstance(attr, property))
      throw py::type_error(std::string(py::str(type.attr("__name__"))) + ": no field '" + std::string(py::str(item.first)) +
                           "' (fields: " + internal::field_names(type) + ")");
    self.attr(item.first) = item.second;
  }
}

/// `options` (an instance of the bound T), or T's defaults for None.
template <class T>
T options_or_default(const py::handle& options) {
  return options.is_none() ? T{} : options.cast<T>();
}

/// options_or_default with the keyword arguments' fields set.
template <class T>
T options_from(const py::object& options, const py::kwargs& kwargs) {
  T value = options_or_default<T>(options);
  set_fields(py::cast(&value, py::return_value_policy::reference), kwargs);
  return value;
}

/// `Class(**fields)` from the C++ defaults, and a repr listing every field.
template <class T, class... Extra>
void def_options(py::class_<T, Extra...>& cls) {
  cls.def(py::init([](const py::kwargs& kwargs) {
            auto value = std::make_unique<T>();
            set_fields(py::cast(value.get(), py::return_value_policy::reference), kwargs);
            return value;
          }),
          "Built from the C++ defaults; keyword arguments set fields by name.");
  cls.def("__repr__", [](const py::object& self) {
    const py::handle type = py::type::handle_of(self);
    std::string out = std::string(py::str(type.attr("__name__"))) + "(";
    bool first = true;
    const py::object property = py::module_::import("builtins").attr("property");
    for (const py::handle name : py::reinterpret_steal<py::list>(PyObject_Dir(type.ptr()))) {
      const std::string n = py::str(name);
      if (n.empty() || n[0] == '_' || !py::isinstance(py::getattr(type, name), property)) continue;
      out += (first ? "" : ", ") + n + "=" + std::string(py::repr(self.attr(name)));
      first = false;
    }
    return out + ")";
  });
}

}  // namespace python
}  // namespace hudor
