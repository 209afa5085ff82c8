// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The adverse-condition matrix (issue 15, item 1): named conditions (bench/conditions.hpp, each a
// corner of speed ripple, motor speed, encoder, beam noise, vibration, room size, rough surfaces,
// point count, initial error) x scenes x seeds, each simulated with a known truth and calibrated
// with the default method. Every run is one CSV row (errors, reported 1-sigma, |error|/sigma,
// verdicts, converged, starts agreed, passes per level, runtime); the markdown tables and the
// checks against issue 15's bars are computed from the rows, so they can be re-made from a CSV:
//   build/bin/limo_matrix --csv docs/matrix.csv > tables.md        (run, then tabulate)
//   build/bin/limo_matrix --from-csv docs/matrix.csv > tables.md   (tabulate only)
// scripts/bench_matrix.sh writes docs/matrix.md. A benchmark, not a test.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "conditions.hpp"
#include "limo/core/error.hpp"
#include "limo/core/parameters.hpp"
#include "limo/io/config_yaml.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/sim/simulate.hpp"

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Scenes that constrain every parameter (the corridor is the matrix's weak scene).
const std::vector<std::string> kWellPosed = {"room", "pipes", "trees", "real"};
constexpr double kRuntimeBarS = 0.4;             ///< issue 15: 500k points file to result
constexpr double kTranslationBarMm = 0.5;        ///< issue 15: x/y on well-posed 500k scenes
constexpr double kRotationBarDeg = 0.02;         ///< issue 15: roll/pitch on rough 100k rooms
constexpr double kZ95Bar = 2.0, kZMaxBar = 3.0;  ///< issue 15: |error| / sigma

using limo::bench::AllConditions;
using limo::bench::Condition;

// ---------------------------------------------------------------------------------------------
// One run: a row of named fields (numbers as text), written to and read from the CSV.
// ---------------------------------------------------------------------------------------------

const std::vector<std::string> kColumns = {"condition",
                                           "scene",
                                           "seed",
                                           "points",
                                           "failed",
                                           "error",
                                           "start_roll_deg",
                                           "start_pitch_deg",
                                           "start_x_mm",
                                           "start_y_mm",
                                           "err_roll_deg",
                                           "err_pitch_deg",
                                           "err_x_mm",
                                           "err_y_mm",
                                           "err_dt_ms",
                                           "sig_roll_deg",
                                           "sig_pitch_deg",
                                           "sig_x_mm",
                                           "sig_y_mm",
                                           "sig_dt_ms",
                                           "z_roll",
                                           "z_pitch",
                                           "z_x",
                                           "z_y",
                                           "zind_roll",
                                           "zind_pitch",
                                           "zind_x",
                                           "zind_y",
                                           "clusters",
                                           "bins",
                                           "verdict",
                                           "verdict_params",
                                           "converged",
                                           "starts_agreed",
                                           "starts_total",
                                           "passes_per_level",
                                           "level_limits",
                                           "dt_estimated",
                                           "used_points",
                                           "runtime_s",
                                           "sim_s",
                                           "warnings"};

using Row = std::map<std::string, std::string>;

std::string Num(double v, int digits = 6) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
  return buf;
}

double Field(const Row& r, const std::string& key) {
  const auto it = r.find(key);
  if (it == r.end() || it->second.empty()) return kNaN;
  return std::strtod(it->second.c_str(), nullptr);  // "nan", "inf" parse too
}

std::string Clean(std::string s) {  // one CSV field: no commas, quotes or newlines
  for (char& ch : s)
    if (ch == ',' || ch == '\n' || ch == '\r' || ch == '"') ch = ';';
  return s;
}

