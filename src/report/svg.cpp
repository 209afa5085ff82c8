// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "report/svg.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

namespace limo::detail {
namespace {

/// Strips the sign of a formatted zero ("-0.00" -> "0.00").
std::string NoNegativeZero(std::string s) {
  if (!s.empty() && s[0] == '-' && s.find_first_not_of("0.", 1) == std::string::npos) {
    s.erase(0, 1);
  }
  return s;
}

/// Shortest general form with up to `precision` significant digits (tick labels).
std::string Short(double v, int precision = 4) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, precision);
  return NoNegativeZero(std::string(buf, r.ptr));
}

/// A pixel coordinate.
std::string C(double v) {
  if (!std::isfinite(v)) v = 0.0;
  return Fixed(std::clamp(v, -1.0e5, 1.0e5), 1);
}

double NiceStep(double raw) {
  if (!(raw > 0.0) || !std::isfinite(raw)) return 1.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double nice = f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0;
  return nice * mag;
}

/// Label of a log tick: plain numbers from 0.001 to 99999, else "1e-05" style.
std::string LogLabel(double v) {
  if (v >= 1.0 && v < 1.0e5) return Fixed(v, 0);
  if (v >= 1.0e-3 && v < 1.0) {
    return Fixed(v, static_cast<int>(std::ceil(-std::log10(v) - 1.0e-9)));
  }
  return Short(v, 3);
}

/// Label of a linear tick, with the decimals its step needs.
std::string LinearLabel(double v, double step) {
  const double a = std::max(std::abs(v), step);
  if (a >= 1.0e6 || step < 1.0e-4) return Short(v, 3);
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1.0e-9)));
  return Fixed(v, decimals);
}

/// Position of v along an axis as a fraction of its length (may fall outside [0, 1]).
double Fraction(const Axis& a, double v) {
  if (!a.categories.empty()) return v / static_cast<double>(a.categories.size());
  if (a.log) {
    if (!(v > 0.0) || !(a.lo > 0.0) || !(a.hi > a.lo)) return -1.0e3;
    return (std::log10(v) - std::log10(a.lo)) / (std::log10(a.hi) - std::log10(a.lo));
  }
  if (!(a.hi > a.lo)) return 0.5;
  return (v - a.lo) / (a.hi - a.lo);
}

bool Valid(const Axis& a, double v) { return std::isfinite(v) && (!a.log || v > 0.0); }

/// Ticks and their labels along an axis.
void AxisTicks(const Axis& a, std::vector<double>* at, std::vector<std::string>* labels) {
  at->clear();
  labels->clear();
  if (!a.categories.empty()) {
    for (std::size_t i = 0; i < a.categories.size(); ++i) {
      at->push_back(static_cast<double>(i) + 0.5);
      labels->push_back(a.categories[i]);
    }
    return;
  }
  if (a.log) {
    *at = LogTicks(a.lo, a.hi);
    for (const double v : *at) labels->push_back(LogLabel(v));
    return;
  }
  *at = NiceTicks(a.lo, a.hi, a.target_ticks);
  const double step = at->size() >= 2 ? (*at)[1] - (*at)[0] : NiceStep((a.hi - a.lo) / 5.0);
  for (const double v : *at) labels->push_back(LinearLabel(v, step));
}

double Luminance(Rgb c) { return (0.299 * c.r + 0.587 * c.g + 0.114 * c.b) / 255.0; }

Rgb Lerp(Rgb a, Rgb b, double t) {
  auto mix = [t](std::uint8_t u, std::uint8_t v) {
    return static_cast<std::uint8_t>(std::lround(u + (v - u) * t));
  };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

}  // namespace

std::string Escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char ch : s) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += ch;
        break;
    }
  }
  return out;
}

std::string Fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  char buf[400];
  const auto r = std::to_chars(
      buf, buf + sizeof(buf), v, std::chars_format::fixed, std::clamp(decimals, 0, 12));
  if (r.ec != std::errc()) return Sci(v, 3);
  return NoNegativeZero(std::string(buf, r.ptr));
}

