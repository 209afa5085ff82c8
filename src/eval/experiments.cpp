// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The paper's experiments (Sec. V): the voxel size x planarity sweep (Figs. 4-5) and the batch
// stability analysis (Figs. 6-7), with their JSON and CSV files.
#include "limo/eval/experiments.hpp"

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include "eval/json_csv.hpp"
#include "limo/core/error.hpp"
#include "limo/core/units.hpp"
#include "limo/io/files.hpp"
#include "limo/pipeline/motor.hpp"

namespace limo {
namespace {

using detail::CsvRow;
using detail::JsonList;
using detail::JsonObject;
using detail::JsonRows;

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Mean and population standard deviation, and range, of v.
void Spread(const std::vector<double>& v, double* stddev, double* range) {
  *stddev = 0.0;
  *range = 0.0;
  if (v.empty()) return;
  double mean = 0.0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double ss = 0.0, lo = v.front(), hi = v.front();
  for (double x : v) {
    ss += (x - mean) * (x - mean);
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  *stddev = std::sqrt(ss / static_cast<double>(v.size()));
  *range = hi - lo;
}

// ---- JSON and CSV writing (eval/json_csv.hpp) ----

std::string RigJson(const Rig& r) {
  const Extrinsic& e = r.extrinsic;
  return JsonObject()
      .Number("roll_deg", e.roll_rad * kRadToDeg)
      .Number("pitch_deg", e.pitch_rad * kRadToDeg)
      .Number("yaw_deg", e.yaw_rad * kRadToDeg)
      .Number("x_m", e.translation.x())
      .Number("y_m", e.translation.y())
      .Number("z_m", e.translation.z())
      .Number("time_offset_s", r.motor.time_offset_s)
      .str();
}

std::string TruthJson(const std::optional<TruthError>& t) {
  if (!t) return "null";
  return JsonObject()
      .Number("roll_deg", t->roll_deg)
      .Number("pitch_deg", t->pitch_deg)
      .Number("x_mm", t->x_mm)
      .Number("y_mm", t->y_mm)
      .Number("time_offset_ms", t->time_offset_ms)
      .str();
}

/// A JSON number with round-trip precision.
std::string Num(double v) { return detail::JsonNumber(v); }

/// The CSV columns of a rig and of its errors against the truth (empty when unknown).
void AddRigCells(const Rig& rig, const std::optional<TruthError>& t, CsvRow* row) {
  const Extrinsic& e = rig.extrinsic;
  row->Number(e.roll_rad * kRadToDeg)
      .Number(e.pitch_rad * kRadToDeg)
      .Number(e.translation.x())
      .Number(e.translation.y());
  if (t) {
    row->Number(t->roll_deg).Number(t->pitch_deg).Number(t->x_mm).Number(t->y_mm);
  } else {
    row->Empty(4);
  }
}

// ---- JSON reading (yaml-cpp reads JSON) ----

YAML::Node LoadJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorCode::kIo, path + ": cannot read");
  std::stringstream s;
  s << in.rdbuf();
  try {
    return YAML::Load(s.str());
  } catch (const YAML::Exception& e) {
    throw Error(ErrorCode::kParse, path + ": malformed JSON: " + e.what());
  }
}

template <class T>
T Get(const YAML::Node& n, const char* key, const std::string& path) {
  const YAML::Node v = n[key];
  if (!v) throw Error(ErrorCode::kParse, path + ": missing '" + key + "'");
  if (v.IsNull()) return T{};
  try {
    return v.as<T>();
  } catch (const YAML::Exception&) {
    throw Error(ErrorCode::kParse, path + ": '" + key + "' has the wrong type");
  }
}

Rig RigFrom(const YAML::Node& n, const std::string& path) {
  Rig r;
  r.extrinsic.roll_rad = Get<double>(n, "roll_deg", path) / kRadToDeg;
  r.extrinsic.pitch_rad = Get<double>(n, "pitch_deg", path) / kRadToDeg;
  r.extrinsic.yaw_rad = Get<double>(n, "yaw_deg", path) / kRadToDeg;
  r.extrinsic.translation = {
      Get<double>(n, "x_m", path), Get<double>(n, "y_m", path), Get<double>(n, "z_m", path)};
  r.motor.time_offset_s = Get<double>(n, "time_offset_s", path);
  return r;
}

std::optional<TruthError> TruthFrom(const YAML::Node& n, const std::string& path) {
  if (!n || n.IsNull()) return std::nullopt;
  TruthError t;
  t.roll_deg = Get<double>(n, "roll_deg", path);
  t.pitch_deg = Get<double>(n, "pitch_deg", path);
  t.x_mm = Get<double>(n, "x_mm", path);
  t.y_mm = Get<double>(n, "y_mm", path);
  t.time_offset_ms = Get<double>(n, "time_offset_ms", path);
  return t;
}

}  // namespace