Row Run(const Condition& cond,
        const std::string& scene,
        int seed,
        const std::string& real_scan,
        const limo::CalibrationConfig& config) {
  const limo::SimulationConfig sc =
      limo::bench::ConditionConfig(cond, scene, static_cast<std::uint64_t>(101 + seed), real_scan);
  Row row;
  row["condition"] = cond.name;
  row["scene"] = scene;
  row["seed"] = std::to_string(sc.seed);
  row["points"] = std::to_string(sc.num_points);
  const auto t0 = std::chrono::steady_clock::now();
  limo::Simulation sim;
  try {
    sim = limo::Simulate(sc);
  } catch (const limo::Error& e) {
    row["failed"] = "1";
    row["error"] = Clean(std::string("simulation: ") + e.what());
    return row;
  }
  row["sim_s"] =
      Num(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 4);
  const limo::Extrinsic& t = sim.truth.extrinsic;
  const limo::Extrinsic& n = sim.initial.extrinsic;
  row["start_roll_deg"] = Num((t.roll_rad - n.roll_rad) * kRadToDeg);
  row["start_pitch_deg"] = Num((t.pitch_rad - n.pitch_rad) * kRadToDeg);
  row["start_x_mm"] = Num((t.translation.x() - n.translation.x()) * 1e3);
  row["start_y_mm"] = Num((t.translation.y() - n.translation.y()) * 1e3);
  limo::CalibrationResult r;
  try {
    r = limo::Calibrate(sim.scan, sim.encoder, sim.initial, config);
  } catch (const limo::Error& e) {
    row["failed"] = "1";
    row["error"] = Clean(std::string(limo::ToString(e.code())) + ": " + e.what());
    return row;
  }
  row["failed"] = "0";
  const limo::Extrinsic& a = r.rig.extrinsic;
  const double err[4] = {(a.roll_rad - t.roll_rad) * kRadToDeg,
                         (a.pitch_rad - t.pitch_rad) * kRadToDeg,
                         (a.translation.x() - t.translation.x()) * 1e3,
                         (a.translation.y() - t.translation.y()) * 1e3};
  const limo::Parameter params[4] = {
      limo::Parameter::kRoll, limo::Parameter::kPitch, limo::Parameter::kX, limo::Parameter::kY};
  const char* names[4] = {"roll", "pitch", "x", "y"};
  const char* units[4] = {"_deg", "_deg", "_mm", "_mm"};
  const double scale[4] = {1.0, 1.0, 1e3, 1e3};  // stddev: deg, deg, m, m
  const limo::Uncertainty& u = r.uncertainty;
  std::string verdicts;
  for (int i = 0; i < 4; ++i) {
    const int k = u.Find(params[i]);
    const double sigma = k >= 0 && static_cast<std::size_t>(k) < u.stddev.size()
                             ? u.stddev[static_cast<std::size_t>(k)] * scale[i]
                             : kNaN;
    row[std::string("err_") + names[i] + units[i]] = Num(err[i]);
    row[std::string("sig_") + names[i] + units[i]] = Num(sigma);
    row[std::string("z_") + names[i]] =
        Num(sigma > 0.0 && std::isfinite(sigma) ? std::abs(err[i]) / sigma : kNaN, 4);
    // The same against the 1-sigma of independent residuals (what the sandwich corrects).
    const double sigma_ind = k >= 0 && static_cast<std::size_t>(k) < u.stddev_independent.size()
                                 ? u.stddev_independent[static_cast<std::size_t>(k)] * scale[i]
                                 : kNaN;
    row[std::string("zind_") + names[i]] =
        Num(sigma_ind > 0.0 && std::isfinite(sigma_ind) ? std::abs(err[i]) / sigma_ind : kNaN, 4);
    if (i > 0) verdicts += ' ';
    verdicts += k >= 0 && static_cast<std::size_t>(k) < u.verdict.size()
                    ? limo::ToString(u.verdict[static_cast<std::size_t>(k)])
                    : "-";
  }
  row["verdict_params"] = verdicts;
  row["clusters"] = std::to_string(u.clusters);
  row["bins"] = std::to_string(u.bins);
  row["err_dt_ms"] = Num((r.rig.motor.time_offset_s - sim.truth.motor.time_offset_s) * 1e3);
  const int kdt = u.Find(limo::Parameter::kTimeOffset);
  row["sig_dt_ms"] = Num(kdt >= 0 && static_cast<std::size_t>(kdt) < u.stddev.size()
                             ? u.stddev[static_cast<std::size_t>(kdt)] * 1e3
                             : kNaN);
  row["dt_estimated"] = r.time_offset_estimated ? "1" : "0";
  row["verdict"] = limo::ToString(r.verdict);
  row["converged"] = r.converged ? "1" : "0";
  row["starts_agreed"] = std::to_string(r.starts.agreed);
  row["starts_total"] = std::to_string(r.starts.total);
  // Passes per level of the chosen start (CalibrationResult::passes), and each level's limit.
  std::vector<int> per_level(config.outer.levels.size(), 0);
  for (const limo::PassReport& p : r.passes) {
    if (p.level >= static_cast<int>(per_level.size())) per_level.resize(p.level + 1, 0);
    ++per_level[static_cast<std::size_t>(p.level)];
  }
  std::string passes, limits;
  for (std::size_t l = 0; l < per_level.size(); ++l) {
    passes += (l ? "/" : "") + std::to_string(per_level[l]);
    const int lim =
        l < config.outer.levels.size() ? config.outer.levels[l].max_outer_iterations : 0;
    limits += (l ? "/" : "") + std::to_string(lim);
  }
  row["passes_per_level"] = passes;
  row["level_limits"] = limits;
  row["used_points"] = std::to_string(r.used_points);
  row["runtime_s"] = Num(r.runtime_s, 4);
  std::string warnings;
  for (const std::string& w : r.warnings) warnings += (warnings.empty() ? "" : " | ") + w;
  row["warnings"] = Clean(warnings);
  return row;
}

