// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <thread>

#include "limo/core/enum_names.hpp"
#include "limo/core/error.hpp"
#include "limo/core/units.hpp"
#include "limo/io/files.hpp"
#include "report/calibration_plot.hpp"
#include "report/png.hpp"
#include "report/svg.hpp"

namespace limo {
namespace {

using detail::Axis;
using detail::ColorMap;
using detail::Escape;
using detail::Fixed;
using detail::HeatMap;
using detail::LegendEntry;
using detail::Plot;
using detail::Rgb;
using detail::Sci;
using detail::SeriesColor;

const Rgb kGrey{120, 120, 120};
const Rgb kBlack{0, 0, 0};

std::string Int(std::size_t v) { return std::to_string(v); }

/// Wraps an angle difference in degrees into [-180, 180).
double WrapDeg(double d) {
  if (!std::isfinite(d)) return d;
  d = std::fmod(d + 180.0, 360.0);
  if (d < 0) d += 360.0;
  return d - 180.0;
}

/// The q-quantile (0..1) of `v` (copied; deterministic), NaN when empty.
double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  const std::size_t k = std::min(
      v.size() - 1, static_cast<std::size_t>(std::floor(q * static_cast<double>(v.size() - 1))));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

std::string Cell(const std::string& text, const char* cls = nullptr) {
  return std::string("<td") + (cls ? std::string(" class=\"") + cls + "\"" : std::string()) + ">" +
         Escape(text) + "</td>";
}

std::string Head(const std::string& text) { return "<th>" + Escape(text) + "</th>"; }

std::string Figure(const std::string& content, const std::string& caption) {
  return "<figure>\n" + content + "<figcaption>" + Escape(caption) + "</figcaption>\n</figure>\n";
}

// ---------------------------------------------------------------------------------------------
// 1. Header

std::string RenderHeader(const ReportInput& in) {
  std::string s = "<header>\n<h1>" + Escape(in.title) + "</h1>\n";
  std::string rows;
  auto row = [&rows](const char* name, const std::string& value, bool code) {
    if (value.empty()) return;
    rows += "<tr><th>" + std::string(name) + "</th><td>" + (code ? "<code>" : "") + Escape(value) +
            (code ? "</code>" : "") + "</td></tr>\n";
  };
  row("source", in.source, false);
  row("command", in.command, true);
  row("machine", in.machine, false);
  row("date", in.date, false);
  if (!rows.empty()) s += "<table class=\"meta\">\n" + rows + "</table>\n";
  s += "</header>\n";
  return s;
}

// ---------------------------------------------------------------------------------------------
// 2. The result

struct Badge {
  std::string text;  // "ok", "weak", "unconstrained/degenerate", "unknown"
  std::string css;   // badge class
};

Badge ObservabilityBadge(const Uncertainty& u) {
  if (u.verdict.empty()) return {"unknown", "unknown"};
  bool weak = false, bad = false;
  for (const ParameterVerdict v : u.verdict) {
    bad = bad || v == ParameterVerdict::kUnconstrained;
    weak = weak || v == ParameterVerdict::kWeak;
  }
  if (bad) return {"unconstrained/degenerate", "bad"};
  if (weak) return {"weak", "weak"};
  return {"ok", "ok"};
}

constexpr std::pair<const char*, ParameterVerdict> kVerdictClasses[] = {
    {"v-ok", ParameterVerdict::kOk},
    {"v-weak", ParameterVerdict::kWeak},
    {"v-bad", ParameterVerdict::kUnconstrained},
};

const char* VerdictClass(ParameterVerdict v) {
  return detail::NameOf(kVerdictClasses, v, "v-unknown");
}

/// One row of the result table: how to read the parameter from a rig and its 1-sigma.
struct ParamRow {
  const char* name;
  const char* unit;
  const char* key;     // ToString of its Parameter; "" for the gauges
  double sigma_scale;  // Uncertainty units -> displayed units
  int decimals;
  bool angle;
  bool held;  // gauge: kept at its initial value
  double (*get)(const Rig&);
  double initial = 0.0, calibrated = 0.0, truth = 0.0;
};

/// The rows of the result table: the parameters read from the initial, calibrated and true rigs
/// (the time offset only when it was estimated).
std::vector<ParamRow> ResultRows(const ReportInput& in, bool time_offset_estimated) {
  // clang-format off
  const ParamRow specs[] = {
      {"roll", "deg", "roll_deg", 1.0, 4, true, false,
       [](const Rig& g) { return g.extrinsic.roll_rad * kRadToDeg; }},
      {"pitch", "deg", "pitch_deg", 1.0, 4, true, false,
       [](const Rig& g) { return g.extrinsic.pitch_rad * kRadToDeg; }},
      {"yaw", "deg", "", 1.0, 4, true, true,
       [](const Rig& g) { return g.extrinsic.yaw_rad * kRadToDeg; }},
      {"x", "mm", "x_m", 1e3, 2, false, false,
       [](const Rig& g) { return g.extrinsic.translation.x() * 1e3; }},
      {"y", "mm", "y_m", 1e3, 2, false, false,
       [](const Rig& g) { return g.extrinsic.translation.y() * 1e3; }},
      {"z", "mm", "", 1e3, 2, false, true,
       [](const Rig& g) { return g.extrinsic.translation.z() * 1e3; }},
      {"time offset", "ms", "time_offset_s", 1e3, 3, false, false,
       [](const Rig& g) { return g.motor.time_offset_s * 1e3; }},
  };
  // clang-format on
  std::vector<ParamRow> rows;
  for (const ParamRow& spec : specs) {
    if (std::string(spec.key) == "time_offset_s" && !time_offset_estimated) continue;
    ParamRow p = spec;
    p.initial = p.get(in.initial);
    p.calibrated = p.get(in.calibrated);
    p.truth = in.truth ? p.get(*in.truth) : 0.0;
    rows.push_back(p);
  }
  return rows;
}

/// The observability and convergence badges.
std::string ResultBadges(const CalibrationResult& r) {
  const Badge v = ObservabilityBadge(r.uncertainty);
  return "<p>Observability: <span class=\"badge " + v.css + "\">" + Escape(v.text) + "</span> " +
         (r.converged ? "<span class=\"badge ok\">converged</span>"
                      : "<span class=\"badge weak\">not converged</span>") +
         "</p>\n";
}

/// The head row of the result table: the uncertainty's columns with a result, the truth's
/// with a truth.
std::string ResultHead(bool has_result, bool has_truth) {
  std::string s =
      "<tr>" + Head("parameter") + Head("initial") + Head("calibrated") + Head("change");
  if (has_result) s += Head("1-sigma") + Head("observability");
  if (has_truth) s += Head("truth") + Head("error initial") + Head("error calibrated");
  return s + "</tr>\n";
}

/// The initial, calibrated and change cells of a parameter (a gauge: held).
std::string EstimateCells(const ParamRow& p) {
  std::string s = Cell(Fixed(p.initial, p.decimals), "num");
  if (p.held)
    return s + Cell(Fixed(p.calibrated, p.decimals) + " (held)", "num") + Cell("gauge", "note");
  const double change = p.angle ? WrapDeg(p.calibrated - p.initial) : p.calibrated - p.initial;
  return s + Cell(Fixed(p.calibrated, p.decimals), "num") + Cell(Fixed(change, p.decimals), "num");
}

/// The 1-sigma and observability cells of a parameter.
std::string UncertaintyCells(const ParamRow& p, const Uncertainty& u) {
  Parameter param{};
  const int found = FromString(p.key, &param) ? u.Find(param) : -1;
  if (p.held || found < 0)
    return Cell(p.held ? "held (not observable)" : "", "note") + Cell("", "note");
  const std::size_t i = static_cast<std::size_t>(found);
  const double sd = i < u.stddev.size() ? u.stddev[i] * p.sigma_scale : std::nan("");
  if (i >= u.verdict.size()) return Cell(Fixed(sd, p.decimals), "num") + Cell("n/a", "v-unknown");
  const ParameterVerdict v = u.verdict[i];
  return Cell(Fixed(sd, p.decimals), "num") + Cell(ToString(v), VerdictClass(v));
}

/// The truth columns of a parameter: the true value and the initial and calibrated errors.
std::string TruthCells(const ParamRow& p) {
  const std::string truth = Cell(Fixed(p.truth, p.decimals), "num");
  if (p.held) return truth + Cell("gauge", "note") + Cell("gauge", "note");
  auto err = [&p](double v) { return p.angle ? WrapDeg(v - p.truth) : v - p.truth; };
  return truth + Cell(Fixed(err(p.initial), p.decimals), "num") +
         Cell(Fixed(err(p.calibrated), p.decimals), "num");
}

/// The result table: a row per parameter.
std::string ResultTable(const std::vector<ParamRow>& rows,
                        const CalibrationResult* r,
                        bool has_truth) {
  std::string s = "<table class=\"result\">\n" + ResultHead(r != nullptr, has_truth);
  for (const ParamRow& p : rows) {
    s +=
        "<tr><th>" + Escape(std::string(p.name) + " [" + p.unit + "]") + "</th>" + EstimateCells(p);
    if (r) s += UncertaintyCells(p, r->uncertainty);
    if (has_truth) s += TruthCells(p);
    s += "</tr>\n";
  }
  return s + "</table>\n";
}

/// The note under the table: the gauges, and the time offset when it was not estimated.
std::string GaugeNote(const ReportInput& in, bool time_offset_estimated) {
  const CalibrationResult* r = in.result;
  std::string s =
      "<p class=\"note\">yaw and z are gauge freedoms of a single-axis spin: they keep their "
      "initial values.";
  if (!time_offset_estimated) {
    s +=
        " Time offset held at " + Escape(Fixed(in.calibrated.motor.time_offset_s * 1e3, 3)) + " ms";
    if (r && !r->time_offset_note.empty()) s += " (" + Escape(r->time_offset_note) + ")";
    s += ".";
  } else if (!r->time_offset_note.empty()) {
    s += " Time offset: " + Escape(r->time_offset_note) + ".";
  }
  return s + "</p>\n";
}

std::string WarningList(const CalibrationResult& r) {
  if (r.warnings.empty()) return "";
  std::string s = "<h3>Warnings</h3>\n<ul class=\"warnings\">\n";
  for (const auto& w : r.warnings) s += "<li>" + Escape(w) + "</li>\n";
  return s + "</ul>\n";
}

/// The run summary: points, primitives, costs, iterations, runtime.
std::string RunSummary(const CalibrationResult& r) {
  std::string s = "<h3>Run</h3>\n<table class=\"summary\">\n";
  auto kv = [&s](const std::string& k, const std::string& v) {
    s += "<tr><th>" + Escape(k) + "</th>" + Cell(v, "num") + "</tr>\n";
  };
  kv("points (input / used)", Int(r.input_points) + " / " + Int(r.used_points));
  kv("dropped (range / no encoder / speed)",
     Int(r.dropped_range) + " / " + Int(r.dropped_no_encoder) + " / " + Int(r.dropped_speed));
  kv("kernels / planes / selected / residuals (final pass)",
     Int(r.kernels) + " / " + Int(r.planes) + " / " + Int(r.selected) + " / " + Int(r.residuals));
  kv("cost (final level: start / end)", Sci(r.initial_cost, 4) + " / " + Sci(r.final_cost, 4));
  kv("outer iterations / solver iterations",
     std::to_string(r.outer_iterations) + " / " + std::to_string(r.solver_iterations));
  if (r.uncertainty.condition_number > 0.0) {
    kv("condition number (normalised information)", Sci(r.uncertainty.condition_number, 3));
  }
  kv("runtime [s]", Fixed(r.runtime_s, 3));
  return s + "</table>\n";
}

/// A row per outer pass: its level, primitives, costs and estimate.
std::string PassTable(const std::vector<PassReport>& passes) {
  if (passes.empty()) return "";
  std::string s = "<h3>Passes</h3>\n<table class=\"passes\">\n<tr>" + Head("pass") + Head("level") +
                  Head("voxel [m]") + Head("points") + Head("kernels") + Head("planes") +
                  Head("selected") + Head("bins") + Head("residuals") + Head("cost before") +
                  Head("cost after") + Head("iterations") + Head("roll [deg]") +
                  Head("pitch [deg]") + Head("x [mm]") + Head("y [mm]") + Head("time [s]") +
                  "</tr>\n";
  for (std::size_t i = 0; i < passes.size(); ++i) {
    const PassReport& p = passes[i];
    s += "<tr>" + Cell(Int(i + 1), "num") + Cell(std::to_string(p.level), "num") +
         Cell(Fixed(p.voxel_size_m, 2), "num") + Cell(Int(p.points), "num") +
         Cell(Int(p.kernels), "num") + Cell(Int(p.planes), "num") + Cell(Int(p.selected), "num") +
         Cell(Int(p.occupied_bins), "num") + Cell(Int(p.residuals), "num") +
         Cell(Sci(p.cost_before, 4), "num") + Cell(Sci(p.cost_after, 4), "num") +
         Cell(std::to_string(p.solver_iterations), "num") +
         Cell(Fixed(p.estimate.roll_rad * kRadToDeg, 4), "num") +
         Cell(Fixed(p.estimate.pitch_rad * kRadToDeg, 4), "num") +
         Cell(Fixed(p.estimate.translation.x() * 1e3, 2), "num") +
         Cell(Fixed(p.estimate.translation.y() * 1e3, 2), "num") +
         Cell(Fixed(p.seconds, 3), "num") + "</tr>\n";
  }
  return s + "</table>\n";
}

std::string TimingTable(const std::vector<StageTiming>& timings) {
  if (timings.empty()) return "";
  std::string s = "<h3>Stage timings</h3>\n<table class=\"timings\">\n<tr>" + Head("stage") +
                  Head("time [s]") + "</tr>\n";
  for (const auto& t : timings)
    s += "<tr>" + Cell(t.name) + Cell(Fixed(t.seconds, 3), "num") + "</tr>\n";
  return s + "</table>\n";
}

/// The result section: badges, the table, the gauge note, then (with a result) the warnings, the
/// run summary, the passes and the stage timings.
std::string RenderResult(const ReportInput& in) {
  const CalibrationResult* r = in.result;
  const bool dt = r && r->time_offset_estimated;
  std::string s = "<section id=\"result\">\n<h2>Result</h2>\n";
  if (r) s += ResultBadges(*r);
  s += ResultTable(ResultRows(in, dt), r, in.truth.has_value());
  s += GaugeNote(in, dt);
  if (!r) return s + "</section>\n";
  return s + WarningList(*r) + RunSummary(*r) + PassTable(r->passes) + TimingTable(r->timings) +
         "</section>\n";
}

// ---------------------------------------------------------------------------------------------
// 3. Cloud views

constexpr int kRasterSize = 600;

struct Range2 {
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
};

bool Finite(const Eigen::Vector3f& p) { return p.allFinite(); }

/// Robust 1st-99th percentile box (5% margin) of a cloud: x, y, z.
void RobustBox(const CloudSample& c, double lo[3], double hi[3]) {
  std::vector<double> v[3];
  for (const auto& p : c.points) {
    if (!Finite(p)) continue;
    for (int k = 0; k < 3; ++k) v[k].push_back(p[k]);
  }
  for (int k = 0; k < 3; ++k) {
    double a = Quantile(v[k], 0.01), b = Quantile(v[k], 0.99);
    if (!std::isfinite(a) || !std::isfinite(b)) a = -1.0, b = 1.0;
    if (b - a < 0.1) {
      const double m = 0.5 * (a + b);
      a = m - 0.05;
      b = m + 0.05;
    }
    const double pad = 0.05 * (b - a);
    lo[k] = a - pad;
    hi[k] = b + pad;
  }
}

/// Rasterizes one view of a cloud into a palette PNG: value per pixel is the mean (height) or
/// the circular mean (motor angle) of its points; empty pixels are transparent.
std::string RasterizeCloud(const CloudSample& c,
                           bool side,
                           const Range2& r,
                           int w,
                           int h,
                           bool by_angle,
                           double zlo,
                           double zhi) {
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  std::vector<double> sum(n, 0.0), sum_sin(n, 0.0);
  std::vector<std::uint32_t> count(n, 0);
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const Eigen::Vector3f& p = c.points[i];
    if (!Finite(p)) continue;
    const double u = p.x(), v = side ? p.z() : p.y();
    const double fx = (u - r.x0) / (r.x1 - r.x0), fy = (r.y1 - v) / (r.y1 - r.y0);
    if (!(fx >= 0.0 && fx < 1.0 && fy >= 0.0 && fy < 1.0)) continue;
    const std::size_t px = std::min<std::size_t>(static_cast<std::size_t>(fx * w), w - 1);
    const std::size_t py = std::min<std::size_t>(static_cast<std::size_t>(fy * h), h - 1);
    const std::size_t k = py * static_cast<std::size_t>(w) + px;
    if (by_angle) {
      const double a = i < c.motor_angle.size() ? c.motor_angle[i] : 0.0;
      if (!std::isfinite(a)) continue;
      sum[k] += std::cos(a);
      sum_sin[k] += std::sin(a);
    } else {
      sum[k] += p.z();
    }
    ++count[k];
  }
  // Palette: 0 transparent, 1..254 the colour map.
  constexpr int kLevels = 254;
  std::vector<detail::PaletteEntry> palette(1 + kLevels);
  palette[0] = {255, 255, 255, 0};
  for (int i = 0; i < kLevels; ++i) {
    const Rgb col =
        detail::MapColor(by_angle ? ColorMap::kCyclic : ColorMap::kViridis, (i + 0.5) / kLevels);
    palette[1 + i] = {col.r, col.g, col.b, 255};
  }
  std::vector<std::uint8_t> idx(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    if (count[k] == 0) continue;
    double t;
    if (by_angle) {
      double a = std::atan2(sum_sin[k], sum[k]);
      if (a < 0) a += kTwoPi;
      t = a / kTwoPi;
    } else {
      t = (sum[k] / count[k] - zlo) / (zhi - zlo);
    }
    t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
    idx[k] = static_cast<std::uint8_t>(1 + std::min(kLevels - 1, static_cast<int>(t * kLevels)));
  }
  return detail::PngDataUri(detail::EncodePngIndexed(w, h, idx, palette));
}

std::string RenderCloudView(const CloudSample& c,
                            const std::string& id,
                            bool side,
                            const Range2& r,
                            int h_px,
                            double zlo,
                            double zhi,
                            bool with_angle,
                            const std::string& title) {
  Plot p(id, 60 + kRasterSize + 100, 34 + h_px + 46);
  p.margin_left = 60;
  p.margin_right = 100;
  p.margin_top = 34;
  p.margin_bottom = 46;
  p.title = title;
  p.x.lo = r.x0;
  p.x.hi = r.x1;
  p.x.label = "x [m]";
  p.y.lo = r.y0;
  p.y.hi = r.y1;
  p.y.label = side ? "z [m]" : "y [m]";
  p.x.target_ticks = 8;
  p.y.target_ticks = side ? std::max(3, h_px / 75) : 8;
  const std::string cls_h = with_angle ? "by-height" : "";
  p.Image(RasterizeCloud(c, side, r, kRasterSize, h_px, false, zlo, zhi),
          r.x0,
          r.x1,
          r.y0,
          r.y1,
          cls_h);
  p.ColorBar(zlo, zhi, false, ColorMap::kViridis, "height z [m]", cls_h);
  if (with_angle) {
    p.Image(RasterizeCloud(c, side, r, kRasterSize, h_px, true, zlo, zhi),
            r.x0,
            r.x1,
            r.y0,
            r.y1,
            "by-angle");
    p.ColorBar(0.0, 360.0, false, ColorMap::kCyclic, "motor angle [deg]", "by-angle");
  }
  return p.Render();
}

std::string RenderClouds(const ReportInput& in) {
  const bool have_before = !in.before.points.empty(), have_after = !in.after.points.empty();
  if (!have_before && !have_after) return "";
  const CloudSample& ref = have_after ? in.after : in.before;
  double lo[3], hi[3];
  RobustBox(ref, lo, hi);
  // Top view: a square with equal scales; side view: the same x range.
  double sx = hi[0] - lo[0], sy = hi[1] - lo[1];
  const double span = std::max(sx, sy);
  const double cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
  Range2 top{cx - 0.5 * span, cx + 0.5 * span, cy - 0.5 * span, cy + 0.5 * span};
  Range2 side{top.x0, top.x1, lo[2], hi[2]};
  const int side_h = std::clamp(
      static_cast<int>(std::lround(kRasterSize * (hi[2] - lo[2]) / span)), 200, kRasterSize);
  std::vector<double> zs;
  for (const auto& p : ref.points) {
    if (Finite(p)) zs.push_back(p.z());
  }
  const double zlo = Quantile(zs, 0.01), zhi = Quantile(zs, 0.99);
  const double z0 = std::isfinite(zlo) ? zlo : lo[2];
  const double z1 = std::isfinite(zhi) && zhi > z0 ? zhi : z0 + 1.0;
  auto angles_ok = [](const CloudSample& c) {
    return !c.points.empty() && c.motor_angle.size() == c.points.size();
  };
  const bool with_angle =
      (!have_before || angles_ok(in.before)) && (!have_after || angles_ok(in.after));

  std::string s = "<section id=\"clouds\">\n<h2>Assembled cloud: before and after</h2>\n";
  s += "<p>The same points assembled with the initial rig (before) and the calibrated rig "
       "(after); a wrong rig doubles walls. Both use the same axis ranges (1st-99th percentile of "
       "the " +
       std::string(have_after ? "after" : "before") + " cloud).</p>\n";
  if (with_angle) {
    s += "<input type=\"radio\" name=\"cloud-colour\" id=\"colour-height\" checked>"
         "<label for=\"colour-height\">colour by height z</label>\n"
         "<input type=\"radio\" name=\"cloud-colour\" id=\"colour-angle\">"
         "<label for=\"colour-angle\">colour by motor angle</label>\n";
  }
  s += "<div class=\"clouds\">\n";
  struct Item {
    const CloudSample* c;
    const char* which;
  };
  std::vector<Item> items;
  if (have_before) items.push_back({&in.before, "before"});
  if (have_after) items.push_back({&in.after, "after"});
  for (const bool is_side : {false, true}) {
    s += "<div class=\"row\">\n";
    for (const Item& it : items) {
      const std::string id = std::string(is_side ? "cloud-side-" : "cloud-top-") + it.which;
      const std::string title = std::string(is_side ? "Side view (x-z), " : "Top view (x-y), ") +
                                it.which + " (" + Int(it.c->points.size()) + " points)";
      s += Figure(RenderCloudView(*it.c,
                                  id,
                                  is_side,
                                  is_side ? side : top,
                                  is_side ? side_h : kRasterSize,
                                  z0,
                                  z1,
                                  with_angle,
                                  title),
                  title);
    }
    s += "</div>\n";
  }
  s += "</div>\n</section>\n";
  return s;
}

// A joint calibration: what each recording contributes (its share of the information per
// parameter, the 1-sigma and verdict it would give alone) and its clouds from above.
std::string RenderRecordings(const ReportInput& in) {
  const CalibrationResult* r = in.result;
  if (!r || r->recordings.size() < 2) return "";
  const Uncertainty& u = r->uncertainty;
  std::string s = "<section id=\"recordings\">\n<h2>Recordings</h2>\n";
  s += "<p>" + Int(r->recordings.size()) +
       " recordings of the rig calibrated jointly: one extrinsic and one time offset for all, "
       "each recording with its own scene. Per parameter: the recording's share of the joint "
       "information (the diagonal of eq. 12's J<sup>T</sup>J; the shares sum to 100 %) and the "
       "1-sigma it would give alone, with its verdict alone.</p>\n";
  s += "<table class=\"recordings\">\n<tr>" + Head("recording") + Head("points used") +
       Head("motor travel [deg]") + Head("planes") + Head("residuals");
  for (const Parameter p : u.parameters) s += Head(ToString(p));
  s += "</tr>\n";
  for (const RecordingReport& rec : r->recordings) {
    s += "<tr>" + Cell(rec.name) + Cell(Int(rec.used_points), "num") +
         Cell(Fixed(rec.rotation_deg, 0), "num") + Cell(Int(rec.planes), "num") +
         Cell(Int(rec.residuals), "num");
    for (std::size_t i = 0; i < u.parameters.size(); ++i) {
      if (i >= rec.information_share.size() || i >= rec.stddev_alone.size()) {
        s += Cell("n/a");
        continue;
      }
      const double sd = rec.stddev_alone[i];
      const bool angle = i < 2;
      const std::string sigma =
          std::isfinite(sd)
              ? (angle ? Fixed(sd, 4) + " deg" : Fixed(sd * 1e3, 3) + (i < 4 ? " mm" : " ms"))
              : "inf";
      s += Cell(Fixed(100.0 * rec.information_share[i], 0) + " %, alone " + sigma + " (" +
                    ToString(rec.verdict_alone[i]) + ")",
                "num");
    }
    s += "</tr>\n";
  }
  s += "</table>\n";
  // Each recording's cloud from above, before and after, on its own axes.
  for (std::size_t i = 0; i < in.recordings.size(); ++i) {
    const RecordingClouds& rc = in.recordings[i];
    if (rc.after.points.empty()) continue;
    double lo[3], hi[3];
    RobustBox(rc.after, lo, hi);
    const double span = std::max(hi[0] - lo[0], hi[1] - lo[1]);
    const double cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
    const Range2 top{cx - 0.5 * span, cx + 0.5 * span, cy - 0.5 * span, cy + 0.5 * span};
    std::vector<double> zs;
    for (const auto& p : rc.after.points)
      if (Finite(p)) zs.push_back(p.z());
    const double zlo = Quantile(zs, 0.01), zhi = Quantile(zs, 0.99);
    const double z0 = std::isfinite(zlo) ? zlo : lo[2];
    const double z1 = std::isfinite(zhi) && zhi > z0 ? zhi : z0 + 1.0;
    s += "<h3>" + Escape(rc.name) + "</h3>\n<div class=\"clouds\"><div class=\"row\">\n";
    for (const auto& [cloud, which] :
         {std::pair<const CloudSample*, const char*>{&rc.before, "before"}, {&rc.after, "after"}}) {
      if (cloud->points.empty()) continue;
      const std::string id = "recording-" + Int(i + 1) + "-top-" + which;
      const std::string title =
          std::string("Top view (x-y), ") + which + " (" + Int(cloud->points.size()) + " points)";
      s +=
          Figure(RenderCloudView(*cloud, id, false, top, kRasterSize, z0, z1, false, title), title);
    }
    s += "</div></div>\n";
  }
  return s + "</section>\n";
}

// ---------------------------------------------------------------------------------------------
// 4. Plane-fitting error

std::string RenderPlaneError(const ReportInput& in) {
  const auto& ev = in.evaluation;
  if (ev.empty()) return "";
  std::size_t nregions = 0;
  for (const auto& e : ev) nregions = std::max(nregions, e.regions.size());
  std::vector<std::string> names(nregions);
  for (std::size_t c = 0; c < nregions; ++c) {
    for (const auto& e : ev) {
      if (c < e.regions.size()) {
        names[c] = e.regions[c].name;
        break;
      }
    }
  }
  std::string s = "<section id=\"plane-error\">\n<h2>Plane-fitting error</h2>\n";
  s += "<p>Mean squared distance of each region's points to their least-squares plane, the same "
       "points for every rig.</p>\n";
  if (nregions > 0) {
    std::vector<std::vector<double>> values(ev.size(), std::vector<double>(nregions, std::nan("")));
    double vmin = 0.0, vmax = 0.0;
    for (std::size_t r = 0; r < ev.size(); ++r) {
      for (std::size_t c = 0; c < ev[r].regions.size(); ++c) {
        const RegionError& re = ev[r].regions[c];
        if (re.points == 0 || !(re.mse_m2 > 0.0) || !std::isfinite(re.mse_m2)) continue;
        values[r][c] = re.mse_m2;
        vmin = vmin > 0.0 ? std::min(vmin, re.mse_m2) : re.mse_m2;
        vmax = std::max(vmax, re.mse_m2);
      }
    }
    Plot p("plane-error",
           std::max(520, 90 + static_cast<int>(nregions) * (30 + 16 * static_cast<int>(ev.size()))),
           360);
    p.title = "Plane-fitting error per region";
    p.x.categories = names;
    p.x.label = "region";
    p.y.log = true;
    p.y.lo = vmin;
    p.y.hi = vmax;
    detail::NiceRange(&p.y.lo, &p.y.hi, true);
    p.y.label = "mse [m\u00b2]";
    std::vector<Rgb> colors;
    std::vector<LegendEntry> legend;
    for (std::size_t r = 0; r < ev.size(); ++r) {
      colors.push_back(SeriesColor(r));
      legend.push_back({ev[r].label, SeriesColor(r), false, true});
    }
    p.GroupedBars(values, colors);
    if (ev.size() > 1) p.Legend(legend);
    s += Figure(p.Render(), "Plane-fitting error (log scale) per region and rig.");
  }
  // Table.
  s += "<table class=\"plane-error\">\n<tr>" + Head("region") + Head("points");
  for (const auto& e : ev) s += Head("rms " + e.label + " [mm]");
  s += "</tr>\n";
  for (std::size_t c = 0; c < nregions; ++c) {
    std::size_t points = 0;
    for (const auto& e : ev) {
      if (c < e.regions.size()) points = std::max(points, e.regions[c].points);
    }
    s += "<tr>" + Cell(names[c]) + Cell(Int(points), "num");
    for (const auto& e : ev) {
      s += c < e.regions.size() && e.regions[c].points > 0
               ? Cell(Fixed(e.regions[c].rms_m * 1e3, 2), "num")
               : Cell("", "num");
    }
    s += "</tr>\n";
  }
  s += "<tr><th>mean mse [m\u00b2] (point-weighted)</th>" + Cell("", "num");
  for (const auto& e : ev) s += Cell(Sci(e.mean_mse_m2, 3), "num");
  s += "</tr>\n<tr><th>mean region mse [m\u00b2]</th>" + Cell("", "num");
  for (const auto& e : ev) s += Cell(Sci(e.mean_region_mse_m2, 3), "num");
  s += "</tr>\n</table>\n";
  bool any_truth = false;
  for (const auto& e : ev) any_truth = any_truth || e.truth_error.has_value();
  if (any_truth) {
    s += "<h3>Error against the truth</h3>\n<table class=\"truth-error\">\n<tr>" + Head("rig") +
         Head("roll [deg]") + Head("pitch [deg]") + Head("x [mm]") + Head("y [mm]") +
         Head("time offset [ms]") + "</tr>\n";
    for (const auto& e : ev) {
      if (!e.truth_error) continue;
      const TruthError& t = *e.truth_error;
      s += "<tr>" + Cell(e.label) + Cell(Fixed(t.roll_deg, 4), "num") +
           Cell(Fixed(t.pitch_deg, 4), "num") + Cell(Fixed(t.x_mm, 2), "num") +
           Cell(Fixed(t.y_mm, 2), "num") + Cell(Fixed(t.time_offset_ms, 3), "num") + "</tr>\n";
    }
    s += "</table>\n";
  }
  if (!in.regions.empty()) {
    s += "<details><summary>Regions (" + Int(in.regions.size()) +
         ")</summary>\n<table class=\"regions\">\n<tr>" + Head("region") + Head("center [m]") +
         Head("half size [m]") + Head("normal") + "</tr>\n";
    auto vec = [](const Eigen::Vector3d& v, int d) {
      return Fixed(v.x(), d) + ", " + Fixed(v.y(), d) + ", " + Fixed(v.z(), d);
    };
    for (const auto& r : in.regions) {
      s += "<tr>" + Cell(r.name) + Cell(vec(r.center, 2)) + Cell(vec(r.half_size, 2)) +
           Cell(vec(r.axes.col(2), 3)) + "</tr>\n";
    }
    s += "</table>\n</details>\n";
  }
  return s + "</section>\n";
}

// ---------------------------------------------------------------------------------------------
// 5. Cost per iteration

/// Sets a y axis over the finite values (log when all positive).
void FitY(Axis* a, const std::vector<double>& v, bool want_log) {
  double lo = 0.0, hi = 0.0;
  bool any = false, positive = true;
  for (const double x : v) {
    if (!std::isfinite(x)) continue;
    if (!any) lo = hi = x;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
    any = true;
    positive = positive && x > 0.0;
  }
  a->log = want_log && any && positive;
  a->lo = any ? lo : 0.0;
  a->hi = any ? hi : 1.0;
  detail::NiceRange(&a->lo, &a->hi, a->log);
}

std::string RenderCost(const ReportInput& in) {
  const CalibrationResult* r = in.result;
  if (!r || r->passes.empty()) return "";
  std::vector<std::vector<double>> costs;
  bool any = false;
  for (const auto& p : r->passes) {
    std::vector<double> c = p.iteration_costs;
    if (c.empty() && p.cost_before > 0.0) c = {p.cost_before, p.cost_after};
    any = any || !c.empty();
    costs.push_back(c);
  }
  if (!any) return "";
  std::vector<double> all;
  std::size_t total = 0;
  for (const auto& c : costs) {
    all.insert(all.end(), c.begin(), c.end());
    total += c.size();
  }
  Plot p("cost", 760, 380);
  p.title = "Cost per solver iteration";
  p.x.lo = -0.5;
  p.x.hi = static_cast<double>(std::max<std::size_t>(total, 2)) - 0.5;
  p.x.label = "iteration (passes concatenated)";
  FitY(&p.y, all, true);
  p.y.label = p.y.log ? "cost (log scale)" : "cost";
  std::map<int, std::string> levels;
  std::size_t offset = 0;
  for (std::size_t i = 0; i < costs.size(); ++i) {
    const PassReport& pr = r->passes[i];
    const Rgb col = SeriesColor(static_cast<std::size_t>(std::max(0, pr.level)));
    if (i > 0) p.VLine(static_cast<double>(offset) - 0.5, kGrey, true);
    std::vector<double> xs, ys;
    for (std::size_t j = 0; j < costs[i].size(); ++j) {
      xs.push_back(static_cast<double>(offset + j));
      ys.push_back(costs[i][j]);
    }
    p.Line(xs, ys, col, 1.8);
    p.Markers(xs, ys, col, 2.5);
    offset += costs[i].size();
    if (!levels.count(pr.level)) {
      levels[pr.level] =
          "level " + std::to_string(pr.level) + " (voxel " + Fixed(pr.voxel_size_m, 2) + " m)";
    }
  }
  std::vector<LegendEntry> legend;
  for (const auto& [level, label] : levels) {
    legend.push_back(
        {label, SeriesColor(static_cast<std::size_t>(std::max(0, level))), false, false});
  }
  legend.push_back({"pass boundary", kGrey, true, false});
  p.Legend(legend);
  std::string s = "<section id=\"cost\">\n<h2>Cost per iteration</h2>\n";
  s += Figure(p.Render(),
              Int(r->passes.size()) +
                  " passes; the cost at the start and after each "
                  "solver iteration, coloured by level.");
  return s + "</section>\n";
}

// ---------------------------------------------------------------------------------------------
// 6. Normal distribution

constexpr int kThetaBins = 9, kPhiBins = 36;

std::vector<double> BinNormals(const std::vector<Eigen::Vector3f>& normals) {
  std::vector<double> counts(kThetaBins * kPhiBins, 0.0);
  for (const auto& n0 : normals) {
    if (!n0.allFinite()) continue;
    const double len = n0.cast<double>().norm();
    if (!(len > 0.0)) continue;
    Eigen::Vector3d n = n0.cast<double>() / len;
    if (n.z() < 0.0) n = -n;
    const double theta = std::acos(std::clamp(std::abs(n.z()), 0.0, 1.0)) * kRadToDeg;
    const double phi = std::atan2(n.y(), n.x()) * kRadToDeg;
    const int t = std::clamp(static_cast<int>(theta / 10.0), 0, kThetaBins - 1);
    const int f = std::clamp(static_cast<int>(std::floor((phi + 180.0) / 10.0)), 0, kPhiBins - 1);
    counts[static_cast<std::size_t>(t * kPhiBins + f)] += 1.0;
  }
  return counts;
}

std::string RenderNormalMap(const std::string& id,
                            const std::vector<double>& counts,
                            const std::string& title) {
  Plot p(id, 720, 300);
  p.margin_right = 100;
  p.title = title;
  p.x.lo = -180.0;
  p.x.hi = 180.0;
  p.x.label = "azimuth \u03c6 = atan2(n_y, n_x) [deg]";
  p.x.target_ticks = 8;
  p.y.lo = 0.0;
  p.y.hi = 90.0;
  p.y.label = "\u03b8 = acos(|n_z|) [deg]";
  p.y.target_ticks = 4;
  HeatMap h;
  for (int i = 0; i <= kPhiBins; ++i) h.x_edges.push_back(-180.0 + 10.0 * i);
  for (int j = 0; j <= kThetaBins; ++j) h.y_edges.push_back(10.0 * j);
  h.values = counts;
  double vmax = 0.0;
  for (std::size_t k = 0; k < counts.size(); ++k) {
    vmax = std::max(vmax, counts[k]);
    h.state.push_back(counts[k] > 0.0 ? 0 : 1);
    h.tooltips.push_back(Fixed(counts[k], 0) + " primitives");
  }
  h.log = vmax >= 20.0;
  h.lo = h.log ? 1.0 : 0.0;
  h.hi = std::max(1.0, vmax);
  if (!h.log && h.hi <= h.lo) h.hi = h.lo + 1.0;
  p.Heat(h);
  p.ColorBar(h.lo, h.hi, h.log, ColorMap::kViridis, "primitives per bin");
  return p.Render();
}

std::string RenderNormals(const ReportInput& in) {
  const CalibrationResult* r = in.result;
  if (!r) return "";
  const Diagnostics& d = r->diagnostics;
  if (d.normals_before.empty() && d.normals_after.empty()) return "";
  const std::vector<double> before = BinNormals(d.normals_before);
  const std::vector<double> after = BinNormals(d.normals_after);
  auto occupied = [](const std::vector<double>& c) {
    return static_cast<std::size_t>(
        std::count_if(c.begin(), c.end(), [](double v) { return v > 0; }));
  };
  std::string caption = Int(d.normals_before.size()) + " primitives before, " +
                        Int(d.normals_after.size()) + " after homogenization";
  if (d.kernels > 0) caption += " (" + Int(d.kernels) + " kernels)";
  std::string s =
      "<section id=\"normals\">\n<h2>Normal distribution before and after "
      "homogenization</h2>\n<p>" +
      Escape(caption) +
      "; normals turned to n_z \u2265 0, 10\u00b0 bins (first pass of the first "
      "level).</p>\n";
  s += "<div class=\"row\">\n";
  const std::string kernels = d.kernels > 0 ? " of " + Int(d.kernels) + " kernels" : "";
  s += Figure(RenderNormalMap("normals-before",
                              before,
                              "Before homogenization: " + Int(d.normals_before.size()) +
                                  " primitives" + kernels + ", " + Int(occupied(before)) + " bins"),
              "Every planar primitive of the pass (" + caption +
                  "). \u03b8 near 0: horizontal planes (floor, ceiling); near 90\u00b0: walls.");
  s += Figure(RenderNormalMap("normals-after",
                              after,
                              "After homogenization: " + Int(d.normals_after.size()) +
                                  " primitives, " + Int(occupied(after)) + " bins"),
              "The primitives homogenization kept, spread more evenly over the directions so that "
              "no direction dominates the cost.");
  s += "</div>\n";
  return s + "</section>\n";
}

// ---------------------------------------------------------------------------------------------
// 7. Residual histograms

std::string RenderResiduals(const ReportInput& in) {
  std::vector<const RigEvaluation*> rigs;
  for (const auto& e : in.evaluation) {
    if (!e.distances.empty()) {
      rigs.push_back(&e);
      break;
    }
  }
  for (auto it = in.evaluation.rbegin(); it != in.evaluation.rend(); ++it) {
    if (!it->distances.empty()) {
      if (rigs.empty() || rigs.front() != &*it) rigs.push_back(&*it);
      break;
    }
  }
  if (rigs.empty()) return "";
  std::vector<double> mags;
  for (const auto* e : rigs) {
    for (const float d : e->distances) {
      if (std::isfinite(d)) mags.push_back(std::abs(static_cast<double>(d)) * 1e3);
    }
  }
  if (mags.empty()) return "";
  double range = Quantile(mags, 0.995);
  if (!(range > 0.0)) range = 1.0;
  double lo = -range, hi = range;
  detail::NiceRange(&lo, &hi, false);
  range = std::max(std::abs(lo), std::abs(hi));
  constexpr int kBins = 60;
  std::vector<double> edges;
  for (int i = 0; i <= kBins; ++i) edges.push_back(-range + 2.0 * range * i / kBins);
  Plot p("residuals", 760, 380);
  p.title = "Point-to-plane distances in the evaluated regions";
  p.x.lo = -range;
  p.x.hi = range;
  p.x.label = "signed distance to the region's plane [mm]";
  p.y.label = "points per bin";
  std::vector<std::vector<double>> counts;
  std::vector<LegendEntry> legend;
  std::vector<std::size_t> outside;
  double cmax = 0.0;
  for (const auto* e : rigs) {
    std::vector<double> c(kBins, 0.0);
    std::size_t out = 0;
    double ss = 0.0;
    std::size_t n = 0;
    for (const float d0 : e->distances) {
      const double d = static_cast<double>(d0) * 1e3;
      if (!std::isfinite(d)) continue;
      ss += d * d;
      ++n;
      const double f = (d + range) / (2.0 * range);
      if (f < 0.0 || f >= 1.0) {
        ++out;
        continue;
      }
      c[static_cast<std::size_t>(std::min(kBins - 1, static_cast<int>(f * kBins)))] += 1.0;
    }
    for (const double v : c) cmax = std::max(cmax, v);
    counts.push_back(c);
    outside.push_back(out);
    legend.push_back({e->label + " (rms " + Fixed(n ? std::sqrt(ss / n) : 0.0, 2) + " mm)",
                      SeriesColor(counts.size() - 1),
                      false,
                      true});
  }
  p.y.lo = 0.0;
  p.y.hi = std::max(1.0, cmax);
  detail::NiceRange(&p.y.lo, &p.y.hi, false);
  for (std::size_t i = 0; i < counts.size(); ++i)
    p.Histogram(edges, counts[i], SeriesColor(i), 0.25);
  p.VLine(0.0, kBlack, true);
  p.Legend(legend);
  std::string caption = "Signed point-to-plane distances of the evaluated points";
  for (std::size_t i = 0; i < rigs.size(); ++i) {
    if (outside[i] > 0) {
      caption += "; " + rigs[i]->label + ": " + Int(outside[i]) + " beyond \u00b1" +
                 Fixed(range, 1) + " mm";
    }
  }
  std::string s = "<section id=\"residuals\">\n<h2>Residual histograms</h2>\n";
  s += Figure(p.Render(), caption + ".");
  return s + "</section>\n";
}

// ---------------------------------------------------------------------------------------------
// 8. Sweep

std::string RenderSweepMap(const SweepResult& sw, const std::string& id, bool runtime) {
  const std::size_t nv = sw.voxel_sizes_m.size(), np = sw.planarities.size();
  Plot p(id,
         std::max(420, 70 + 64 * static_cast<int>(nv) + 110),
         std::max(260, 76 + 36 * static_cast<int>(np)));
  p.margin_right = 110;
  p.title = runtime ? "Runtime of Calibrate()" : "Plane-fitting error";
  for (const double v : sw.voxel_sizes_m) p.x.categories.push_back(Fixed(v, 2));
  for (const double v : sw.planarities) p.y.categories.push_back(Fixed(v, 2));
  p.x.label = "voxel size [m]";
  p.y.label = "planarity threshold";
  HeatMap h;
  for (std::size_t i = 0; i <= nv; ++i) h.x_edges.push_back(static_cast<double>(i));
  for (std::size_t j = 0; j <= np; ++j) h.y_edges.push_back(static_cast<double>(j));
  double lo = 0.0, hi = 0.0;
  bool any = false;
  double best = 0.0;
  std::size_t best_v = 0, best_p = 0;
  bool have_best = false;
  for (std::size_t j = 0; j < np; ++j) {
    for (std::size_t i = 0; i < nv; ++i) {
      const SweepCell& c = sw.at(i, j);
      const double v = runtime ? c.runtime_s : c.mse_m2;
      const bool ok = c.ok && std::isfinite(v) && (runtime || v > 0.0);
      h.values.push_back(ok ? v : 0.0);
      h.state.push_back(ok ? 0 : 2);
      std::string tip =
          "voxel " + Fixed(c.voxel_size_m, 2) + " m, planarity " + Fixed(c.min_planarity, 2) + ": ";
      if (!c.ok) {
        tip += "failed" + (c.error.empty() ? std::string() : " (" + c.error + ")");
      } else {
        tip += runtime ? Fixed(c.runtime_s, 2) + " s" : Sci(c.mse_m2, 3) + " m\u00b2";
      }
      h.tooltips.push_back(tip);
      if (!ok) continue;
      lo = any ? std::min(lo, v) : v;
      hi = any ? std::max(hi, v) : v;
      any = true;
      if (!runtime && (!have_best || v < best)) {
        best = v;
        best_v = i;
        best_p = j;
        have_best = true;
      }
    }
  }
  h.log = !runtime;
  if (!any) {
    lo = runtime ? 0.0 : 1e-4;
    hi = runtime ? 1.0 : 1e-3;
  }
  if (!(hi > lo)) {
    if (h.log) {
      lo /= 1.5;
      hi *= 1.5;
    } else {
      lo = std::max(0.0, lo - 0.5);
      hi += 0.5;
    }
  }
  h.lo = lo;
  h.hi = hi;
  h.annotate = true;
  h.annotate_sci = !runtime;
  h.annotate_digits = 1;
  p.Heat(h);
  if (have_best) {
    p.Raw("<rect x=\"" + Fixed(p.Px(static_cast<double>(best_v)) + 1.5, 1) + "\" y=\"" +
          Fixed(p.Py(static_cast<double>(best_p + 1)) + 1.5, 1) + "\" width=\"" +
          Fixed(p.Px(1.0) - p.Px(0.0) - 3.0, 1) + "\" height=\"" +
          Fixed(p.Py(0.0) - p.Py(1.0) - 3.0, 1) +
          "\" fill=\"none\" stroke=\"#d62728\" stroke-width=\"3\"><title>lowest "
          "error</title></rect>\n");
  }
  p.ColorBar(h.lo, h.hi, h.log, ColorMap::kViridis, runtime ? "runtime [s]" : "mse [m\u00b2]");
  return p.Render();
}

std::string RenderSweep(const ReportInput& in) {
  if (!in.sweep) return "";
  const SweepResult& sw = *in.sweep;
  std::string s = "<section id=\"sweep\">\n<h2>Voxel size and planarity sweep</h2>\n";
  const std::size_t nv = sw.voxel_sizes_m.size(), np = sw.planarities.size();
  if (nv == 0 || np == 0 || sw.cells.size() != nv * np) {
    return s + "<p class=\"note\">The sweep result is empty or inconsistent (" +
           Int(sw.cells.size()) + " cells for " + Int(nv) + " voxel sizes x " + Int(np) +
           " planarities).</p>\n</section>\n";
  }
  std::size_t failed = 0;
  for (const auto& c : sw.cells) failed += c.ok ? 0 : 1;
  s += "<p>Each cell is one calibration with that voxel size and planarity threshold, evaluated "
       "on the same regions. Grey crossed cells failed (" +
       Int(failed) + " of " + Int(sw.cells.size()) +
       "); the red frame marks the lowest error.</p>\n<div class=\"row\">\n";
  s += Figure(RenderSweepMap(sw, "sweep-error", false), "Plane-fitting error (log colour scale).");
  s += Figure(RenderSweepMap(sw, "sweep-runtime", true), "Runtime of the calibration.");
  s += "</div>\n";
  if (failed > 0) {
    s += "<details><summary>Failed cells</summary>\n<ul>\n";
    for (const auto& c : sw.cells) {
      if (c.ok) continue;
      s += "<li>voxel " + Escape(Fixed(c.voxel_size_m, 2)) + " m, planarity " +
           Escape(Fixed(c.min_planarity, 2)) + ": " + Escape(c.error.empty() ? "failed" : c.error) +
           "</li>\n";
    }
    s += "</ul>\n</details>\n";
  }
  return s + "</section>\n";
}

// ---------------------------------------------------------------------------------------------
// 9. Stability

std::string RenderStability(const ReportInput& in) {
  if (!in.stability) return "";
  const StabilityResult& st = *in.stability;
  std::vector<std::string> methods;
  for (const auto& m : st.spread) {
    if (std::find(methods.begin(), methods.end(), m.method) == methods.end())
      methods.push_back(m.method);
  }
  for (const auto& b : st.results) {
    if (std::find(methods.begin(), methods.end(), b.method) == methods.end())
      methods.push_back(b.method);
  }
  auto method_index = [&methods](const std::string& m) {
    return static_cast<std::size_t>(std::find(methods.begin(), methods.end(), m) - methods.begin());
  };
  int nb = std::max(0, st.batches);
  for (const auto& b : st.results) nb = std::max(nb, b.batch + 1);
  std::string s = "<section id=\"stability\">\n<h2>Stability over batches</h2>\n";
  if (st.results.empty() || nb <= 0) {
    return s + "<p class=\"note\">No batch results.</p>\n</section>\n";
  }
  s += "<p>The recording split into " + std::to_string(nb) +
       " consecutive batches, each calibrated alone with every method.</p>\n";
  // Parameters per batch.
  struct Param {
    const char* id;
    const char* label;
    double (*get)(const Extrinsic&);
  };
  const Param params[] = {
      {"stability-roll", "roll [deg]", [](const Extrinsic& e) { return e.roll_rad * kRadToDeg; }},
      {"stability-pitch",
       "pitch [deg]",
       [](const Extrinsic& e) { return e.pitch_rad * kRadToDeg; }},
      {"stability-x", "x [mm]", [](const Extrinsic& e) { return e.translation.x() * 1e3; }},
      {"stability-y", "y [mm]", [](const Extrinsic& e) { return e.translation.y() * 1e3; }},
  };
  std::vector<std::string> batch_names;
  for (int b = 0; b < nb; ++b) batch_names.push_back(std::to_string(b + 1));
  std::string panels;
  for (std::size_t k = 0; k < 4; ++k) {
    const Param& pa = params[k];
    Plot p(pa.id, 440, 280);
    p.title = pa.label;
    p.x.categories = batch_names;
    p.x.label = "batch";
    p.y.label = pa.label;
    std::vector<std::vector<double>> ys(methods.size(), std::vector<double>(nb, std::nan("")));
    std::vector<double> all;
    for (const auto& b : st.results) {
      if (!b.ok || b.batch < 0 || b.batch >= nb) continue;
      const double v = pa.get(b.rig.extrinsic);
      ys[method_index(b.method)][static_cast<std::size_t>(b.batch)] = v;
      all.push_back(v);
    }
    const double truth = in.truth ? pa.get(in.truth->extrinsic) : std::nan("");
    if (std::isfinite(truth)) all.push_back(truth);
    FitY(&p.y, all, false);
    std::vector<double> xs;
    for (int b = 0; b < nb; ++b) xs.push_back(b + 0.5);
    if (std::isfinite(truth)) p.HLine(truth, kBlack, true);
    std::vector<LegendEntry> legend;
    for (std::size_t m = 0; m < methods.size(); ++m) {
      p.Line(xs, ys[m], SeriesColor(m), 1.5);
      p.Markers(xs, ys[m], SeriesColor(m), 3.5);
      legend.push_back({methods[m], SeriesColor(m), false, false});
    }
    if (std::isfinite(truth)) legend.push_back({"truth", kBlack, true, false});
    if (legend.size() > 1) p.Legend(legend);
    panels += p.Render();
  }
  s += "<figure data-plot=\"stability-params\">\n<div class=\"row\">\n" + panels +
       "</div>\n<figcaption>Estimated roll, pitch, x and y per batch, one colour per method" +
       std::string(in.truth ? "; dashed: the truth" : "") + ".</figcaption>\n</figure>\n";
  // Spread table.
  if (!st.spread.empty()) {
    s += "<table class=\"spread\">\n<tr>" + Head("method") + Head("batches") +
         Head("roll std [deg]") + Head("pitch std [deg]") + Head("x std [mm]") +
         Head("y std [mm]") + Head("roll range [deg]") + Head("pitch range [deg]") +
         Head("x range [mm]") + Head("y range [mm]") + Head("mean runtime [s]") + "</tr>\n";
    for (const auto& m : st.spread) {
      s += "<tr>" + Cell(m.method) + Cell(Int(m.batches), "num") +
           Cell(Fixed(m.roll_std_deg, 4), "num") + Cell(Fixed(m.pitch_std_deg, 4), "num") +
           Cell(Fixed(m.x_std_mm, 2), "num") + Cell(Fixed(m.y_std_mm, 2), "num") +
           Cell(Fixed(m.roll_range_deg, 4), "num") + Cell(Fixed(m.pitch_range_deg, 4), "num") +
           Cell(Fixed(m.x_range_mm, 2), "num") + Cell(Fixed(m.y_range_mm, 2), "num") +
           Cell(Fixed(m.mean_runtime_s, 2), "num") + "</tr>\n";
    }
    s += "</table>\n";
  }
  // Cost per iteration per batch.
  std::vector<double> all;
  std::size_t longest = 0;
  for (const auto& b : st.results) {
    if (!b.ok) continue;
    all.insert(all.end(), b.iteration_costs.begin(), b.iteration_costs.end());
    longest = std::max(longest, b.iteration_costs.size());
  }
  if (longest > 0) {
    Plot p("stability-cost", 760, 380);
    p.title = "Cost per iteration, every batch";
    p.x.lo = -0.5;
    p.x.hi = static_cast<double>(std::max<std::size_t>(longest, 2)) - 0.5;
    p.x.label = "iteration (passes concatenated)";
    FitY(&p.y, all, true);
    p.y.label = p.y.log ? "cost (log scale)" : "cost";
    for (const auto& b : st.results) {
      if (!b.ok || b.iteration_costs.empty()) continue;
      std::vector<double> xs;
      for (std::size_t j = 0; j < b.iteration_costs.size(); ++j)
        xs.push_back(static_cast<double>(j));
      const Rgb col = SeriesColor(method_index(b.method));
      p.Line(xs, b.iteration_costs, col, 1.3);
      std::vector<double> sx, sy;
      for (const std::size_t k : b.pass_starts) {
        if (k < b.iteration_costs.size() && k > 0) {
          sx.push_back(static_cast<double>(k));
          sy.push_back(b.iteration_costs[k]);
        }
      }
      p.Markers(sx, sy, col, 2.5);
    }
    std::vector<LegendEntry> legend;
    for (std::size_t m = 0; m < methods.size(); ++m)
      legend.push_back({methods[m], SeriesColor(m), false, false});
    if (legend.size() > 1) p.Legend(legend);
    s += Figure(p.Render(),
                "Solver cost per iteration of every batch (one line per batch, one "
                "colour per method; dots: pass starts).");
  }
  std::string failed;
  for (const auto& b : st.results) {
    if (b.ok) continue;
    failed += "<li>" + Escape(b.method) + ", batch " + std::to_string(b.batch + 1) + ": " +
              Escape(b.error.empty() ? "failed" : b.error) + "</li>\n";
  }
  if (!failed.empty()) s += "<h3>Failed batches</h3>\n<ul>\n" + failed + "</ul>\n";
  return s + "</section>\n";
}

// ---------------------------------------------------------------------------------------------

const char kStyle[] = R"css(
body{font-family:sans-serif;margin:16px 24px;color:#222;max-width:1600px}
h1{font-size:22px;margin:4px 0 8px}
h2{font-size:18px;border-bottom:1px solid #ccc;padding-bottom:3px;margin-top:28px}
h3{font-size:15px;margin:16px 0 6px}
table{border-collapse:collapse;margin:6px 0 10px;font-size:13px}
th,td{border:1px solid #ccc;padding:3px 8px;text-align:left}
td.num{text-align:right;font-variant-numeric:tabular-nums}
td.note,p.note{color:#666}
table.meta th{background:#f4f4f4}
tr:first-child th{background:#f4f4f4}
code{background:#f4f4f4;padding:1px 4px;word-break:break-all}
.badge{display:inline-block;padding:2px 10px;border-radius:10px;color:#fff;font-weight:bold}
.badge.ok{background:#2e7d32}.badge.weak{background:#e69500}.badge.bad{background:#c62828}
.badge.unknown{background:#777}
td.v-ok{color:#2e7d32;font-weight:bold}td.v-weak{color:#b37400;font-weight:bold}
td.v-bad{color:#c62828;font-weight:bold}
ul.warnings li{color:#8a5a00}
figure{margin:8px 12px 8px 0;display:inline-block;vertical-align:top}
figcaption{font-size:12px;color:#555;max-width:760px}
.row{display:flex;flex-wrap:wrap;align-items:flex-start}
.clouds .row figure{flex:1 1 520px;max-width:760px}
.clouds svg.plot{width:100%;height:auto}
svg.plot{max-width:100%;height:auto;display:block}
nav a{margin-right:12px}
#colour-height:checked ~ .clouds .by-angle{display:none}
#colour-angle:checked ~ .clouds .by-height{display:none}
footer{margin-top:30px;font-size:11px;color:#888}
)css";

}  // namespace

std::string RenderReport(const ReportInput& input) {
  std::string body;
  body += RenderHeader(input);
  struct Part {
    const char* id;
    const char* name;
    std::string html;
  };
  std::vector<Part> parts;
  parts.push_back({"result", "Result", RenderResult(input)});
  parts.push_back({"trust", "Trust", detail::RenderTrust(input)});
  parts.push_back({"clouds", "Clouds", RenderClouds(input)});
  parts.push_back({"recordings", "Recordings", RenderRecordings(input)});
  parts.push_back({"plane-error", "Plane-fitting error", RenderPlaneError(input)});
  parts.push_back({"cost", "Cost", RenderCost(input)});
  parts.push_back({"normals", "Normals", RenderNormals(input)});
  parts.push_back({"residuals", "Residuals", RenderResiduals(input)});
  parts.push_back({"sweep", "Sweep", RenderSweep(input)});
  parts.push_back({"stability", "Stability", RenderStability(input)});
  std::string nav = "<nav>";
  for (const auto& p : parts) {
    if (!p.html.empty()) nav += "<a href=\"#" + std::string(p.id) + "\">" + p.name + "</a>";
  }
  nav += "</nav>\n";
  body += nav;
  for (const auto& p : parts) body += p.html;
  body += "<footer>limo-calib report</footer>\n";

  std::string html;
  html.reserve(body.size() + 4096);
  html +=
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
      Escape(input.title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n";
  html += body;
  html += "</body>\n</html>\n";
  return html;
}

void WriteReport(const std::string& path, const ReportInput& input) {
  WriteFileAtomic(path, RenderReport(input));
}

std::string DescribeMachine() {
  std::string model = "unknown CPU";
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  }
  return model + ", " + std::to_string(std::thread::hardware_concurrency()) + " threads";
}

}  // namespace limo
