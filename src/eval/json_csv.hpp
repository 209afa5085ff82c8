// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Private to the eval layer: the JSON and CSV text of its output files, one writer shared by the
// evaluation's files (writers.cpp) and the experiments' (experiments.cpp).

#include <cstddef>
#include <string>
#include <type_traits>
#include <vector>

namespace limo::detail {

/// A JSON number with `digits` significant digits (printf %.*g); NaN and the infinities, which
/// JSON has not, as null.
std::string JsonNumber(double v, int digits = 17);

/// A JSON string: quoted, '"' and '\' escaped, control characters as \u00XX.
std::string JsonString(const std::string& s);

/// "[f(v[0]), f(v[1]), ...]".
template <class T, class F>
std::string JsonList(const std::vector<T>& v, const F& f) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + f(v[i]);
  return s + "]";
}

/// One line per element of `v`, `indent` then f(element), separated by ",\n", ending in "\n":
/// the rows of a JSON array written one element a line.
template <class T, class F>
std::string JsonRows(const std::vector<T>& v, const char* indent, const F& f) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i)
    s += indent + f(v[i]) + (i + 1 < v.size() ? ",\n" : "\n");
  return s;
}

/// A JSON object written member by member, in order: {"key": value, "key": value}. Numbers have
/// the object's significant digits (JsonNumber).
class JsonObject {
 public:
  explicit JsonObject(int digits = 17) : digits_(digits) {}
  JsonObject& Number(const char* key, double v) { return Raw(key, JsonNumber(v, digits_)); }
  template <class I>
  JsonObject& Integer(const char* key, I v) {
    static_assert(std::is_integral_v<I>, "Integer takes an integer");
    return Raw(key, std::to_string(v));
  }
  JsonObject& String(const char* key, const std::string& v) { return Raw(key, JsonString(v)); }
  JsonObject& Bool(const char* key, bool v) { return Raw(key, v ? "true" : "false"); }
  /// A value that is already JSON text (an object, a list, null).
  JsonObject& Raw(const char* key, const std::string& json);
  /// The object's text.
  std::string str() const { return text_ + "}"; }

 private:
  int digits_;
  std::string text_ = "{";
};

/// One CSV line, cell by cell: numbers with `digits` significant digits (an empty cell when not
/// finite), text quoted when it holds a comma, a quote or a line break (quotes doubled).
class CsvRow {
 public:
  explicit CsvRow(int digits = 17) : digits_(digits) {}
  CsvRow& Number(double v);
  template <class I>
  CsvRow& Integer(I v) {
    static_assert(std::is_integral_v<I>, "Integer takes an integer");
    return Cell(std::to_string(v));
  }
  CsvRow& Text(const std::string& s);
  /// `n` empty cells (values that do not apply).
  CsvRow& Empty(std::size_t n = 1);
  /// The line, with its "\n".
  std::string str() const { return text_ + "\n"; }

 private:
  CsvRow& Cell(const std::string& text);
  int digits_;
  bool first_ = true;
  std::string text_;
};

}  // namespace limo::detail