std::string Sci(double v, int digits) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  const auto r = std::to_chars(
      buf, buf + sizeof(buf), v, std::chars_format::scientific, std::clamp(digits, 0, 12));
  return NoNegativeZero(std::string(buf, r.ptr));
}

std::string Rgb::Hex() const {
  static const char kDigits[] = "0123456789abcdef";
  std::string s = "#";
  for (const std::uint8_t v : {r, g, b}) {
    s += kDigits[v >> 4];
    s += kDigits[v & 15];
  }
  return s;
}

Rgb MapColor(ColorMap map, double t) {
  if (!std::isfinite(t)) t = 0.0;
  t = std::clamp(t, 0.0, 1.0);
  if (map == ColorMap::kCyclic) {
    // HSV hue wheel, s = 0.8, v = 0.9.
    const double h = t * 6.0;
    const int sector = std::min(5, static_cast<int>(h));
    const double f = h - sector;
    const double v = 0.9, s = 0.8;
    const double p = v * (1 - s), q = v * (1 - s * f), u = v * (1 - s * (1 - f));
    double r = v, g = u, b = p;
    switch (sector) {
      case 0:
        r = v;
        g = u;
        b = p;
        break;
      case 1:
        r = q;
        g = v;
        b = p;
        break;
      case 2:
        r = p;
        g = v;
        b = u;
        break;
      case 3:
        r = p;
        g = q;
        b = v;
        break;
      case 4:
        r = u;
        g = p;
        b = v;
        break;
      default:
        r = v;
        g = p;
        b = q;
        break;
    }
    auto c8 = [](double x) { return static_cast<std::uint8_t>(std::lround(255.0 * x)); };
    return {c8(r), c8(g), c8(b)};
  }
  static const Rgb kViridis[] = {{68, 1, 84},
                                 {72, 36, 117},
                                 {65, 68, 135},
                                 {53, 95, 141},
                                 {42, 120, 142},
                                 {33, 145, 140},
                                 {34, 168, 132},
                                 {68, 191, 112},
                                 {122, 209, 81},
                                 {189, 223, 38},
                                 {253, 231, 37}};
  const double x = t * 10.0;
  const int i = std::min(9, static_cast<int>(x));
  return Lerp(kViridis[i], kViridis[i + 1], x - i);
}

Rgb SeriesColor(std::size_t i) {
  static const Rgb kTab10[] = {{31, 119, 180},
                               {255, 127, 14},
                               {44, 160, 44},
                               {214, 39, 40},
                               {148, 103, 189},
                               {140, 86, 75},
                               {227, 119, 194},
                               {127, 127, 127},
                               {188, 189, 34},
                               {23, 190, 207}};
  return kTab10[i % 10];
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo)) {
    if (std::isfinite(lo)) ticks.push_back(lo);
    return ticks;
  }
  const double step = NiceStep((hi - lo) / std::max(1, target));
  const double first = std::ceil(lo / step - 1.0e-9);
  for (int i = 0; i < 200; ++i) {
    double v = (first + i) * step;
    if (v > hi + 1.0e-9 * step) break;
    if (std::abs(v) < 1.0e-9 * step) v = 0.0;
    ticks.push_back(v);
  }
  return ticks;
}

std::vector<double> LogTicks(double lo, double hi) {
  std::vector<double> ticks;
  if (!(lo > 0.0) || !(hi > lo) || !std::isfinite(hi)) return ticks;
  const int k0 = static_cast<int>(std::floor(std::log10(lo))) - 1;
  const int k1 = static_cast<int>(std::ceil(std::log10(hi))) + 1;
  const double eps = 1.0e-9;
  auto in = [&](double v) { return v >= lo * (1 - eps) && v <= hi * (1 + eps); };
  for (int k = k0; k <= k1; ++k) {
    const double v = std::pow(10.0, k);
    if (in(v)) ticks.push_back(v);
  }
  if (ticks.size() < 3) {
    std::vector<double> more;
    for (int k = k0; k <= k1; ++k) {
      for (const double m : {1.0, 2.0, 5.0}) {
        const double v = m * std::pow(10.0, k);
        if (in(v)) more.push_back(v);
      }
    }
    ticks = more;
  }
  if (ticks.size() < 2) ticks = NiceTicks(lo, hi, 4);
  return ticks;
}