SweepResult RunSweep(const Scan& scan,
                     const EncoderSamples& encoder,
                     const Rig& initial,
                     const CalibrationConfig& base,
                     const SweepConfig& sweep,
                     const RegionSelection& selection,
                     const Rig* truth,
                     const EvaluationConfig& evaluation,
                     const ExperimentProgress& progress) {
  if (sweep.voxel_sizes_m.empty() || sweep.planarities.empty())
    throw Error(ErrorCode::kInvalidConfig,
                "sweep: the voxel and planarity lists must not be empty");
  const MotorTrajectory motor(encoder, initial.motor);
  SweepResult out;
  out.voxel_sizes_m = sweep.voxel_sizes_m;
  out.planarities = sweep.planarities;
  const std::size_t total = sweep.voxel_sizes_m.size() * sweep.planarities.size();
  for (const double v : sweep.voxel_sizes_m) {
    for (const double p : sweep.planarities) {
      SweepCell cell;
      cell.voxel_size_m = v;
      cell.min_planarity = p;
      const CalibrationConfig config = MakePaperConfig(v, p, base);
      const auto t0 = std::chrono::steady_clock::now();
      try {
        const CalibrationResult r = Calibrate(scan, encoder, initial, config);
        cell.runtime_s = Seconds(t0);
        cell.rig = r.rig;
        cell.planes = r.planes;
        cell.selected = r.selected;
        const std::vector<RigEvaluation> e =
            EvaluateRigs(scan, motor, selection, {{"cell", r.rig}}, truth, evaluation);
        cell.mse_m2 = e.front().mean_mse_m2;
        cell.truth_error = e.front().truth_error;
        cell.ok = true;
      } catch (const Error& e) {
        if (e.code() == ErrorCode::kInvalidConfig) throw;
        cell.runtime_s = Seconds(t0);
        cell.error = e.what();
      }
      out.cells.push_back(cell);
      if (progress) progress(out.cells.size(), total);
    }
  }
  return out;
}

