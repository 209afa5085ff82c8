// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The eval layer's JSON and CSV text (json_csv.hpp) and the evaluation's files (writers.hpp).
#include "limo/eval/writers.hpp"

#include <cmath>

#include "eval/json_csv.hpp"
#include "limo/core/format.hpp"
#include "limo/core/units.hpp"
#include "limo/io/files.hpp"

namespace limo {
namespace detail {

std::string JsonNumber(double v, int digits) {
  if (!std::isfinite(v)) return "null";
  return Format("%.*g", digits, v);
}

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += Format("\\u%04x", static_cast<unsigned>(c));
    } else {
      out += c;
    }
  }
  return out + "\"";
}

JsonObject& JsonObject::Raw(const char* key, const std::string& json) {
  if (text_.size() > 1) text_ += ", ";
  text_ += JsonString(key) + ": " + json;
  return *this;
}

CsvRow& CsvRow::Number(double v) {
  return Cell(std::isfinite(v) ? Format("%.*g", digits_, v) : std::string());
}

CsvRow& CsvRow::Text(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return Cell(s);
  std::string quoted = "\"";
  for (const char c : s) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return Cell(quoted + "\"");
}

CsvRow& CsvRow::Empty(std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) Cell("");
  return *this;
}

CsvRow& CsvRow::Cell(const std::string& text) {
  if (!first_) text_ += ',';
  first_ = false;
  text_ += text;
  return *this;
}

}  // namespace detail

namespace {

using detail::CsvRow;
using detail::JsonObject;

constexpr int kDigits = 10;  ///< significant digits of the evaluation's numbers

std::string RigEvaluationJson(const RigEvaluation& e) {
  const Extrinsic& x = e.rig.extrinsic;
  JsonObject o(kDigits);
  o.String("label", e.label)
      .Number("roll_deg", x.roll_rad * kRadToDeg)
      .Number("pitch_deg", x.pitch_rad * kRadToDeg)
      .Number("x_m", x.translation.x())
      .Number("y_m", x.translation.y())
      .Number("mean_mse_m2", e.mean_mse_m2)
      .Number("mean_region_mse_m2", e.mean_region_mse_m2);
  if (e.truth_error) {
    o.Raw("truth_error",
          JsonObject(kDigits)
              .Number("roll_deg", e.truth_error->roll_deg)
              .Number("pitch_deg", e.truth_error->pitch_deg)
              .Number("x_mm", e.truth_error->x_mm)
              .Number("y_mm", e.truth_error->y_mm)
              .str());
  }
  o.Raw("regions", detail::JsonList(e.regions, [](const RegionError& r) {
          return JsonObject(kDigits)
              .String("name", r.name)
              .Integer("points", r.points)
              .Number("mse_m2", r.mse_m2)
              .str();
        }));
  return o.str();
}

}  // namespace

void WriteEvaluationCsv(const std::string& path, const std::vector<RigEvaluation>& evaluation) {
  std::string t = "rig,region,points,mse_m2,rms_m\n";
  for (const RigEvaluation& e : evaluation) {
    for (const RegionError& r : e.regions) {
      t += CsvRow(kDigits)
               .Text(e.label)
               .Text(r.name)
               .Integer(r.points)
               .Number(r.mse_m2)
               .Number(r.rms_m)
               .str();
    }
    t += CsvRow(kDigits)
             .Text(e.label)
             .Text("all")
             .Empty()
             .Number(e.mean_mse_m2)
             .Number(std::sqrt(e.mean_mse_m2))
             .str();
  }
  WriteFileAtomic(path, t);
}

void WriteEvaluationJson(const std::string& path, const std::vector<RigEvaluation>& evaluation) {
  WriteFileAtomic(
      path, "{\"rigs\": [\n" + detail::JsonRows(evaluation, "  ", RigEvaluationJson) + "]}\n");
}

}  // namespace limo