void NiceRange(double* lo, double* hi, bool log) {
  double a = *lo, b = *hi;
  if (log) {
    if (!(b > 0.0) || !std::isfinite(b)) b = 10.0;
    if (!(a > 0.0) || !std::isfinite(a) || a > b) a = b / 10.0;
    a = std::pow(10.0, std::floor(std::log10(a) + 1.0e-9));
    b = std::pow(10.0, std::ceil(std::log10(b) - 1.0e-9));
    if (!(b > a)) b = a * 10.0;
  } else {
    if (!std::isfinite(a) || !std::isfinite(b)) {
      a = 0.0;
      b = 1.0;
    }
    if (a > b) std::swap(a, b);
    if (b - a <= 1.0e-12 * std::max(1.0, std::abs(a))) {
      const double pad = a == 0.0 ? 1.0 : 0.1 * std::abs(a);
      a -= pad;
      b += pad;
    }
    const double step = NiceStep((b - a) / 5.0);
    a = std::floor(a / step + 1.0e-9) * step;
    b = std::ceil(b / step - 1.0e-9) * step;
  }
  *lo = a;
  *hi = b;
}

Plot::Plot(std::string id, int width, int height)
    : id_(std::move(id)), width_(width), height_(height) {}

double Plot::Px(double v) const { return PlotLeft() + Fraction(x, v) * (PlotRight() - PlotLeft()); }

double Plot::Py(double v) const {
  return PlotBottom() - Fraction(y, v) * (PlotBottom() - PlotTop());
}

void Plot::Ink(double px, double py) {
  if (px >= PlotLeft() && px <= PlotRight() && py >= PlotTop() && py <= PlotBottom()) {
    ink_.emplace_back(static_cast<float>(px), static_cast<float>(py));
  }
}

void Plot::InkSegment(double x0, double y0, double x1, double y1) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int steps = std::clamp(static_cast<int>(len / 4.0), 1, 2000);
  for (int i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) / steps;
    Ink(x0 + (x1 - x0) * t, y0 + (y1 - y0) * t);
  }
}

void Plot::InkBox(double x0, double y0, double x1, double y1) {
  if (x0 > x1) std::swap(x0, x1);
  if (y0 > y1) std::swap(y0, y1);
  x0 = std::max(x0, PlotLeft());
  x1 = std::min(x1, PlotRight());
  y0 = std::max(y0, PlotTop());
  y1 = std::min(y1, PlotBottom());
  for (double yy = y0; yy <= y1; yy += 6.0) {
    for (double xx = x0; xx <= x1; xx += 6.0) Ink(xx, yy);
  }
}

void Plot::Line(const std::vector<double>& xs,
                const std::vector<double>& ys,
                Rgb color,
                double stroke_width,
                bool dashed) {
  std::string d;
  bool pen_down = false;
  const std::size_t n = std::min(xs.size(), ys.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!Valid(x, xs[i]) || !Valid(y, ys[i])) {
      pen_down = false;
      continue;
    }
    d += pen_down ? " L" : (d.empty() ? "M" : " M");
    d += C(Px(xs[i])) + " " + C(Py(ys[i]));
    if (pen_down) {
      InkSegment(Px(xs[i - 1]), Py(ys[i - 1]), Px(xs[i]), Py(ys[i]));
    } else {
      Ink(Px(xs[i]), Py(ys[i]));
    }
    pen_down = true;
  }
  if (d.empty()) return;
  body_ += "<path d=\"" + d + "\" fill=\"none\" stroke=\"" + color.Hex() + "\" stroke-width=\"" +
           Fixed(stroke_width, 1) + "\"" + (dashed ? " stroke-dasharray=\"5 3\"" : "") + "/>\n";
}