void WriteCsvHeader(std::ostream& os) {
  for (std::size_t i = 0; i < kColumns.size(); ++i) os << (i ? "," : "") << kColumns[i];
  os << "\n";
}

void WriteCsvRow(std::ostream& os, const Row& r) {
  for (std::size_t i = 0; i < kColumns.size(); ++i) {
    const auto it = r.find(kColumns[i]);
    os << (i ? "," : "") << (it == r.end() ? "" : it->second);
  }
  os << "\n";
  os.flush();
}

std::vector<Row> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string line;
  std::vector<std::string> header;
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    if (header.empty()) {
      header = fields;
      continue;
    }
    Row r;
    for (std::size_t i = 0; i < header.size() && i < fields.size(); ++i) r[header[i]] = fields[i];
    rows.push_back(r);
  }
  return rows;
}

// ---------------------------------------------------------------------------------------------
// Tables.
// ---------------------------------------------------------------------------------------------

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

bool WellPosed(const Row& r) {
  return std::find(kWellPosed.begin(), kWellPosed.end(), r.at("scene")) != kWellPosed.end();
}

/// @brief The statistics of a set of runs, as one table row.
struct Summary {
  int runs = 0, failed = 0, converged = 0, agreed = 0, beyond3 = 0, z_count = 0;
  int unconstrained = 0;  ///< parameters the verdict calls unconstrained (no z)
  double max_err[4] = {0, 0, 0, 0}, rms_err[4] = {0, 0, 0, 0};
  double z95 = kNaN, zmax = kNaN, median_s = kNaN, max_s = kNaN;
};

const char* kErr[4] = {"err_roll_deg", "err_pitch_deg", "err_x_mm", "err_y_mm"};
const char* kZ[4] = {"z_roll", "z_pitch", "z_x", "z_y"};

/// @brief |error| / sigma of parameter i, NaN when its sigma is not finite or the verdict calls
/// it unconstrained (held at its initial value: its sigma says nothing; counted apart).
double ZOf(const Row& r, int i, bool* unconstrained = nullptr) {
  std::stringstream ss(r.at("verdict_params"));
  std::string v;
  for (int k = 0; k <= i && ss >> v; ++k) {
  }
  const bool held = v == "unconstrained";
  if (unconstrained) *unconstrained = held;
  return held ? kNaN : Field(r, kZ[i]);
}

Summary Summarize(const std::vector<const Row*>& rows) {
  Summary s;
  std::vector<double> z, secs;
  int ok = 0;
  for (const Row* r : rows) {
    ++s.runs;
    if (Field(*r, "failed") != 0.0) {
      ++s.failed;
      continue;
    }
    ++ok;
    s.converged += Field(*r, "converged") == 1.0;
    s.agreed += Field(*r, "starts_agreed") == Field(*r, "starts_total");
    for (int i = 0; i < 4; ++i) {
      const double e = Field(*r, kErr[i]);
      s.max_err[i] = std::max(s.max_err[i], std::abs(e));
      s.rms_err[i] += e * e;
      bool held = false;
      const double zi = ZOf(*r, i, &held);
      s.unconstrained += held;
      if (std::isfinite(zi)) {
        z.push_back(zi);
        s.beyond3 += zi > kZMaxBar;
      }
    }
    secs.push_back(Field(*r, "runtime_s"));
  }
  for (int i = 0; i < 4; ++i) s.rms_err[i] = ok ? std::sqrt(s.rms_err[i] / ok) : kNaN;
  s.z_count = static_cast<int>(z.size());
  s.z95 = Quantile(z, 0.95);
  s.zmax = z.empty() ? kNaN : *std::max_element(z.begin(), z.end());
  s.median_s = Quantile(secs, 0.5);
  s.max_s = secs.empty() ? kNaN : *std::max_element(secs.begin(), secs.end());
  return s;
}

