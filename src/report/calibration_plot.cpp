// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The report's calibration plot of the 1-sigma (issue 15, item 5): the benchmark matrix's
// |error| against sigma (the table scripts/calibration_table.py generates from docs/matrix.csv),
// one log-log panel for rotation and one for translation, with this run on top.
#include "report/calibration_plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "limo/core/units.hpp"
#include "report/svg.hpp"

namespace limo::detail {
namespace {

#include "report/benchmark_calibration.inc"

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const Rgb kInside{150, 150, 150};  // benchmark points within 2 sigma
const Rgb kBeyond2{230, 149, 0};   // 2 to 3 sigma
const Rgb kBeyond3{198, 40, 40};   // beyond 3 sigma
const Rgb kLine1{40, 40, 40};      // |error| = 1 and 2 sigma
const Rgb kLine3{198, 40, 40};     // |error| = 3 sigma
const Rgb kRunRing{0, 0, 0};       // ring around this run's markers
constexpr const char* kNames[4] = {"roll", "pitch", "x", "y"};
constexpr Parameter kParameters[4] = {
    Parameter::kRoll, Parameter::kPitch, Parameter::kX, Parameter::kY};
constexpr double kToDisplay[4] = {1.0, 1.0, 1e3, 1e3};  // Uncertainty::stddev -> deg / mm
constexpr int kDecimals[4] = {4, 4, 2, 2};

/// The q-quantile of v, linearly interpolated between order statistics (as bench/matrix.cpp,
/// so that the numbers match docs/matrix.md); NaN when empty.
double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

/// Wraps an angle difference in degrees into [-180, 180).
double WrapDeg(double d) {
  if (!std::isfinite(d)) return d;
  d = std::fmod(d + 180.0, 360.0);
  if (d < 0) d += 360.0;
  return d - 180.0;
}

/// This run's view of one parameter: its 1-sigma and, with a truth, its |error| (display
/// units); `shown` when it has a finite positive sigma and is not unconstrained.
struct RunParam {
  bool estimated = false, shown = false, unconstrained = false;
  double sigma = kNaN, sigma_independent = kNaN, error = kNaN;
};

/// Parameter i (0 roll, 1 pitch, 2 x, 3 y) of a rig in deg / mm.
double ParameterOf(const Rig& g, int i) {
  const Extrinsic& e = g.extrinsic;
  switch (i) {
    case 0:
      return e.roll_rad * kRadToDeg;
    case 1:
      return e.pitch_rad * kRadToDeg;
    case 2:
      return e.translation.x() * 1e3;
    default:
      return e.translation.y() * 1e3;
  }
}

std::array<RunParam, 4> RunParams(const ReportInput& in) {
  std::array<RunParam, 4> out{};
  const Uncertainty& u = in.result->uncertainty;
  for (int i = 0; i < 4; ++i) {
    RunParam& p = out[static_cast<std::size_t>(i)];
    const int k = u.Find(kParameters[i]);
    if (k < 0) continue;
    const auto j = static_cast<std::size_t>(k);
    p.estimated = true;
    if (j < u.stddev.size()) p.sigma = u.stddev[j] * kToDisplay[i];
    if (j < u.stddev_independent.size())
      p.sigma_independent = u.stddev_independent[j] * kToDisplay[i];
    p.unconstrained = j < u.verdict.size() && u.verdict[j] == ParameterVerdict::kUnconstrained;
    if (in.truth) {
      const double d = ParameterOf(in.calibrated, i) - ParameterOf(*in.truth, i);
      p.error = std::abs(i < 2 ? WrapDeg(d) : d);
    }
    p.shown = std::isfinite(p.sigma) && p.sigma > 0.0 && !p.unconstrained;
  }
  return out;
}

bool InPanel(const BenchmarkPoint& b, int first) {
  return b.parameter >= first && b.parameter <= first + 1 && b.sigma > 0.0 &&
         std::isfinite(b.sigma) && std::isfinite(b.error);
}

/// One panel: the benchmark points of parameters first and first + 1, the 1/2/3-sigma lines,
/// this run's sigma (vertical lines) and, with a truth, its error (ringed markers).
std::string Panel(const std::vector<BenchmarkPoint>& points,
                  const std::array<RunParam, 4>& run,
                  int first,
                  const char* id,
                  const char* title,
                  const char* unit) {
  Plot p(id, 520, 460);
  p.title = title;
  double slo = std::numeric_limits<double>::infinity(), shi = 0.0, ehi = 0.0;
  for (const BenchmarkPoint& b : points) {
    if (!InPanel(b, first)) continue;
    slo = std::min(slo, b.sigma);
    shi = std::max(shi, b.sigma);
    ehi = std::max(ehi, b.error);
  }
  for (int i = first; i <= first + 1; ++i) {
    const RunParam& r = run[static_cast<std::size_t>(i)];
    if (!r.shown) continue;
    slo = std::min(slo, r.sigma);
    shi = std::max(shi, r.sigma);
    if (std::isfinite(r.error)) ehi = std::max(ehi, r.error);
  }
  if (!(shi > 0.0)) slo = shi = first < 2 ? 1e-3 : 0.1;  // nothing to draw: a sensible decade
  p.x.log = p.y.log = true;
  p.x.lo = slo;
  p.x.hi = shi;
  NiceRange(&p.x.lo, &p.x.hi, true);
  // |error| from two decades below the smallest sigma (smaller ones sit on the bottom edge) to
  // a decade above the 3-sigma line.
  p.y.lo = p.x.lo / 100.0;
  p.y.hi = 10.0 * std::max(ehi, 3.0 * shi);  // a decade of room above for the legend
  NiceRange(&p.y.lo, &p.y.hi, true);
  p.y.lo = p.x.lo / 100.0;
  p.x.label = std::string("reported 1-sigma [") + unit + "]";
  p.y.label = std::string("|error| [") + unit + "]";
  const double floor = p.y.lo * 1.08;
  // Benchmark points: within 2 sigma, then 2-3, then beyond 3 (drawn last, on top).
  std::vector<double> xs[3], ys[3];
  for (const BenchmarkPoint& b : points) {
    if (!InPanel(b, first)) continue;
    const double z = b.error / b.sigma;
    const int k = z > 3.0 ? 2 : (z > 2.0 ? 1 : 0);
    xs[k].push_back(b.sigma);
    ys[k].push_back(std::max(b.error, floor));
  }
  p.Markers(xs[0], ys[0], kInside, 2.2);
  p.Markers(xs[1], ys[1], kBeyond2, 2.6);
  p.Markers(xs[2], ys[2], kBeyond3, 2.8);
  // The lines |error| = k sigma, each labelled near its right end (staggered, as
  // they are close; 1 and 2 below their line, 3 above).
  for (const int k : {1, 2, 3}) {
    const Rgb c = k == 3 ? kLine3 : kLine1;
    p.Line({p.x.lo, p.x.hi}, {k * p.x.lo, k * p.x.hi}, c, k == 1 ? 1.4 : 1.1, k > 1);
    const double xt = std::min(p.x.hi, p.y.hi / k) / (1.3 * std::pow(2.2, k - 1));
    p.Text(xt, k * xt * (k == 3 ? 1.4 : 0.72), std::to_string(k) + "\u03c3", c, "end", 11);
  }
  // This run.
  std::vector<LegendEntry> legend = {{"benchmark, within 2\u03c3", kInside, false, true},
                                     {"benchmark, 2-3\u03c3", kBeyond2, false, true},
                                     {"benchmark, beyond 3\u03c3", kBeyond3, false, true}};
  for (int i = first; i <= first + 1; ++i) {
    const RunParam& r = run[static_cast<std::size_t>(i)];
    if (!r.shown) continue;
    const Rgb c = SeriesColor(i == first ? 0 : 2);  // blue, green: not the benchmark's colours
    p.VLine(r.sigma, c, false);
    std::string label = std::string("this run: ") + kNames[i] + " 1-sigma";
    if (std::isfinite(r.error)) {
      const double e = std::max(r.error, floor);
      p.Raw("<g class=\"this-run\" data-parameter=\"" + std::string(kNames[i]) + "\">\n");
      p.Markers({r.sigma}, {e}, kRunRing, 6.5);
      p.Markers({r.sigma}, {e}, c, 4.8);
      p.Raw("</g>\n");
      label += " and |error|";
    }
    legend.push_back({label, c, false, false});
  }
  p.Legend(legend);
  return p.Render();
}

std::string Ratio(const Coverage& c) {
  return "95th percentile " + Fixed(c.p95, 2) + ", max " + Fixed(c.max, 2) + ", " +
         std::to_string(c.beyond3) + " beyond 3 sigma";
}

/// The table of this run's parameters: 1-sigma, the independent-residual one, and with a
/// truth |error| and |error| / sigma.
std::string RunTable(const std::array<RunParam, 4>& run, bool truth) {
  std::string s =
      "<table class=\"trust\">\n<tr><th>parameter</th><th>1-sigma</th>"
      "<th>1-sigma if residuals were independent</th><th>ratio</th>";
  if (truth) s += "<th>|error|</th><th>|error| / 1-sigma</th>";
  s += "</tr>\n";
  for (int i = 0; i < 4; ++i) {
    const RunParam& r = run[static_cast<std::size_t>(i)];
    if (!r.estimated) continue;
    const char* unit = i < 2 ? " [deg]" : " [mm]";
    const int d = kDecimals[i];
    const double ratio = r.sigma_independent > 0.0 ? r.sigma / r.sigma_independent : kNaN;
    s += "<tr><th>" + Escape(std::string(kNames[i]) + unit) + "</th><td class=\"num\">" +
         Escape(Fixed(r.sigma, d)) + (r.unconstrained ? " (unconstrained)" : "") +
         "</td><td class=\"num\">" + Escape(Fixed(r.sigma_independent, d)) +
         "</td><td class=\"num\">" + Escape(Fixed(ratio, 2)) + "</td>";
    if (truth) {
      const double z = r.sigma > 0.0 ? r.error / r.sigma : kNaN;
      s += "<td class=\"num\">" + Escape(Fixed(r.error, d)) + "</td><td class=\"num\">" +
           Escape(Fixed(z, 2)) + "</td>";
    }
    s += "</tr>\n";
  }
  return s + "</table>\n";
}

std::string NameAt(const std::vector<std::string>& names, int i) {
  return i >= 0 && static_cast<std::size_t>(i) < names.size() ? names[static_cast<std::size_t>(i)]
                                                              : std::string("?");
}

/// The caption: the coverage of the embedded table, how the 1-sigma is computed, and this run's
/// covariance model.
std::string Caption(const std::vector<BenchmarkPoint>& points, const Uncertainty& u, bool hidden) {
  const Coverage all = CoverageOf(points, 0, 3), rot = CoverageOf(points, 0, 1),
                 tra = CoverageOf(points, 2, 3);
  std::string cap;
  if (all.count == 0) {
    cap =
        "No benchmark points are embedded (scripts/calibration_table.py found none in "
        "docs/matrix.csv).";
  } else {
    const BenchmarkPoint& w = points[all.worst];
    cap = "Benchmark coverage, |error| / sigma over all " + std::to_string(all.count) +
          " (run, parameter) pairs of " + std::to_string(BenchmarkRuns()) + " runs under " +
          std::to_string(BenchmarkConditions().size()) +
          " conditions (failed runs and unconstrained parameters left out): " + Ratio(all) +
          " (issue 15's bar: 95th percentile at most 2, none beyond 3); the worst: " +
          kNames[std::clamp(w.parameter, 0, 3)] + " under " +
          NameAt(BenchmarkConditions(), w.condition) + " in the " +
          NameAt(BenchmarkScenes(), w.scene) + " scene. Rotation (" + std::to_string(rot.count) +
          "): " + Ratio(rot) + "; translation (" + std::to_string(tra.count) + "): " + Ratio(tra) +
          ". Errors more than two decades below the smallest sigma are drawn on the bottom edge.";
  }
  cap +=
      " The 1-sigma is the cluster-robust sandwich H\u207b\u00b9 (\u03a3 s_c s_c\u1d40) "
      "H\u207b\u00b9, clustered two ways, over primitives and over motor-angle bins (so that "
      "residuals sharing one plane's or one angle's error count once), times "
      "observability.sigma_scale, calibrated on this benchmark (docs/trust.md).";
  if (!u.covariance_model.empty()) {
    cap += " This run: " + u.covariance_model;
    if (u.clusters > 0) cap += " over " + std::to_string(u.clusters) + " clusters";
    if (u.bins > 0) cap += " and " + std::to_string(u.bins) + " motor-angle bins";
    cap += ".";
  }
  if (hidden) cap += " Parameters without a finite sigma or called unconstrained are not drawn.";
  return cap;
}

}  // namespace

std::vector<BenchmarkPoint> BenchmarkPoints() {
  return std::vector<BenchmarkPoint>(kBenchmarkPoints.begin(), kBenchmarkPoints.end());
}

std::vector<std::string> BenchmarkConditions() {
  return std::vector<std::string>(kBenchmarkConditions.begin(), kBenchmarkConditions.end());
}

std::vector<std::string> BenchmarkScenes() {
  return std::vector<std::string>(kBenchmarkScenes.begin(), kBenchmarkScenes.end());
}

std::size_t BenchmarkRuns() { return kBenchmarkRuns; }

Coverage CoverageOf(const std::vector<BenchmarkPoint>& points,
                    int first_parameter,
                    int last_parameter) {
  Coverage c;
  std::vector<double> z;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const BenchmarkPoint& b = points[i];
    if (b.parameter < first_parameter || b.parameter > last_parameter) continue;
    if (!(b.sigma > 0.0) || !std::isfinite(b.sigma) || !std::isfinite(b.error)) continue;
    const double r = b.error / b.sigma;
    if (z.empty() || r > c.max) {
      c.max = r;
      c.worst = i;
    }
    z.push_back(r);
    c.beyond2 += r > 2.0 ? 1 : 0;
    c.beyond3 += r > 3.0 ? 1 : 0;
  }
  c.count = z.size();
  c.p95 = Quantile(z, 0.95);
  if (z.empty()) c.max = kNaN;
  return c;
}