void Plot::Markers(const std::vector<double>& xs,
                   const std::vector<double>& ys,
                   Rgb color,
                   double r) {
  const std::size_t n = std::min(xs.size(), ys.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!Valid(x, xs[i]) || !Valid(y, ys[i])) continue;
    InkBox(Px(xs[i]) - r, Py(ys[i]) - r, Px(xs[i]) + r, Py(ys[i]) + r);
    body_ += "<circle cx=\"" + C(Px(xs[i])) + "\" cy=\"" + C(Py(ys[i])) + "\" r=\"" + Fixed(r, 1) +
             "\" fill=\"" + color.Hex() + "\"/>\n";
  }
}

void Plot::Rect(double x0,
                double x1,
                double y0,
                double y1,
                Rgb fill,
                double opacity,
                const std::string& tooltip) {
  double a = Px(x0), b = Px(x1), c = Py(y0), d = Py(y1);
  if (!std::isfinite(a + b + c + d)) return;
  if (a > b) std::swap(a, b);
  if (c > d) std::swap(c, d);
  a = std::clamp(a, -10.0, width_ + 10.0);
  b = std::clamp(b, -10.0, width_ + 10.0);
  c = std::clamp(c, -10.0, height_ + 10.0);
  d = std::clamp(d, -10.0, height_ + 10.0);
  body_ += "<rect x=\"" + C(a) + "\" y=\"" + C(c) + "\" width=\"" + C(b - a) + "\" height=\"" +
           C(d - c) + "\" fill=\"" + fill.Hex() + "\"" +
           (opacity < 1.0 ? " fill-opacity=\"" + Fixed(opacity, 2) + "\"" : std::string());
  if (tooltip.empty()) {
    body_ += "/>\n";
  } else {
    body_ += "><title>" + Escape(tooltip) + "</title></rect>\n";
  }
}

void Plot::VLine(double xv, Rgb color, bool dashed) {
  if (!Valid(x, xv)) return;
  InkSegment(Px(xv), PlotTop(), Px(xv), PlotBottom());
  body_ += "<line x1=\"" + C(Px(xv)) + "\" y1=\"" + C(PlotTop()) + "\" x2=\"" + C(Px(xv)) +
           "\" y2=\"" + C(PlotBottom()) + "\" stroke=\"" + color.Hex() + "\"" +
           (dashed ? " stroke-dasharray=\"4 3\"" : "") + "/>\n";
}

void Plot::HLine(double yv, Rgb color, bool dashed) {
  if (!Valid(y, yv)) return;
  InkSegment(PlotLeft(), Py(yv), PlotRight(), Py(yv));
  body_ += "<line x1=\"" + C(PlotLeft()) + "\" y1=\"" + C(Py(yv)) + "\" x2=\"" + C(PlotRight()) +
           "\" y2=\"" + C(Py(yv)) + "\" stroke=\"" + color.Hex() + "\"" +
           (dashed ? " stroke-dasharray=\"4 3\"" : "") + "/>\n";
}

void Plot::Text(
    double xv, double yv, const std::string& text, Rgb color, const char* anchor, int size) {
  if (!Valid(x, xv) || !Valid(y, yv)) return;
  body_ += "<text x=\"" + C(Px(xv)) + "\" y=\"" + C(Py(yv)) + "\" text-anchor=\"" + anchor +
           "\" dominant-baseline=\"central\" font-size=\"" + std::to_string(size) + "\" fill=\"" +
           color.Hex() + "\">" + Escape(text) + "</text>\n";
}

