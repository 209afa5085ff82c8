// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Conversions between Python objects and the library's documents for the module limo_calib: a
// dict with a YAML document's keys to YAML text (parsed then by the library's own readers, so a
// dict and a file give the same rig or config), and YAML text back to dicts.

#include <pybind11/pybind11.h>
#include <yaml-cpp/yaml.h>

#include <string>

namespace limo::python {

/// The YAML text of `value` (a dict, list, str, int, float, bool or None, nested; numpy scalars
/// too). Floats are written as Python's repr, which reads back to the same double. Throws
/// limo::Error(kInvalidConfig) naming `what` and the key path for anything else.
std::string ToYamlText(const pybind11::handle& value, const std::string& what);

/// A parsed YAML node as Python objects: maps -> dict, sequences -> list, scalars -> bool, int,
/// float or str (quoted scalars stay str; `~`/`null` -> None).
pybind11::object FromYaml(const YAML::Node& node);

/// FromYaml of a whole document's text.
pybind11::object FromYamlText(const std::string& text);

}  // namespace limo::python
