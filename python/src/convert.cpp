// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
// Python objects <-> YAML for the module limo_calib (convert.hpp).
#include "convert.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "limo/core/error.hpp"

namespace py = pybind11;

namespace limo::python {
namespace {

YAML::Node ToNode(const py::handle& v, const std::string& what, const std::string& at) {
  if (v.is_none()) return YAML::Node(YAML::NodeType::Null);
  // bool before int: True is an int to Python.
  if (py::isinstance<py::bool_>(v)) return YAML::Node(v.cast<bool>() ? "true" : "false");
  if (py::isinstance<py::str>(v)) return YAML::Node(v.cast<std::string>());
  if (PyLong_Check(v.ptr()) ||
      (!PyFloat_Check(v.ptr()) && py::hasattr(v, "__index__") && !py::hasattr(v, "__len__"))) {
    return YAML::Node(py::str(py::int_(py::reinterpret_borrow<py::object>(v))).cast<std::string>());
  }
  if (PyFloat_Check(v.ptr()) || py::hasattr(v, "__float__")) {
    const double d = py::float_(py::reinterpret_borrow<py::object>(v)).cast<double>();
    if (d != d) return YAML::Node(".nan");
    if (d == HUGE_VAL) return YAML::Node(".inf");
    if (d == -HUGE_VAL) return YAML::Node("-.inf");
    return YAML::Node(py::repr(py::float_(d)).cast<std::string>());
  }
  if (py::isinstance<py::dict>(v)) {
    YAML::Node map(YAML::NodeType::Map);
    for (const auto& item : py::reinterpret_borrow<py::dict>(v)) {
      if (!py::isinstance<py::str>(item.first)) {
        throw Error(ErrorCode::kInvalidConfig,
                    what + ": key " + py::repr(item.first).cast<std::string>() +
                        (at.empty() ? "" : " in " + at) + " is not a string");
      }
      const std::string key = item.first.cast<std::string>();
      map[key] = ToNode(item.second, what, at.empty() ? key : at + "." + key);
    }
    return map;
  }
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v) ||
      (py::hasattr(v, "tolist") && py::hasattr(v, "__len__"))) {
    py::object seq = py::reinterpret_borrow<py::object>(v);
    if (py::hasattr(seq, "tolist")) seq = seq.attr("tolist")();
    YAML::Node list(YAML::NodeType::Sequence);
    std::size_t i = 0;
    for (const auto& item : seq) {
      list.push_back(ToNode(item, what, at + "[" + std::to_string(i++) + "]"));
    }
    return list;
  }
  throw Error(ErrorCode::kInvalidConfig,
              what + ": " + (at.empty() ? "the value" : "'" + at + "'") + " is a " +
                  py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>() +
                  "; expected a dict, list, str, int, float, bool or None");
}

bool IsInteger(const std::string& s, long long* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (errno != 0 || *end != '\0') return false;
  *out = v;
  return true;
}

bool IsReal(const std::string& s, double* out) {
  if (s == ".nan" || s == ".NaN" || s == "nan") {
    *out = std::nan("");
    return true;
  }
  if (s == ".inf" || s == "+.inf" || s == ".Inf") {
    *out = HUGE_VAL;
    return true;
  }
  if (s == "-.inf" || s == "-.Inf") {
    *out = -HUGE_VAL;
    return true;
  }
  if (s.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (*end != '\0') return false;
  *out = v;
  return true;
}

}  // namespace

std::string ToYamlText(const py::handle& value, const std::string& what) {
  if (!py::isinstance<py::dict>(value))
    throw Error(ErrorCode::kInvalidConfig, what + ": expected a dict or a YAML file's path");
  YAML::Emitter out;
  out << ToNode(value, what, "");
  return std::string(out.c_str()) + "\n";
}

py::object FromYaml(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map: {
      py::dict d;
      for (const auto& kv : node) d[py::str(kv.first.Scalar())] = FromYaml(kv.second);
      return std::move(d);
    }
    case YAML::NodeType::Sequence: {
      py::list l;
      for (const auto& item : node) l.append(FromYaml(item));
      return std::move(l);
    }
    case YAML::NodeType::Scalar: {
      const std::string& s = node.Scalar();
      if (node.Tag() == "!") return py::str(s);  // quoted
      if (s == "true") return py::bool_(true);
      if (s == "false") return py::bool_(false);
      if (s == "~" || s == "null") return py::none();
      long long i = 0;
      if (IsInteger(s, &i)) return py::int_(i);
      double d = 0.0;
      if (IsReal(s, &d)) return py::float_(d);
      return py::str(s);
    }
    default:
      return py::none();
  }
}

py::object FromYamlText(const std::string& text) { return FromYaml(YAML::Load(text)); }

}  // namespace limo::python