void Plot::Histogram(const std::vector<double>& edges,
                     const std::vector<double>& counts,
                     Rgb color,
                     double opacity) {
  if (edges.size() != counts.size() + 1 || counts.empty()) return;
  const double base = y.log ? PlotBottom() : Py(std::max(0.0, y.lo));
  auto level = [&](double c) { return Valid(y, c) ? Py(c) : base; };
  std::string d = "M" + C(Px(edges[0])) + " " + C(base);
  for (std::size_t i = 0; i < counts.size(); ++i) {
    const double h = level(counts[i]);
    InkBox(Px(edges[i]), h, Px(edges[i + 1]), base);
    d += " L" + C(Px(edges[i])) + " " + C(h) + " L" + C(Px(edges[i + 1])) + " " + C(h);
  }
  d += " L" + C(Px(edges.back())) + " " + C(base) + " Z";
  body_ += "<path d=\"" + d + "\" fill=\"" + color.Hex() + "\" fill-opacity=\"" +
           Fixed(opacity, 2) + "\" stroke=\"" + color.Hex() + "\" stroke-width=\"1.5\"/>\n";
}

void Plot::GroupedBars(const std::vector<std::vector<double>>& values,
                       const std::vector<Rgb>& colors) {
  const std::size_t series = values.size();
  if (series == 0) return;
  const double base = y.log ? PlotBottom() : Py(std::max(0.0, y.lo));
  const double group = 0.8, width = group / static_cast<double>(series);
  for (std::size_t s = 0; s < series; ++s) {
    const Rgb color = s < colors.size() ? colors[s] : SeriesColor(s);
    for (std::size_t c = 0; c < values[s].size(); ++c) {
      const double v = values[s][c];
      if (!Valid(y, v)) continue;
      const double x0 = static_cast<double>(c) + 0.5 * (1.0 - group) + width * s;
      const double a = Px(x0), b = Px(x0 + width);
      const double top = std::clamp(Py(v), PlotTop() - 5.0, base);
      InkBox(a, top, b, base);
      body_ += "<rect x=\"" + C(a) + "\" y=\"" + C(top) + "\" width=\"" +
               C(std::max(0.0, b - a - 1.0)) + "\" height=\"" + C(base - top) + "\" fill=\"" +
               color.Hex() + "\"><title>" + Escape(Sci(v, 3)) + "</title></rect>\n";
    }
  }
}

void Plot::Heat(const HeatMap& h) {
  if (h.x_edges.size() < 2 || h.y_edges.size() < 2) return;
  const std::size_t nx = h.x_edges.size() - 1, ny = h.y_edges.size() - 1;
  if (h.values.size() != nx * ny) return;
  const bool log = h.log && h.lo > 0.0 && h.hi > h.lo;
  for (std::size_t j = 0; j < ny; ++j) {
    for (std::size_t i = 0; i < nx; ++i) {
      const std::size_t k = j * nx + i;
      const std::uint8_t state = k < h.state.size() ? h.state[k] : 0;
      const double v = h.values[k];
      if (state == 1) continue;
      const std::string tip = k < h.tooltips.size() ? h.tooltips[k] : std::string();
      double a = Px(h.x_edges[i]), b = Px(h.x_edges[i + 1]);
      double c = Py(h.y_edges[j + 1]), d = Py(h.y_edges[j]);
      if (a > b) std::swap(a, b);
      if (c > d) std::swap(c, d);
      const std::string geo = "x=\"" + C(a) + "\" y=\"" + C(c) + "\" width=\"" + C(b - a) +
                              "\" height=\"" + C(d - c) + "\"";
      const std::string tip_svg = tip.empty() ? "" : "<title>" + Escape(tip) + "</title>";
      if (state == 2 || !std::isfinite(v)) {
        body_ += "<rect " + geo + " fill=\"#d0d0d0\" stroke=\"#ffffff\">" + tip_svg + "</rect>\n";
        body_ += "<path d=\"M" + C(a + 3) + " " + C(c + 3) + " L" + C(b - 3) + " " + C(d - 3) +
                 " M" + C(a + 3) + " " + C(d - 3) + " L" + C(b - 3) + " " + C(c + 3) +
                 "\" stroke=\"#808080\" stroke-width=\"1.5\"/>\n";
        continue;
      }
      double t = 0.0;
      if (log) {
        t = v > 0.0 ? (std::log10(v) - std::log10(h.lo)) / (std::log10(h.hi) - std::log10(h.lo))
                    : 0.0;
      } else if (h.hi > h.lo) {
        t = (v - h.lo) / (h.hi - h.lo);
      }
      const Rgb color = MapColor(h.map, t);
      body_ += "<rect " + geo + " fill=\"" + color.Hex() + "\">" + tip_svg + "</rect>\n";
      if (h.annotate) {
        const std::string label =
            h.annotate_sci ? Sci(v, h.annotate_digits) : Fixed(v, h.annotate_digits);
        body_ += "<text x=\"" + C(0.5 * (a + b)) + "\" y=\"" + C(0.5 * (c + d)) +
                 "\" text-anchor=\"middle\" dominant-baseline=\"central\" font-size=\"10\" "
                 "fill=\"" +
                 std::string(Luminance(color) < 0.5 ? "#ffffff" : "#000000") + "\">" +
                 Escape(label) + "</text>\n";
      }
    }
  }
}

