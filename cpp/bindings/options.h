#pragma once
// Planner option structs as Python values: one class per struct whose fields are properties,
// built from keyword arguments. Conversion happens here, once, with errors naming the field
// (ValueError); ranges are the C++ validate() functions' job, at plan time.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "arrays.h"

namespace simpnet::bindings {

/// Python -> field value, per field type; `name` goes into the error message.
template <class T>
struct FieldConverter;

template <>
struct FieldConverter<double> {
  static double from(const py::handle& v, const char* name) { return to_double(v, name); }
};
template <>
struct FieldConverter<int> {
  static int from(const py::handle& v, const char* name) { return to_int(v, name); }
};
template <>
struct FieldConverter<unsigned> {
  static unsigned from(const py::handle& v, const char* name) { return to_uint32(v, name); }
};
template <>
struct FieldConverter<bool> {
  static bool from(const py::handle& v, const char* name) { return to_bool(v, name); }
};
template <>
struct FieldConverter<std::string> {
  static std::string from(const py::handle& v, const char* name) {
    if (!PyUnicode_Check(v.ptr()))
      throw py::value_error(std::string(name) + ": expected a string, got " + type_name(v));
    return v.cast<std::string>();
  }
};
template <>
struct FieldConverter<std::vector<double>> {
  static std::vector<double> from(const py::handle& v, const char* name) { return to_double_list(v, name); }
};
template <>
struct FieldConverter<std::optional<unsigned>> {
  static std::optional<unsigned> from(const py::handle& v, const char* name) {
    if (v.is_none()) return std::nullopt;
    return to_uint32(v, name);
  }
};
template <>
struct FieldConverter<std::optional<RowMatrix>> {
  static std::optional<RowMatrix> from(const py::handle& v, const char* name) {
    if (v.is_none()) return std::nullopt;
    RowMatrix m = to_matrix(v, 6, name);
    return m.rows() > 0 ? m : RowMatrix(0, 6);
  }
};

/// Binds `Options` as a Python class: `Options(**fields)` (an unknown keyword is a ValueError
/// naming it and listing the fields), one read/write property per field, `fields` (names in
/// declaration order), `to_dict()` and `__repr__`.
template <class Options>
class OptionsClass {
 public:
  OptionsClass(py::module_& m, const char* name, const char* doc) : cls_(m, name, doc), name_(name) {
    auto setters = setters_;
    const std::string type = name_;
    cls_.def(py::init([setters, type](const py::kwargs& kwargs) {
               Options options;
               for (const auto& [key, value] : kwargs) apply(*setters, type, options, key, value);
               return options;
             }),
             ("Options from keyword arguments (each a field; unset fields keep their defaults). A "
              "keyword that is not a field, or a value of the wrong type, is a ValueError naming it.")
                 );
  }

  template <class T>
  OptionsClass& field(const char* name, T Options::*member, const char* doc) {
    (*setters_)[name] = [member, name](Options& o, const py::handle& v) {
      o.*member = FieldConverter<T>::from(v, name);
    };
    order_->push_back(name);
    cls_.def_property(
        name, [member](const Options& o) { return py::cast(o.*member); },
        [member, name](Options& o, const py::handle& v) { o.*member = FieldConverter<T>::from(v, name); },
        doc);
    return *this;
  }

  /// Call once every field is declared.
  py::class_<Options>& finish() {
    auto order = order_;
    const std::string type = name_;
    cls_.def_property_readonly_static("fields", [order](const py::object&) {
      return py::tuple(py::cast(*order));
    }, "The field names, in declaration order.");
    cls_.def("to_dict", [order](const py::object& self) {
      py::dict d;
      for (const auto& f : *order) d[py::str(f)] = self.attr(f.c_str());
      return d;
    }, "The fields as a dict.");
    cls_.def("__repr__", [order, type](const py::object& self) {
      std::string s = "<" + type;
      for (const auto& f : *order) s += " " + f + "=" + std::string(py::repr(self.attr(f.c_str())));
      return s + ">";
    });
    return cls_;
  }

  /// Sets one field by name on `options` (ValueError for a name that is not a field).
  static void apply(const std::map<std::string, std::function<void(Options&, const py::handle&)>>& setters,
                    const std::string& type, Options& options, const py::handle& key, const py::handle& value) {
    const std::string k = py::str(key);
    const auto it = setters.find(k);
    if (it == setters.end()) {
      std::string known;
      for (const auto& [n, _] : setters) known += (known.empty() ? "" : ", ") + n;
      throw py::value_error(k + ": not an option of " + type + " (expected one of " + known + ")");
    }
    it->second(options, value);
  }

 private:
  using Setters = std::map<std::string, std::function<void(Options&, const py::handle&)>>;
  py::class_<Options> cls_;
  std::string name_;
  std::shared_ptr<Setters> setters_ = std::make_shared<Setters>();
  std::shared_ptr<std::vector<std::string>> order_ = std::make_shared<std::vector<std::string>>();
};

/// The options of a plan call: `options` (an instance of the bound class) or the fields as
/// keyword arguments, built by the bound class's constructor (so conversion is written once).
template <class Options>
Options planner_options(const py::object& options, const py::kwargs& kwargs) {
  const py::object cls = py::type::of<Options>();
  if (options.is_none()) return cls(**kwargs).template cast<Options>();
  if (!py::isinstance(options, cls))
    throw py::value_error("options: expected a " + std::string(py::str(cls.attr("__name__"))) +
                          " or None, got " + type_name(options));
  if (!kwargs.empty())
    throw py::value_error("options: give the options object or keyword fields, not both (got " +
                          std::string(py::str(py::list(kwargs.attr("keys")()))) + ")");
  return options.cast<Options>();
}

}  // namespace simpnet::bindings
