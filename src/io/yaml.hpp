// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Private to the io layer: the YAML toolkit of its three documents (config, rig, result).
// Writing: numbers that read back exactly, quoting, an indenting block writer with aligned
// comments. Reading: keys with their line, typed scalars, unknown keys with "did you mean".
// Files: whole reads, atomic writes, messages prefixed with the file.

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "limo/core/error.hpp"

namespace limo::detail {

// ---------------------------------------------------------------------------------------------
// Scalars to text.
// ---------------------------------------------------------------------------------------------

/// Shortest text that reads back as exactly `v`, always a YAML float ("60.0", "1.0e-06",
/// ".nan", "-.inf"); fixed notation for magnitudes in [1e-4, 1e16).
std::string FormatDouble(double v);
/// Degrees whose DegToRad gives back exactly `rad` (when one of the nearest doubles does).
std::string FormatDegrees(double rad);
/// A double-quoted YAML string (escaped quotes, backslashes and control bytes).
std::string Quote(const std::string& s);
/// Identifiers stay plain; anything else (and YAML 1.1 booleans such as "off") is quoted.
std::string PlainOrQuoted(const std::string& s);

/// One scalar as YAML: true/false, an integer, FormatDouble, an enum by its ToString name, or a
/// string (PlainOrQuoted).
template <class T>
std::string ToYaml(const T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_enum_v<T>) {
    return PlainOrQuoted(ToString(v));
  } else if constexpr (std::is_integral_v<T>) {
    return std::to_string(v);
  } else if constexpr (std::is_floating_point_v<T>) {
    return FormatDouble(v);
  } else {
    return PlainOrQuoted(v);
  }
}

/// A list of scalars on one line, `[a, b, c]`.
template <class List>
std::string FlowList(const List& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + ToYaml(values[i]);
  return out + "]";
}

// ---------------------------------------------------------------------------------------------
// A minimal block-style YAML writer (full control over numbers and comments).
// ---------------------------------------------------------------------------------------------

class Writer {
 public:
  void Comment(const std::string& text) { out_ += "# " + text + "\n"; }
  /// `key:` and its comment; the lines up to Close() are indented under it.
  void Open(const std::string& key, const std::string& comment = "") {
    Line(key + ":", comment);
    indent_ += 2;
  }
  void Close() { indent_ -= 2; }
  void Value(const std::string& key, const std::string& text, const std::string& comment = "") {
    Line(key + ": " + text, comment);
  }
  /// The next line starts a list item ("- "); the item's lines are indented under it.
  void BeginItem() {
    indent_ += 2;
    dash_ = true;
  }
  void EndItem() {
    indent_ -= 2;
    dash_ = false;
  }
  /// A line of its own, e.g. a list item's scalar.
  void Scalar(const std::string& text) { Line(text, ""); }
  /// A list item of one line.
  void Item(const std::string& text) {
    BeginItem();
    Scalar(text);
    EndItem();
  }
  /// `key: []` when `items` is empty, else `key:` and one list item per element, whose lines
  /// `write_item(element)` writes.
  template <class Items, class F>
  void List(const std::string& key, const Items& items, const std::string& comment, F write_item) {
    if (items.empty()) {
      Value(key, "[]");
      return;
    }
    Open(key, comment);
    for (const auto& item : items) {
      BeginItem();
      write_item(item);
      EndItem();
    }
    Close();
  }
  /// Lines written by another Writer (without comments), indented at the current level.
  void Block(const std::string& text);
  std::string Take() { return std::move(out_); }

 private:
  void Line(const std::string& body, const std::string& comment);
  std::string out_;
  std::size_t indent_ = 0;
  bool dash_ = false;
};

// ---------------------------------------------------------------------------------------------
// Reading.
// ---------------------------------------------------------------------------------------------

/// " at line N" (1-based), or "" for a node without a position.
std::string AtLine(const YAML::Mark& mark);
/// "a map", "a list", "'text'" or "nothing", for messages.
std::string Describe(const YAML::Node& node);
/// "wrong type for '<path>' at line N: expected <expected>, got <what node is>".
Error WrongType(ErrorCode code,
                const std::string& path,
                const YAML::Mark& mark,
                const YAML::Node& node,
                const std::string& expected);
/// "prefix.key", or "key" at the top level.
std::string Join(const std::string& prefix, const std::string& key);

/// A value looked up by key, with the key's position (a null value has none of its own).
struct Lookup {
  bool present = false;
  YAML::Node value;
  YAML::Mark mark = YAML::Mark::null_mark();
};
/// `key` of `map` (absent when `map` is not a map).
Lookup Find(const YAML::Node& map, const std::string& key);

/// What a scalar of type T looks like, for messages.
template <class T>
const char* Expected() {
  if constexpr (std::is_same_v<T, bool>) return "true or false";
  if constexpr (std::is_floating_point_v<T>) return "a number";
  if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T>) return "a non-negative integer";
  if constexpr (std::is_integral_v<T>) return "an integer";
  return "a string";
}

/// The scalar `node` as a T; anything else throws WrongType(code) naming `path` at `mark`.
template <class T>
void Decode(const YAML::Node& node,
            const YAML::Mark& mark,
            const std::string& path,
            ErrorCode code,
            T* out) {
  T value{};
  if (!node.IsScalar() || !YAML::convert<T>::decode(node, value)) {
    throw WrongType(code, path, mark, node, Expected<T>());
  }
  *out = value;
}

/// Parses a document; malformed YAML throws kParse with the line.
YAML::Node LoadYaml(const std::string& text);

/// Rejects keys not in `names` and duplicates (`code`: kInvalidConfig for the config,
/// kInvalidInput for a rig), suggesting the closest name ("did you mean"); `list_names`: list
/// the valid keys even with a suggestion.
void RejectUnknownKeys(const YAML::Node& map,
                       const std::string& path,
                       const std::vector<std::string>& names,
                       ErrorCode code = ErrorCode::kInvalidConfig,
                       bool list_names = false);

// ---------------------------------------------------------------------------------------------
// Files.
// ---------------------------------------------------------------------------------------------

/// A whole text file; throws kIo naming it (and the reason).
std::string ReadText(const std::string& path);
/// Written to a temporary file beside `path` and renamed over it (limo::WriteFileAtomic): a
/// failed write leaves neither a half-written file nor a damaged previous one.
void WriteText(const std::string& path, const std::string& text);

/// Runs `body`, prefixing the message of any limo::Error with the file (or source) it is about.
template <class F>
auto WithSource(const std::string& source, F&& body) {
  try {
    return body();
  } catch (const Error& e) {
    throw Error(e.code(), source + ": " + e.what());
  }
}

}  // namespace limo::detail