void Plot::Image(const std::string& href,
                 double x0,
                 double x1,
                 double y0,
                 double y1,
                 const std::string& css_class) {
  double a = Px(x0), b = Px(x1), c = Py(y1), d = Py(y0);
  if (a > b) std::swap(a, b);
  if (c > d) std::swap(c, d);
  body_ += "<image" + (css_class.empty() ? std::string() : " class=\"" + Escape(css_class) + "\"") +
           " x=\"" + C(a) + "\" y=\"" + C(c) + "\" width=\"" + C(b - a) + "\" height=\"" +
           C(d - c) + "\" preserveAspectRatio=\"none\" href=\"" + Escape(href) + "\"/>\n";
}

void Plot::ColorBar(double lo,
                    double hi,
                    bool log,
                    ColorMap map,
                    const std::string& label,
                    const std::string& css_class) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo) || (log && !(lo > 0.0))) return;
  const double x0 = PlotRight() + 12.0, w = 12.0;
  const double top = PlotTop(), bottom = PlotBottom();
  std::string g =
      "<g" + (css_class.empty() ? std::string() : " class=\"" + Escape(css_class) + "\"") + ">\n";
  const int steps = 48;
  const double sh = (bottom - top) / steps;
  for (int i = 0; i < steps; ++i) {
    const double t = (i + 0.5) / steps;
    g += "<rect x=\"" + C(x0) + "\" y=\"" + C(bottom - (i + 1) * sh) + "\" width=\"" + C(w) +
         "\" height=\"" + C(sh + 0.6) + "\" fill=\"" + MapColor(map, t).Hex() + "\"/>\n";
  }
  g += "<rect x=\"" + C(x0) + "\" y=\"" + C(top) + "\" width=\"" + C(w) + "\" height=\"" +
       C(bottom - top) + "\" fill=\"none\" stroke=\"#333333\"/>\n";
  Axis a;
  a.lo = lo;
  a.hi = hi;
  a.log = log;
  a.target_ticks = 5;
  std::vector<double> at;
  std::vector<std::string> labels;
  AxisTicks(a, &at, &labels);
  for (std::size_t i = 0; i < at.size(); ++i) {
    const double py = bottom - Fraction(a, at[i]) * (bottom - top);
    g += "<line x1=\"" + C(x0 + w) + "\" y1=\"" + C(py) + "\" x2=\"" + C(x0 + w + 4) + "\" y2=\"" +
         C(py) + "\" stroke=\"#333333\"/>\n";
    g += "<text x=\"" + C(x0 + w + 6) + "\" y=\"" + C(py) +
         "\" dominant-baseline=\"central\" font-size=\"10\">" + Escape(labels[i]) + "</text>\n";
  }
  const double lx = x0 + w + 48.0, ly = 0.5 * (top + bottom);
  g += "<text x=\"" + C(lx) + "\" y=\"" + C(ly) +
       "\" text-anchor=\"middle\" transform=\"rotate(-90 " + C(lx) + " " + C(ly) + ")\">" +
       Escape(label) + "</text>\n</g>\n";
  overlay_ += g;
}