std::string Pct(int k, int n) { return n ? Num(100.0 * k / n, 3) + " %" : "-"; }

void PrintSummaryHeader(const char* first) {
  std::printf(
      "| %s | runs | failed | roll max [deg] | pitch max [deg] | x max [mm] | y max [mm] | "
      "roll rms | pitch rms | x rms | y rms | converged | starts agreed | z p95 | z max | "
      "> 3 sigma | unconstrained | median [s] |\n",
      first);
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
}

void PrintSummary(const std::string& label, const Summary& s) {
  const int ok = s.runs - s.failed;
  std::printf(
      "| %s | %d | %d | %.4f | %.4f | %.3f | %.3f | %.4f | %.4f | %.3f | %.3f | %s | %s | %.2f | "
      "%.2f | %d of %d | %d | %.2f |\n",
      label.c_str(),
      s.runs,
      s.failed,
      s.max_err[0],
      s.max_err[1],
      s.max_err[2],
      s.max_err[3],
      s.rms_err[0],
      s.rms_err[1],
      s.rms_err[2],
      s.rms_err[3],
      Pct(s.converged, ok).c_str(),
      Pct(s.agreed, ok).c_str(),
      s.z95,
      s.zmax,
      s.beyond3,
      s.z_count,
      s.unconstrained,
      s.median_s);
}

std::string Cell(const Row& r) {
  return r.at("condition") + "/" + r.at("scene") + "/" + r.at("seed");
}

