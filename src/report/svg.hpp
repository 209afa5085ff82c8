// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Small, generic inline-SVG plotting for the report: text escaping and number
/// formatting, colour maps, axes with linear/log/categorical scales and 'nice' ticks, and a
/// Plot (one axes box) with line series, markers, bars, histograms, heat maps, an image in data
/// coordinates, a colour bar and a legend. Output is deterministic and locale independent.
///
/// Set the axes (Plot::x, Plot::y) before adding content: content is placed when added.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace limo::detail {

/// @brief HTML/XML escaping of text and attribute values (& < > " ').
std::string Escape(std::string_view s);

/// @brief Fixed-point with `decimals` digits ("n/a" if not finite; never "-0.00").
std::string Fixed(double v, int decimals);
/// @brief Scientific with `digits` after the point, e.g. Sci(0.000123, 2) = "1.23e-04"
/// ("n/a" if not finite).
std::string Sci(double v, int digits);

/// @brief 8-bit RGB colour.
struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  std::string Hex() const;  ///< "#rrggbb"
};

enum class ColorMap {
  kViridis,  ///< perceptually uniform, dark blue to yellow
  kCyclic,   ///< a hue wheel for angles (the ends meet)
};
/// @brief Colour of t in [0, 1] (clamped; NaN gives the low end).
Rgb MapColor(ColorMap map, double t);
/// @brief The i-th colour of a categorical palette (cycles after 10).
Rgb SeriesColor(std::size_t i);

/// @brief 'Nice' linear ticks (steps 1, 2, 5 x 10^k) inside [lo, hi], about `target` of them.
std::vector<double> NiceTicks(double lo, double hi, int target);
/// @brief Ticks for a log axis: decades, plus 2 and 5 multiples when the range is short.
std::vector<double> LogTicks(double lo, double hi);
/// @brief Widens [lo, hi] to 'nice' bounds: decades on a log axis, a tick step on a linear one;
/// a degenerate or non-finite range becomes a small one around it.
void NiceRange(double* lo, double* hi, bool log);

/// @brief One axis of a plot.
struct Axis {
  double lo = 0.0, hi = 1.0;
  bool log = false;                     ///< log10 scale (lo, hi > 0)
  std::string label;                    ///< with unit, e.g. "x [m]"
  std::vector<std::string> categories;  ///< non-empty: category i spans [i, i + 1]
  int target_ticks = 6;
};

/// @brief One legend row.
struct LegendEntry {
  std::string label;
  Rgb color;
  bool dashed = false;
  bool box = false;  ///< a filled square (bars, histograms) instead of a line
};

/// @brief A heat map over cells [x_edges[i], x_edges[i+1]] x [y_edges[j], y_edges[j+1]].
struct HeatMap {
  std::vector<double> x_edges, y_edges;  ///< nx + 1 and ny + 1 values (data coordinates)
  std::vector<double> values;            ///< ny * nx, values[j * nx + i]
  /// Optional, per cell: 0 = a value, 1 = empty (not filled), 2 = failed (grey, crossed).
  std::vector<std::uint8_t> state;
  double lo = 0.0, hi = 1.0;  ///< colour range
  bool log = false;           ///< log colour scale
  ColorMap map = ColorMap::kViridis;
  bool annotate = false;  ///< print each value in its cell
  bool annotate_sci = false;
  int annotate_digits = 2;
  std::vector<std::string> tooltips;  ///< optional, per cell (a <title> in the cell)
};

/// @brief One axes box as an <svg> element with data-plot="<id>".
class Plot {
 public:
  Plot(std::string id, int width, int height);

  Axis x, y;
  std::string title;
  int margin_left = 68, margin_right = 20, margin_top = 30, margin_bottom = 46;

  /// @brief Pixel position of a data coordinate (log axes: non-positive values map below).
  double Px(double v) const;
  double Py(double v) const;
  double PlotLeft() const { return margin_left; }
  double PlotRight() const { return width_ - margin_right; }
  double PlotTop() const { return margin_top; }
  double PlotBottom() const { return height_ - margin_bottom; }

  /// @brief A polyline; non-finite points (or non-positive ones on a log axis) break it.
  void Line(const std::vector<double>& xs,
            const std::vector<double>& ys,
            Rgb color,
            double stroke_width = 1.5,
            bool dashed = false);
  /// @brief Circles of radius r at the points.
  void Markers(const std::vector<double>& xs,
               const std::vector<double>& ys,
               Rgb color,
               double r = 3.0);
  /// @brief A filled rectangle in data coordinates.
  void Rect(double x0,
            double x1,
            double y0,
            double y1,
            Rgb fill,
            double opacity = 1.0,
            const std::string& tooltip = "");
  /// @brief Vertical / horizontal lines across the plot area.
  void VLine(double xv, Rgb color, bool dashed = true);
  void HLine(double yv, Rgb color, bool dashed = true);
  /// @brief Text at a data coordinate (anchor: "start", "middle" or "end").
  void Text(double xv,
            double yv,
            const std::string& text,
            Rgb color,
            const char* anchor = "middle",
            int size = 10);
  /// @brief A histogram: outlined steps, filled with `opacity`. edges.size() = counts.size() + 1.
  void Histogram(const std::vector<double>& edges,
                 const std::vector<double>& counts,
                 Rgb color,
                 double opacity = 0.25);
  /// @brief Bars of series s in every category c (x categorical): values[s][c]; non-finite or
  /// (log y) non-positive values are left out.
  void GroupedBars(const std::vector<std::vector<double>>& values, const std::vector<Rgb>& colors);
  /// @brief Heat map cells.
  void Heat(const HeatMap& heat);
  /// @brief An image (e.g. a PNG data URI) stretched over [x0, x1] x [y0, y1]. `css_class` may
  /// be empty.
  void Image(const std::string& href,
             double x0,
             double x1,
             double y0,
             double y1,
             const std::string& css_class = "");
  /// @brief A vertical colour bar in the right margin (needs margin_right >= 70).
  void ColorBar(double lo,
                double hi,
                bool log,
                ColorMap map,
                const std::string& label,
                const std::string& css_class = "");
  /// @brief A legend box in the corner of the plot area that covers the least of the data drawn
  /// so far (lines, markers, bars, histograms): call it after the content.
  void Legend(const std::vector<LegendEntry>& entries);
  /// @brief Raw SVG drawn (clipped) in the plot area.
  void Raw(const std::string& svg) { body_ += svg; }

  /// @brief The <svg> element.
  std::string Render() const;

 private:
  std::string id_;
  int width_, height_;
  std::string body_;                          // clipped to the plot area
  std::string overlay_;                       // on top, not clipped (colour bars, legends)
  std::vector<std::pair<float, float>> ink_;  // pixel samples of the data, for the legend
  void Ink(double px, double py);
  void InkSegment(double x0, double y0, double x1, double y1);
  void InkBox(double x0, double y0, double x1, double y1);
};

}  // namespace limo::detail