void Plot::Legend(const std::vector<LegendEntry>& entries) {
  if (entries.empty()) return;
  std::size_t longest = 0;
  for (const auto& e : entries) longest = std::max(longest, e.label.size());
  const double row = 16.0;
  const double w = 34.0 + 6.2 * static_cast<double>(longest);
  const double h = row * static_cast<double>(entries.size()) + 8.0;
  // The corner (top right, top left, bottom right, bottom left) over the least data.
  const double xs[2] = {PlotRight() - w - 8.0, PlotLeft() + 8.0};
  const double ys[2] = {PlotTop() + 8.0, PlotBottom() - h - 8.0};
  double x0 = xs[0], y0 = ys[0];
  std::size_t best = std::numeric_limits<std::size_t>::max();
  for (const int corner : {0, 1, 2, 3}) {
    const double cx = xs[corner % 2], cy = ys[corner / 2];
    std::size_t hits = 0;
    for (const auto& [px, py] : ink_) {
      hits += (px >= cx - 4 && px <= cx + w + 4 && py >= cy - 4 && py <= cy + h + 4) ? 1 : 0;
    }
    if (hits < best) {
      best = hits;
      x0 = cx;
      y0 = cy;
    }
  }
  std::string g = "<g class=\"legend\">\n<rect x=\"" + C(x0) + "\" y=\"" + C(y0) + "\" width=\"" +
                  C(w) + "\" height=\"" + C(h) +
                  "\" fill=\"#ffffff\" fill-opacity=\"0.85\" stroke=\"#999999\"/>\n";
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const double cy = y0 + 4.0 + row * (static_cast<double>(i) + 0.5);
    if (e.box) {
      g += "<rect x=\"" + C(x0 + 8) + "\" y=\"" + C(cy - 5) +
           "\" width=\"14\" height=\"10\" fill=\"" + e.color.Hex() + "\"/>\n";
    } else {
      g += "<line x1=\"" + C(x0 + 6) + "\" y1=\"" + C(cy) + "\" x2=\"" + C(x0 + 24) + "\" y2=\"" +
           C(cy) + "\" stroke=\"" + e.color.Hex() + "\" stroke-width=\"2\"" +
           (e.dashed ? " stroke-dasharray=\"4 3\"" : "") + "/>\n";
    }
    g += "<text x=\"" + C(x0 + 30) + "\" y=\"" + C(cy) + "\" dominant-baseline=\"central\">" +
         Escape(e.label) + "</text>\n";
  }
  g += "</g>\n";
  overlay_ += g;
}