/// @brief Issue 15's bars, each computed over the runs it concerns, with the runs that miss it.
void PrintBars(const std::vector<Row>& rows) {
  std::printf("\n## Against issue 15's bars\n\n");
  std::vector<const Row*> wp, all_ok;
  for (const Row& r : rows) {
    if (Field(r, "failed") != 0.0) continue;
    all_ok.push_back(&r);
    if (WellPosed(r)) wp.push_back(&r);
  }
  const auto list = [](const std::vector<std::string>& cells, std::size_t at_most = 12) {
    std::string s;
    for (std::size_t i = 0; i < cells.size() && i < at_most; ++i) s += (i ? ", " : "") + cells[i];
    if (cells.size() > at_most) s += ", ... (" + std::to_string(cells.size() - at_most) + " more)";
    return s.empty() ? std::string("none") : s;
  };
  int failed = 0;
  std::vector<std::string> failed_cells;
  for (const Row& r : rows)
    if (Field(r, "failed") != 0.0) {
      ++failed;
      failed_cells.push_back(Cell(r) + " (" + r.at("error").substr(0, 60) + ")");
    }
  std::printf(
      "- Runs: %zu, of which %d threw: %s.\n", rows.size(), failed, list(failed_cells).c_str());
  // Converged flag on well-posed scenes.
  std::vector<std::string> not_conv;
  for (const Row* r : wp)
    if (Field(*r, "converged") != 1.0) not_conv.push_back(Cell(*r));
  // The same counted over the runs whose verdict is ok (every parameter constrained).
  const auto among_ok = [&](const std::function<bool(const Row&)>& pass) {
    int n = 0, k = 0;
    for (const Row* r : wp)
      if (r->at("verdict") == "ok") ++n, k += pass(*r);
    return std::to_string(k) + " of " + std::to_string(n);
  };
  std::printf(
      "- **converged** on the well-posed scenes (room, pipes, trees, real): %zu of %zu runs (bar: "
      "all); of those whose verdict is ok: %s. Not converged: %s.\n",
      wp.size() - not_conv.size(),
      wp.size(),
      among_ok([](const Row& r) { return Field(r, "converged") == 1.0; }).c_str(),
      list(not_conv, 40).c_str());
  std::vector<std::string> disagree;
  for (const Row* r : wp)
    if (Field(*r, "starts_agreed") != Field(*r, "starts_total"))
      disagree.push_back(Cell(*r) + " " + r->at("starts_agreed") + "/" + r->at("starts_total"));
  std::printf(
      "- **starts agreed** (all of them) on the well-posed scenes: %zu of %zu runs (bar: all); of "
      "those whose verdict is ok: %s. Disagreeing: %s.\n",
      wp.size() - disagree.size(),
      wp.size(),
      among_ok([](const Row& r) {
        return Field(r, "starts_agreed") == Field(r, "starts_total");
      }).c_str(),
      list(disagree, 40).c_str());
  // Sigma honesty over every run and parameter with a finite sigma.
  std::vector<double> z, zall;
  std::vector<std::string> beyond, held_beyond;
  int held = 0;
  for (const Row* r : all_ok)
    for (int i = 0; i < 4; ++i) {
      bool unconstrained = false;
      const double zi = ZOf(*r, i, &unconstrained);
      const double zraw = Field(*r, kZ[i]);
      if (std::isfinite(zraw)) zall.push_back(zraw);
      held += unconstrained;
      if (unconstrained && zraw > kZMaxBar)
        held_beyond.push_back(Cell(*r) + " " + std::string(kZ[i] + 2) + " " + Num(zraw, 3));
      if (!std::isfinite(zi)) continue;
      z.push_back(zi);
      if (zi > kZMaxBar)
        beyond.push_back(Cell(*r) + " " + std::string(kZ[i] + 2) + " " + Num(zi, 3));
    }
  std::vector<double> zwp;
  for (const Row* r : wp)
    for (int i = 0; i < 4; ++i)
      if (std::isfinite(ZOf(*r, i))) zwp.push_back(ZOf(*r, i));
  std::printf(
      "- **|error| / sigma** over all %zu (run, parameter) pairs with a finite sigma and a verdict "
      "other than unconstrained: 95th percentile %.2f (bar: <= %.0f), max %.1f, %zu beyond %.0f "
      "sigma (bar: none); on the well-posed scenes only: 95th percentile %.2f over %zu. Beyond 3 "
      "sigma: %s. (%d parameters were called unconstrained and held at the initial guess; counting "
      "them too, the 95th percentile is %.2f and %zu more are beyond 3 sigma: %s.)\n",
      z.size(),
      Quantile(z, 0.95),
      kZ95Bar,
      z.empty() ? kNaN : *std::max_element(z.begin(), z.end()),
      beyond.size(),
      kZMaxBar,
      Quantile(zwp, 0.95),
      zwp.size(),
      list(beyond, 40).c_str(),
      held,
      Quantile(zall, 0.95),
      held_beyond.size(),
      list(held_beyond).c_str());
  // x/y on well-posed 500k scenes.
  std::vector<std::string> xy_miss;
  std::size_t xy_runs = 0;
  double xy_max = 0.0;
  for (const Row* r : wp) {
    if (Field(*r, "points") < 500000) continue;
    ++xy_runs;
    const double m = std::max(std::abs(Field(*r, "err_x_mm")), std::abs(Field(*r, "err_y_mm")));
    xy_max = std::max(xy_max, m);
    if (m > kTranslationBarMm) xy_miss.push_back(Cell(*r) + " " + Num(m, 3) + " mm");
  }
  std::printf(
      "- **x/y within %.1f mm** on the well-posed scenes with 500k points: %zu of %zu runs, the "
      "worst %.3f mm. Beyond: %s.\n",
      kTranslationBarMm,
      xy_runs - xy_miss.size(),
      xy_runs,
      xy_max,
      list(xy_miss, 20).c_str());
  // Roll/pitch on rough 100k rooms (room and the real-scan room).
  for (const char* cond : {"rough100k", "rough100k1turn"}) {
    std::vector<std::string> rp_miss;
    std::size_t rp_runs = 0;
    double rp_max = 0.0;
    for (const Row* r : all_ok) {
      if (r->at("condition") != cond || (r->at("scene") != "room" && r->at("scene") != "real"))
        continue;
      ++rp_runs;
      const double m =
          std::max(std::abs(Field(*r, "err_roll_deg")), std::abs(Field(*r, "err_pitch_deg")));
      rp_max = std::max(rp_max, m);
      if (m > kRotationBarDeg) rp_miss.push_back(Cell(*r) + " " + Num(m, 3) + " deg");
    }
    std::printf(
        "- **roll/pitch within %.2f deg** on rough 100k rooms (%s on room and real): %zu of %zu "
        "runs, the worst %.4f deg. Beyond: %s.\n",
        kRotationBarDeg,
        cond,
        rp_runs - rp_miss.size(),
        rp_runs,
        rp_max,
        list(rp_miss).c_str());
  }
  // Runtime of 500k-point runs.
  std::vector<double> secs;
  std::size_t slow = 0;
  for (const Row* r : all_ok) {
    if (Field(*r, "points") < 500000) continue;
    secs.push_back(Field(*r, "runtime_s"));
    slow += secs.back() > kRuntimeBarS;
  }
  std::printf(
      "- **runtime** (Calibrate() wall time, scan in memory) of the 500k-point runs: median %.2f "
      "s, 90th percentile %.2f s, max %.2f s; %zu of %zu above %.1f s (bar: about %.1f s from "
      "files).\n",
      Quantile(secs, 0.5),
      Quantile(secs, 0.9),
      secs.empty() ? kNaN : *std::max_element(secs.begin(), secs.end()),
      slow,
      secs.size(),
      kRuntimeBarS,
      kRuntimeBarS);
  // Passes: how often the first / final level stopped at its limit.
  int at_limit_first = 0, at_limit_last = 0, counted = 0;
  for (const Row* r : all_ok) {
    const auto split = [](const std::string& text) {
      std::vector<int> v;
      std::stringstream ss(text);
      std::string f;
      while (std::getline(ss, f, '/')) v.push_back(std::atoi(f.c_str()));
      return v;
    };
    const std::vector<int> p = split(r->at("passes_per_level")), l = split(r->at("level_limits"));
    if (p.empty() || p.size() != l.size()) continue;
    ++counted;
    at_limit_first += p.front() >= l.front();
    at_limit_last += p.back() >= l.back();
  }
  std::printf(
      "- **passes**: the first level ran to its pass limit in %d of %d runs, the final level in "
      "%d of %d.\n",
      at_limit_first,
      counted,
      at_limit_last,
      counted);
}