StabilityResult RunStability(const Scan& scan,
                             const EncoderSamples& encoder,
                             const Rig& initial,
                             const std::vector<std::pair<std::string, CalibrationConfig>>& methods,
                             int batches,
                             const Rig* truth,
                             const ExperimentProgress& progress) {
  if (batches < 1) throw Error(ErrorCode::kInvalidConfig, "stability: batches must be >= 1");
  if (methods.empty()) throw Error(ErrorCode::kInvalidConfig, "stability: no method");
  const std::size_t n = scan.size();
  if (n < static_cast<std::size_t>(batches))
    throw Error(ErrorCode::kInvalidInput, "stability: fewer points than batches");
  StabilityResult out;
  out.batches = batches;
  const std::size_t total = methods.size() * static_cast<std::size_t>(batches);
  for (const auto& [name, config] : methods) {
    MethodSpread spread;
    spread.method = name;
    std::vector<double> roll, pitch, x, y;
    double runtime = 0.0;
    for (int b = 0; b < batches; ++b) {
      // consecutive parts of equal size (the paper: 500k points into five of 100k)
      const std::size_t lo = n * static_cast<std::size_t>(b) / static_cast<std::size_t>(batches);
      const std::size_t hi =
          n * static_cast<std::size_t>(b + 1) / static_cast<std::size_t>(batches);
      Scan part;
      part.points.assign(scan.points.begin() + lo, scan.points.begin() + hi);
      part.times.assign(scan.times.begin() + lo, scan.times.begin() + hi);
      if (scan.intensity.size() == n)
        part.intensity.assign(scan.intensity.begin() + lo, scan.intensity.begin() + hi);
      BatchResult br;
      br.method = name;
      br.batch = b;
      br.points = part.size();
      const auto t0 = std::chrono::steady_clock::now();
      try {
        const CalibrationResult r = Calibrate(part, encoder, initial, config);
        br.runtime_s = Seconds(t0);
        br.rig = r.rig;
        for (const PassReport& pass : r.passes) {
          br.pass_starts.push_back(br.iteration_costs.size());
          br.iteration_costs.insert(
              br.iteration_costs.end(), pass.iteration_costs.begin(), pass.iteration_costs.end());
        }
        if (truth) br.truth_error = CompareWithTruth(r.rig, *truth);
        br.ok = true;
        roll.push_back(r.rig.extrinsic.roll_rad * kRadToDeg);
        pitch.push_back(r.rig.extrinsic.pitch_rad * kRadToDeg);
        x.push_back(r.rig.extrinsic.translation.x() * 1e3);
        y.push_back(r.rig.extrinsic.translation.y() * 1e3);
        runtime += br.runtime_s;
      } catch (const Error& e) {
        if (e.code() == ErrorCode::kInvalidConfig) throw;
        br.runtime_s = Seconds(t0);
        br.error = e.what();
      }
      out.results.push_back(br);
      if (progress) progress(out.results.size(), total);
    }
    spread.batches = roll.size();
    Spread(roll, &spread.roll_std_deg, &spread.roll_range_deg);
    Spread(pitch, &spread.pitch_std_deg, &spread.pitch_range_deg);
    Spread(x, &spread.x_std_mm, &spread.x_range_mm);
    Spread(y, &spread.y_std_mm, &spread.y_range_mm);
    spread.mean_runtime_s = roll.empty() ? 0.0 : runtime / static_cast<double>(roll.size());
    out.spread.push_back(spread);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Files.
// ---------------------------------------------------------------------------------------------

void WriteSweepJson(const std::string& path, const SweepResult& s) {
  const auto cell = [](const SweepCell& c) {
    return JsonObject()
        .Number("voxel_size_m", c.voxel_size_m)
        .Number("min_planarity", c.min_planarity)
        .Bool("ok", c.ok)
        .String("error", c.error)
        .Number("mse_m2", c.mse_m2)
        .Number("runtime_s", c.runtime_s)
        .Integer("planes", c.planes)
        .Integer("selected", c.selected)
        .Raw("rig", RigJson(c.rig))
        .Raw("truth_error", TruthJson(c.truth_error))
        .str();
  };
  WriteFileAtomic(path,
                  "{\n  \"voxel_sizes_m\": " + JsonList(s.voxel_sizes_m, Num) +
                      ",\n  \"planarities\": " + JsonList(s.planarities, Num) +
                      ",\n  \"cells\": [\n" + JsonRows(s.cells, "    ", cell) + "  ]\n}\n");
}

SweepResult ReadSweepJson(const std::string& path) {
  const YAML::Node root = LoadJson(path);
  SweepResult s;
  s.voxel_sizes_m = Get<std::vector<double>>(root, "voxel_sizes_m", path);
  s.planarities = Get<std::vector<double>>(root, "planarities", path);
  for (const YAML::Node& c : root["cells"]) {
    SweepCell cell;
    cell.voxel_size_m = Get<double>(c, "voxel_size_m", path);
    cell.min_planarity = Get<double>(c, "min_planarity", path);
    cell.ok = Get<bool>(c, "ok", path);
    cell.error = Get<std::string>(c, "error", path);
    cell.mse_m2 = Get<double>(c, "mse_m2", path);
    cell.runtime_s = Get<double>(c, "runtime_s", path);
    cell.planes = Get<std::size_t>(c, "planes", path);
    cell.selected = Get<std::size_t>(c, "selected", path);
    cell.rig = RigFrom(c["rig"], path);
    cell.truth_error = TruthFrom(c["truth_error"], path);
    s.cells.push_back(cell);
  }
  if (s.cells.size() != s.voxel_sizes_m.size() * s.planarities.size())
    throw Error(ErrorCode::kParse, path + ": the cells do not fill the grid");
  return s;
}

void WriteSweepCsv(const std::string& path, const SweepResult& s) {
  std::string t =
      "voxel_size_m,min_planarity,ok,mse_m2,runtime_s,planes,selected,roll_deg,pitch_deg,x_m,y_m,"
      "roll_err_deg,pitch_err_deg,x_err_mm,y_err_mm\n";
  for (const SweepCell& c : s.cells) {
    CsvRow row;
    row.Number(c.voxel_size_m)
        .Number(c.min_planarity)
        .Integer(c.ok ? 1 : 0)
        .Number(c.mse_m2)
        .Number(c.runtime_s)
        .Integer(c.planes)
        .Integer(c.selected);
    AddRigCells(c.rig, c.truth_error, &row);
    t += row.str();
  }
  WriteFileAtomic(path, t);
}

void WriteStabilityJson(const std::string& path, const StabilityResult& s) {
  const auto result = [](const BatchResult& b) {
    return JsonObject()
        .String("method", b.method)
        .Integer("batch", b.batch)
        .Integer("points", b.points)
        .Bool("ok", b.ok)
        .String("error", b.error)
        .Number("runtime_s", b.runtime_s)
        .Raw("rig", RigJson(b.rig))
        .Raw("truth_error", TruthJson(b.truth_error))
        .Raw("pass_starts",
             JsonList(b.pass_starts, [](std::size_t v) { return std::to_string(v); }))
        .Raw("iteration_costs", JsonList(b.iteration_costs, Num))
        .str();
  };
  const auto spread = [](const MethodSpread& m) {
    return JsonObject()
        .String("method", m.method)
        .Integer("batches", m.batches)
        .Number("roll_std_deg", m.roll_std_deg)
        .Number("pitch_std_deg", m.pitch_std_deg)
        .Number("x_std_mm", m.x_std_mm)
        .Number("y_std_mm", m.y_std_mm)
        .Number("roll_range_deg", m.roll_range_deg)
        .Number("pitch_range_deg", m.pitch_range_deg)
        .Number("x_range_mm", m.x_range_mm)
        .Number("y_range_mm", m.y_range_mm)
        .Number("mean_runtime_s", m.mean_runtime_s)
        .str();
  };
  WriteFileAtomic(path,
                  "{\n  \"batches\": " + std::to_string(s.batches) + ",\n  \"results\": [\n" +
                      JsonRows(s.results, "    ", result) + "  ],\n  \"spread\": [\n" +
                      JsonRows(s.spread, "    ", spread) + "  ]\n}\n");
}

StabilityResult ReadStabilityJson(const std::string& path) {
  const YAML::Node root = LoadJson(path);
  StabilityResult s;
  s.batches = Get<int>(root, "batches", path);
  for (const YAML::Node& n : root["results"]) {
    BatchResult b;
    b.method = Get<std::string>(n, "method", path);
    b.batch = Get<int>(n, "batch", path);
    b.points = Get<std::size_t>(n, "points", path);
    b.ok = Get<bool>(n, "ok", path);
    b.error = Get<std::string>(n, "error", path);
    b.runtime_s = Get<double>(n, "runtime_s", path);
    b.rig = RigFrom(n["rig"], path);
    b.truth_error = TruthFrom(n["truth_error"], path);
    b.pass_starts = Get<std::vector<std::size_t>>(n, "pass_starts", path);
    b.iteration_costs = Get<std::vector<double>>(n, "iteration_costs", path);
    s.results.push_back(b);
  }
  for (const YAML::Node& n : root["spread"]) {
    MethodSpread m;
    m.method = Get<std::string>(n, "method", path);
    m.batches = Get<std::size_t>(n, "batches", path);
    m.roll_std_deg = Get<double>(n, "roll_std_deg", path);
    m.pitch_std_deg = Get<double>(n, "pitch_std_deg", path);
    m.x_std_mm = Get<double>(n, "x_std_mm", path);
    m.y_std_mm = Get<double>(n, "y_std_mm", path);
    m.roll_range_deg = Get<double>(n, "roll_range_deg", path);
    m.pitch_range_deg = Get<double>(n, "pitch_range_deg", path);
    m.x_range_mm = Get<double>(n, "x_range_mm", path);
    m.y_range_mm = Get<double>(n, "y_range_mm", path);
    m.mean_runtime_s = Get<double>(n, "mean_runtime_s", path);
    s.spread.push_back(m);
  }
  return s;
}

void WriteStabilityCsv(const std::string& path, const StabilityResult& s) {
  std::string t =
      "method,batch,points,ok,runtime_s,iterations,final_cost,roll_deg,pitch_deg,x_m,y_m,"
      "roll_err_deg,pitch_err_deg,x_err_mm,y_err_mm\n";
  for (const BatchResult& b : s.results) {
    CsvRow row;
    row.Text(b.method)
        .Integer(b.batch)
        .Integer(b.points)
        .Integer(b.ok ? 1 : 0)
        .Number(b.runtime_s)
        .Integer(b.iteration_costs.size());
    if (b.iteration_costs.empty()) {
      row.Empty();
    } else {
      row.Number(b.iteration_costs.back());
    }
    AddRigCells(b.rig, b.truth_error, &row);
    t += row.str();
  }
  WriteFileAtomic(path, t);
}

}  // namespace limo