std::string RenderTrust(const ReportInput& in) {
  if (!in.result) return "";
  const std::vector<BenchmarkPoint> points = BenchmarkPoints();
  const std::array<RunParam, 4> run = RunParams(in);
  const bool truth = in.truth.has_value();
  std::string s = "<section id=\"trust\">\n<h2>Trust: the 1-sigma against the benchmark</h2>\n";
  s += "<p>Each small dot is one parameter of one run of the benchmark matrix (simulated scenes "
       "with a known truth under adverse conditions, docs/matrix.csv): its error against the "
       "1-sigma that run reported. An honest 1-sigma keeps 95 % of the dots below the 2\u03c3 "
       "line and none above the 3\u03c3 line. The coloured vertical lines are this run's "
       "1-sigma" +
       std::string(truth ? "; the ringed markers are this run's own errors (its truth is known)"
                         : "") +
       ".</p>\n";
  s += "<figure data-plot=\"trust\">\n<div class=\"row\">\n";
  s += Panel(points, run, 0, "trust-rotation", "Rotation: roll and pitch", "deg");
  s += Panel(points, run, 2, "trust-translation", "Translation: x and y", "mm");
  s += "</div>\n";
  bool hidden = false;
  for (const RunParam& r : run) hidden = hidden || (r.estimated && !r.shown);
  s += "<figcaption>" + Escape(Caption(points, in.result->uncertainty, hidden)) +
       "</figcaption>\n</figure>\n";
  s += RunTable(run, truth);
  return s + "</section>\n";
}

}  // namespace limo::detail