void PrintTables(const std::vector<Row>& rows, const std::vector<Condition>& conditions) {
  std::printf("## Per condition (every scene and seed)\n\n");
  PrintSummaryHeader("condition");
  std::vector<std::string> order;
  for (const Condition& c : conditions) order.push_back(c.name);
  for (const Row& r : rows)
    if (std::find(order.begin(), order.end(), r.at("condition")) == order.end())
      order.push_back(r.at("condition"));
  for (const std::string& name : order) {
    std::vector<const Row*> sel;
    for (const Row& r : rows)
      if (r.at("condition") == name) sel.push_back(&r);
    if (!sel.empty()) PrintSummary(name, Summarize(sel));
  }
  std::printf("\n## Per condition and scene\n\n");
  PrintSummaryHeader("condition / scene");
  for (const std::string& name : order) {
    std::vector<std::string> scenes;
    for (const Row& r : rows)
      if (r.at("condition") == name &&
          std::find(scenes.begin(), scenes.end(), r.at("scene")) == scenes.end())
        scenes.push_back(r.at("scene"));
    for (const std::string& scene : scenes) {
      std::vector<const Row*> sel;
      for (const Row& r : rows)
        if (r.at("condition") == name && r.at("scene") == scene) sel.push_back(&r);
      PrintSummary(name + " / " + scene, Summarize(sel));
    }
  }
  std::printf("\n## Conditions\n\n");
  for (const Condition& c : conditions)
    std::printf("- `%s`: %s%s\n",
                c.name.c_str(),
                c.description.c_str(),
                c.room_only ? " (room scene only)" : "");
  PrintBars(rows);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"limo adverse-condition matrix (issue 15): conditions x scenes x seeds"};
  int seeds = 3;
  std::vector<std::string> scenes = {"room", "pipes", "trees", "real", "corridor"};
  std::vector<std::string> names;
  std::string real_scan = std::string(LIMO_DATA_DIR) + "/real/pjlab_factory_room_pandar64_1.pcd";
  std::string csv, from_csv, config_path;
  bool append = false, list = false;
  app.add_option("--seeds", seeds, "seeds per condition and scene (101, 102, ...)")
      ->capture_default_str();
  app.add_option("--scenes", scenes, "scene kinds")->capture_default_str();
  app.add_option("--conditions", names, "named conditions (default: all; --list shows them)");
  app.add_option("--real-scan", real_scan, "scan of the 'real' scene")->capture_default_str();
  app.add_option("--csv", csv, "write every run to this CSV (flushed per run)");
  app.add_flag("--append", append, "append to --csv and skip the runs already in it");
  app.add_option("--from-csv", from_csv, "no runs: tabulate this CSV");
  app.add_flag("--list", list, "list the conditions and exit");
  app.add_option("--config", config_path, "calibration config YAML (default: the default method)");
  CLI11_PARSE(app, argc, argv);
  const limo::CalibrationConfig config =
      config_path.empty() ? limo::CalibrationConfig{} : limo::LoadConfig(config_path);

  const std::vector<Condition> all = AllConditions();
  if (list) {
    for (const Condition& c : all) std::printf("%-14s %s\n", c.name.c_str(), c.description.c_str());
    return 0;
  }
  std::vector<Condition> conditions;
  if (!limo::bench::SelectConditions(names, &conditions)) {
    std::fprintf(stderr, "unknown condition in --conditions (see --list)\n");
    return 2;
  }
  std::vector<Row> rows;
  if (!from_csv.empty()) {
    rows = ReadCsv(from_csv);
    PrintTables(rows, all);
    return 0;
  }
  std::ofstream out;
  if (!csv.empty()) {
    std::ifstream probe(csv);
    const bool exists = probe.good() && probe.peek() != std::ifstream::traits_type::eof();
    if (append && exists) rows = ReadCsv(csv);
    out.open(csv, append ? std::ios::app : std::ios::trunc);
    if (!(append && exists)) WriteCsvHeader(out);
  }
  for (const Condition& c : conditions) {
    for (const std::string& scene : scenes) {
      if (c.room_only && scene != "room") continue;
      for (int s = 0; s < seeds; ++s) {
        const std::string seed = std::to_string(101 + s);
        if (std::any_of(rows.begin(), rows.end(), [&](const Row& r) {
              return r.at("condition") == c.name && r.at("scene") == scene && r.at("seed") == seed;
            }))
          continue;
        const Row row = Run(c, scene, s, real_scan, config);
        std::fprintf(stderr,
                     "%s %s %s: roll %s pitch %s deg x %s y %s mm z %s %s %s %s conv %s starts "
                     "%s/%s passes %s %s s %s\n",
                     c.name.c_str(),
                     scene.c_str(),
                     seed.c_str(),
                     row.count("err_roll_deg") ? row.at("err_roll_deg").c_str() : "-",
                     row.count("err_pitch_deg") ? row.at("err_pitch_deg").c_str() : "-",
                     row.count("err_x_mm") ? row.at("err_x_mm").c_str() : "-",
                     row.count("err_y_mm") ? row.at("err_y_mm").c_str() : "-",
                     row.count("z_roll") ? row.at("z_roll").c_str() : "-",
                     row.count("z_pitch") ? row.at("z_pitch").c_str() : "-",
                     row.count("z_x") ? row.at("z_x").c_str() : "-",
                     row.count("z_y") ? row.at("z_y").c_str() : "-",
                     row.count("converged") ? row.at("converged").c_str() : "-",
                     row.count("starts_agreed") ? row.at("starts_agreed").c_str() : "-",
                     row.count("starts_total") ? row.at("starts_total").c_str() : "-",
                     row.count("passes_per_level") ? row.at("passes_per_level").c_str() : "-",
                     row.count("runtime_s") ? row.at("runtime_s").c_str() : "-",
                     row.count("error") ? row.at("error").c_str() : "");
        if (out.is_open()) WriteCsvRow(out, row);
        rows.push_back(row);
      }
    }
  }
  PrintTables(rows, all);
  return 0;
}