std::string Plot::Render() const {
  const std::string w = std::to_string(width_), h = std::to_string(height_);
  const std::string clip = "clip-" + id_;
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" data-plot=\"" +
                  Escape(id_) + "\" width=\"" + w + "\" height=\"" + h + "\" viewBox=\"0 0 " + w +
                  " " + h + "\" font-family=\"sans-serif\" font-size=\"11\" role=\"img\">\n";
  if (!title.empty()) s += "<title>" + Escape(title) + "</title>\n";
  const std::string area = "x=\"" + C(PlotLeft()) + "\" y=\"" + C(PlotTop()) + "\" width=\"" +
                           C(PlotRight() - PlotLeft()) + "\" height=\"" +
                           C(PlotBottom() - PlotTop()) + "\"";
  s += "<defs><clipPath id=\"" + Escape(clip) + "\"><rect " + area + "/></clipPath></defs>\n";
  s += "<rect " + area + " fill=\"#ffffff\"/>\n";

  std::vector<double> xt, yt;
  std::vector<std::string> xl, yl;
  AxisTicks(x, &xt, &xl);
  AxisTicks(y, &yt, &yl);
  // Grid.
  for (const double v : xt) {
    const double px = Px(v);
    if (px < PlotLeft() - 0.5 || px > PlotRight() + 0.5 || !x.categories.empty()) continue;
    s += "<line x1=\"" + C(px) + "\" y1=\"" + C(PlotTop()) + "\" x2=\"" + C(px) + "\" y2=\"" +
         C(PlotBottom()) + "\" stroke=\"#e6e6e6\"/>\n";
  }
  for (const double v : yt) {
    const double py = Py(v);
    if (py < PlotTop() - 0.5 || py > PlotBottom() + 0.5 || !y.categories.empty()) continue;
    s += "<line x1=\"" + C(PlotLeft()) + "\" y1=\"" + C(py) + "\" x2=\"" + C(PlotRight()) +
         "\" y2=\"" + C(py) + "\" stroke=\"#e6e6e6\"/>\n";
  }
  s += "<g clip-path=\"url(#" + Escape(clip) + ")\">\n" + body_ + "</g>\n";
  s += "<rect " + area + " fill=\"none\" stroke=\"#333333\"/>\n";
  // Ticks and labels.
  for (std::size_t i = 0; i < xt.size(); ++i) {
    const double px = Px(xt[i]);
    if (px < PlotLeft() - 0.5 || px > PlotRight() + 0.5) continue;
    s += "<line x1=\"" + C(px) + "\" y1=\"" + C(PlotBottom()) + "\" x2=\"" + C(px) + "\" y2=\"" +
         C(PlotBottom() + 4) + "\" stroke=\"#333333\"/>\n";
    s += "<text x=\"" + C(px) + "\" y=\"" + C(PlotBottom() + 15) + "\" text-anchor=\"middle\">" +
         Escape(xl[i]) + "</text>\n";
  }
  for (std::size_t i = 0; i < yt.size(); ++i) {
    const double py = Py(yt[i]);
    if (py < PlotTop() - 0.5 || py > PlotBottom() + 0.5) continue;
    s += "<line x1=\"" + C(PlotLeft() - 4) + "\" y1=\"" + C(py) + "\" x2=\"" + C(PlotLeft()) +
         "\" y2=\"" + C(py) + "\" stroke=\"#333333\"/>\n";
    s += "<text x=\"" + C(PlotLeft() - 6) + "\" y=\"" + C(py) +
         "\" text-anchor=\"end\" dominant-baseline=\"central\">" + Escape(yl[i]) + "</text>\n";
  }
  if (!x.label.empty()) {
    s += "<text x=\"" + C(0.5 * (PlotLeft() + PlotRight())) + "\" y=\"" + C(height_ - 8.0) +
         "\" text-anchor=\"middle\">" + Escape(x.label) + "</text>\n";
  }
  if (!y.label.empty()) {
    const double lx = 14.0, ly = 0.5 * (PlotTop() + PlotBottom());
    s += "<text x=\"" + C(lx) + "\" y=\"" + C(ly) +
         "\" text-anchor=\"middle\" transform=\"rotate(-90 " + C(lx) + " " + C(ly) + ")\">" +
         Escape(y.label) + "</text>\n";
  }
  if (!title.empty()) {
    s += "<text x=\"" + C(0.5 * width_) +
         "\" y=\"18\" text-anchor=\"middle\" font-size=\"13\" "
         "font-weight=\"bold\">" +
         Escape(title) + "</text>\n";
  }
  s += overlay_;
  s += "</svg>\n";
  return s;
}

}  // namespace limo::detail
