// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Tests of the HTML report: the PNG encoder (decoded again with zlib), the plot helpers, the
// report of a real small calibration (every plot present, well-formed, escaped, no external
// resources, no non-finite numbers, parts left out without their data, deterministic, bounded
// size), the trust section (the benchmark's |error| against sigma and this run on it),
// WriteReport, and the report opened in headless Chromium (every plot in the DOM, no
// console message; a negative control proves the console check can fail).

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "limo/core/error.hpp"
#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/pipeline/motor.hpp"
#include "limo/report/report.hpp"
#include "limo/sim/simulate.hpp"
#include "report/calibration_plot.hpp"
#include "report/png.hpp"
#include "report/svg.hpp"

namespace limo {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadToDeg = 180.0 / kPi;

const std::vector<std::string> kAllPlots = {"trust",
                                            "trust-rotation",
                                            "trust-translation",
                                            "cloud-top-before",
                                            "cloud-top-after",
                                            "cloud-side-before",
                                            "cloud-side-after",
                                            "plane-error",
                                            "cost",
                                            "normals-before",
                                            "normals-after",
                                            "residuals",
                                            "sweep-error",
                                            "sweep-runtime",
                                            "stability-params",
                                            "stability-cost"};

bool HasPlot(const std::string& html, const std::string& id) {
  return html.find("data-plot=\"" + id + "\"") != std::string::npos;
}

std::size_t Count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + what.size())) ++n;
  return n;
}

const char kDataPrefix[] = "data:image/png;base64,";

bool IsBase64(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '/' || c == '=';
}

/// The base64 payloads of the inline PNG images, in order.
std::vector<std::string> DataUris(const std::string& html) {
  std::vector<std::string> out;
  const std::string prefix = kDataPrefix;
  for (std::size_t p = html.find(prefix); p != std::string::npos; p = html.find(prefix, p)) {
    p += prefix.size();
    std::size_t e = p;
    while (e < html.size() && IsBase64(html[e])) ++e;
    out.push_back(html.substr(p, e - p));
    p = e;
  }
  return out;
}

/// The document without its base64 payloads (which may contain any letters).
std::string WithoutDataUris(const std::string& html) {
  std::string out;
  const std::string prefix = kDataPrefix;
  std::size_t last = 0;
  for (std::size_t p = html.find(prefix); p != std::string::npos; p = html.find(prefix, p)) {
    p += prefix.size();
    out.append(html, last, p - last);
    while (p < html.size() && IsBase64(html[p])) ++p;
    last = p;
  }
  out.append(html, last, std::string::npos);
  return out;
}

/// The first word (maximal run of letters) that spells a non-finite number ("nan", "inf",
/// "infinity", any case) with its context, or "".
std::string NonFiniteWord(const std::string& text) {
  std::size_t i = 0;
  while (i < text.size()) {
    if (!std::isalpha(static_cast<unsigned char>(text[i]))) {
      ++i;
      continue;
    }
    std::size_t e = i;
    while (e < text.size() && std::isalpha(static_cast<unsigned char>(text[e]))) ++e;
    std::string w = text.substr(i, e - i);
    for (char& c : w) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (w == "nan" || w == "inf" || w == "infinity") {
      return text.substr(i >= 60 ? i - 60 : 0, 140);
    }
    i = e;
  }
  return "";
}

/// Every href="..." value.
std::vector<std::string> Hrefs(const std::string& html) {
  std::vector<std::string> out;
  const std::string key = "href=\"";
  for (std::size_t p = html.find(key); p != std::string::npos; p = html.find(key, p)) {
    p += key.size();
    const std::size_t e = html.find('"', p);
    if (e == std::string::npos) break;
    out.push_back(html.substr(p, e - p));
    p = e;
  }
  return out;
}

/// Checks that every element is closed, in order (HTML void elements and "/>" excepted).
/// Returns an empty string or the first problem.
std::string TagBalance(const std::string& html) {
  static const std::vector<std::string> kVoid = {"meta", "input", "br", "img", "hr", "link"};
  std::vector<std::string> stack;
  std::size_t p = 0;
  while ((p = html.find('<', p)) != std::string::npos) {
    const std::size_t e = html.find('>', p);
    if (e == std::string::npos) return "unterminated tag at " + std::to_string(p);
    const std::string tag = html.substr(p + 1, e - p - 1);
    p = e + 1;
    if (tag.empty() || tag[0] == '!') continue;
    const bool closing = tag[0] == '/';
    const std::size_t name_start = closing ? 1 : 0;
    std::size_t name_end = name_start;
    while (name_end < tag.size() &&
           (std::isalnum(static_cast<unsigned char>(tag[name_end])) || tag[name_end] == '-')) {
      ++name_end;
    }
    const std::string name = tag.substr(name_start, name_end - name_start);
    if (name.empty()) return "bad tag <" + tag.substr(0, 40) + ">";
    if (closing) {
      if (stack.empty() || stack.back() != name) {
        return "</" + name + "> closes <" +
               (stack.empty() ? std::string("nothing") : stack.back()) + "> at " +
               std::to_string(p);
      }
      stack.pop_back();
    } else if (tag.back() != '/' && std::find(kVoid.begin(), kVoid.end(), name) == kVoid.end()) {
      stack.push_back(name);
      if (name == "style" || name == "script") {  // raw text up to the closing tag
        const std::size_t c = html.find("</" + name, p);
        if (c == std::string::npos) return "unclosed <" + name + ">";
        p = c;
      }
    }
  }
  if (!stack.empty()) return "unclosed <" + stack.back() + ">";
  return "";
}

/// The row of the result table for a parameter ("" if there is none).
std::string ResultRow(const std::string& html, const std::string& name) {
  const std::size_t p = html.find("<tr><th>" + name + "</th>");
  if (p == std::string::npos) return "";
  return html.substr(p, html.find("</tr>", p) - p);
}

// ---------------------------------------------------------------------------------------------
// The test input: a real small calibration and hand-made evaluation / experiments.

struct Fixture {
  Simulation sim;
  CalibrationResult result;
  SweepResult sweep;
  StabilityResult stability;
  ReportInput input;
  double setup_s = 0.0;
};

CloudSample Assemble(const Scan& sub, const MotorTrajectory& motor, const Rig& rig) {
  std::vector<std::uint32_t> kept;
  const Scan base = AssembleScan(sub, motor, rig, 0.1, nullptr, &kept);
  CloudSample c;
  c.points.reserve(base.points.size());
  std::size_t hint = 0;
  for (std::size_t i = 0; i < base.points.size(); ++i) {
    double theta = 0.0, omega = 0.0;
    const double t = sub.times[kept[i]] + rig.motor.time_offset_s;
    if (!motor.Interpolate(t, 0.1, &theta, &omega, &hint)) continue;
    c.points.push_back(base.points[i].cast<float>());
    c.motor_angle.push_back(static_cast<float>(theta));
  }
  return c;
}

TruthError ErrorAgainst(const Rig& rig, const Rig& truth) {
  TruthError e;
  e.roll_deg = (rig.extrinsic.roll_rad - truth.extrinsic.roll_rad) * kRadToDeg;
  e.pitch_deg = (rig.extrinsic.pitch_rad - truth.extrinsic.pitch_rad) * kRadToDeg;
  e.x_mm = (rig.extrinsic.translation.x() - truth.extrinsic.translation.x()) * 1e3;
  e.y_mm = (rig.extrinsic.translation.y() - truth.extrinsic.translation.y()) * 1e3;
  e.time_offset_ms = (rig.motor.time_offset_s - truth.motor.time_offset_s) * 1e3;
  return e;
}

Eigen::Vector3f RandomUnit(std::mt19937* rng, double vertical_share) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  if (u(*rng) < vertical_share) {  // floors and ceilings
    return Eigen::Vector3d(0.05 * g(*rng), 0.05 * g(*rng), u(*rng) < 0.5 ? 1.0 : -1.0)
        .normalized()
        .cast<float>();
  }
  if (u(*rng) < 0.7) {  // walls along four directions
    const double a = std::floor(u(*rng) * 4.0) * kPi / 2.0 + 0.05 * g(*rng);
    return Eigen::Vector3d(std::cos(a), std::sin(a), 0.05 * g(*rng)).normalized().cast<float>();
  }
  return Eigen::Vector3d(g(*rng), g(*rng), g(*rng)).normalized().cast<float>();
}

Fixture* MakeFixture() {
  const auto t0 = std::chrono::steady_clock::now();
  auto* f = new Fixture;
  SimulationConfig sc;
  sc.num_points = 200000;
  f->sim = Simulate(sc);
  f->result = Calibrate(f->sim.scan, f->sim.encoder, f->sim.initial, CalibrationConfig{});
  CalibrationResult& r = f->result;
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0.0, 1.0);

  // Fill what the pipeline may not report yet, so that every plot is exercised.
  for (PassReport& p : r.passes) {
    if (!p.iteration_costs.empty()) continue;
    const int n = std::max(2, p.solver_iterations + 1);
    const double a = p.cost_before > 0 ? p.cost_before : 10.0;
    const double b = p.cost_after > 0 ? p.cost_after : a / 5.0;
    for (int i = 0; i < n; ++i) {
      p.iteration_costs.push_back(b + (a - b) * std::exp(-2.0 * i));
    }
  }
  if (r.diagnostics.normals_before.empty()) {
    for (int i = 0; i < 3000; ++i) r.diagnostics.normals_before.push_back(RandomUnit(&rng, 0.6));
    for (int i = 0; i < 900; ++i) r.diagnostics.normals_after.push_back(RandomUnit(&rng, 0.15));
    r.diagnostics.kernels = 1800;
  }

  ReportInput& in = f->input;
  in.title = "limo-calib report: simulated room";
  in.command = "limo calibrate --scan room.pcd --encoder enc.csv --rig nominal.yaml";
  in.source = "simulated room (seed 1, 200000 points)";
  in.machine = "test machine, 2 cores";
  in.date = "2026-01-02T03:04:05Z";
  in.result = &f->result;
  in.initial = f->sim.initial;
  in.calibrated = r.rig;
  in.truth = f->sim.truth;

  // Cloud samples: ~60k points assembled with the initial and the calibrated rig.
  const Scan& scan = f->sim.scan;
  const std::size_t step = std::max<std::size_t>(1, scan.size() / 60000);
  Scan sub;
  for (std::size_t i = 0; i < scan.size(); i += step) {
    sub.points.push_back(scan.points[i]);
    sub.times.push_back(scan.times[i]);
  }
  const MotorTrajectory motor(f->sim.encoder, f->sim.initial.motor);
  in.before = Assemble(sub, motor, f->sim.initial);
  in.after = Assemble(sub, motor, r.rig);

  // Evaluation: three rigs on six regions.
  const std::vector<std::pair<std::string, double>> rigs = {
      {"initial", 4.0e-3}, {"vanilla", 6.0e-4}, {"limo", 4.2e-4}};
  for (int k = 0; k < 6; ++k) {
    PlaneRegion pr;
    pr.name = "r" + std::to_string(k + 1);
    pr.center = Eigen::Vector3d(k - 2.5, 0.5 * k, 1.0);
    pr.half_size = Eigen::Vector3d(2.0, 1.5, 0.15);
    in.regions.push_back(pr);
  }
  for (std::size_t g = 0; g < rigs.size(); ++g) {
    RigEvaluation e;
    e.label = rigs[g].first;
    e.rig = g == 0 ? f->sim.initial : r.rig;
    double sum = 0.0, weighted = 0.0;
    std::size_t points = 0;
    for (int k = 0; k < 6; ++k) {
      RegionError re;
      re.name = in.regions[static_cast<std::size_t>(k)].name;
      re.points = 3000 + 500 * static_cast<std::size_t>(k);
      re.mse_m2 = rigs[g].second * (0.6 + 0.2 * k);
      re.rms_m = std::sqrt(re.mse_m2);
      sum += re.mse_m2;
      weighted += re.mse_m2 * static_cast<double>(re.points);
      points += re.points;
      for (std::size_t i = 0; i < re.points; ++i) {
        e.distances.push_back(static_cast<float>(re.rms_m * gauss(rng)));
      }
      e.regions.push_back(re);
    }
    e.mean_mse_m2 = weighted / static_cast<double>(points);
    e.mean_region_mse_m2 = sum / 6.0;
    e.truth_error = ErrorAgainst(e.rig, f->sim.truth);
    in.evaluation.push_back(e);
  }

  // Sweep: 6 voxel sizes x 7 planarities, two failed cells.
  SweepResult& sw = f->sweep;
  sw.voxel_sizes_m = {0.5, 1.0, 1.5, 2.0, 2.5, 3.0};
  sw.planarities = {0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
  for (std::size_t v = 0; v < sw.voxel_sizes_m.size(); ++v) {
    for (std::size_t p = 0; p < sw.planarities.size(); ++p) {
      SweepCell c;
      c.voxel_size_m = sw.voxel_sizes_m[v];
      c.min_planarity = sw.planarities[p];
      c.ok = !(v == 0 && p == 6) && !(v == 5 && p == 6);
      if (!c.ok) c.error = "too few planar primitives (<10) & no normals";
      c.rig = r.rig;
      const double dv = c.voxel_size_m - 1.0, dp = c.min_planarity - 0.6;
      c.mse_m2 = 4.0e-4 * (1.0 + 2.0 * dv * dv + 8.0 * dp * dp);
      c.runtime_s = 0.4 + 1.5 / c.voxel_size_m + 0.3 * c.min_planarity;
      sw.cells.push_back(c);
    }
  }
  in.sweep = &f->sweep;

  // Stability: two methods, five batches.
  StabilityResult& st = f->stability;
  st.batches = 5;
  const Rig& truth = f->sim.truth;
  for (const std::string method : {"vanilla", "limo"}) {
    const double noise = method == std::string("limo") ? 0.01 : 0.05;
    MethodSpread spread;
    spread.method = method;
    std::vector<double> rolls;
    for (int b = 0; b < 5; ++b) {
      BatchResult br;
      br.method = method;
      br.batch = b;
      br.points = 40000;
      br.ok = !(method == std::string("vanilla") && b == 3);
      if (!br.ok) {
        br.error = "solver failed <degenerate>";
        st.results.push_back(br);
        continue;
      }
      br.rig = truth;
      br.rig.extrinsic.roll_rad += noise * gauss(rng) / kRadToDeg;
      br.rig.extrinsic.pitch_rad += noise * gauss(rng) / kRadToDeg;
      br.rig.extrinsic.translation.x() += noise * 1e-2 * gauss(rng);
      br.rig.extrinsic.translation.y() += noise * 1e-2 * gauss(rng);
      for (int pass = 0; pass < 3; ++pass) {
        br.pass_starts.push_back(br.iteration_costs.size());
        const double a = 50.0 / (1 + pass * 3) * (1.0 + 0.1 * b) * (noise > 0.02 ? 1.6 : 1.0);
        for (int i = 0; i < 6; ++i) br.iteration_costs.push_back(a * (0.2 + 0.8 * std::exp(-i)));
      }
      br.runtime_s = 1.0 + 0.1 * b;
      br.truth_error = ErrorAgainst(br.rig, truth);
      rolls.push_back(br.rig.extrinsic.roll_rad * kRadToDeg);
      st.results.push_back(br);
    }
    spread.batches = rolls.size();
    spread.roll_std_deg = noise;
    spread.pitch_std_deg = noise * 1.1;
    spread.x_std_mm = noise * 10;
    spread.y_std_mm = noise * 12;
    spread.roll_range_deg = 3 * noise;
    spread.pitch_range_deg = 3 * noise;
    spread.x_range_mm = 30 * noise;
    spread.y_range_mm = 30 * noise;
    spread.mean_runtime_s = 1.2;
    st.spread.push_back(spread);
  }
  in.stability = &f->stability;
  f->setup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return f;
}

const Fixture& Shared() {
  static const Fixture* f = MakeFixture();
  return *f;
}

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::path(testing::TempDir()) / ("limo_report_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string ReadFile(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// ---------------------------------------------------------------------------------------------
// PNG

std::uint32_t U32(const std::string& s, std::size_t at) {
  return (static_cast<std::uint32_t>(static_cast<std::uint8_t>(s[at])) << 24) |
         (static_cast<std::uint32_t>(static_cast<std::uint8_t>(s[at + 1])) << 16) |
         (static_cast<std::uint32_t>(static_cast<std::uint8_t>(s[at + 2])) << 8) |
         static_cast<std::uint32_t>(static_cast<std::uint8_t>(s[at + 3]));
}

struct Chunk {
  std::string type, data;
};

/// Splits a PNG into chunks, checking the signature, every length and CRC-32, and IEND last.
std::vector<Chunk> ParsePng(const std::string& png) {
  std::vector<Chunk> chunks;
  EXPECT_GE(png.size(), 8u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  std::size_t p = 8;
  while (p + 12 <= png.size()) {
    const std::uint32_t len = U32(png, p);
    EXPECT_LE(p + 12 + len, png.size());
    if (p + 12 + len > png.size()) break;
    Chunk c{png.substr(p + 4, 4), png.substr(p + 8, len)};
    const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(png.data() + p + 4), len + 4);
    EXPECT_EQ(U32(png, p + 8 + len), static_cast<std::uint32_t>(crc)) << "CRC of " << c.type;
    chunks.push_back(c);
    p += 12 + len;
  }
  EXPECT_EQ(p, png.size());
  EXPECT_FALSE(chunks.empty());
  if (!chunks.empty()) {
    EXPECT_EQ(chunks.front().type, "IHDR");
    EXPECT_EQ(chunks.back().type, "IEND");
    EXPECT_TRUE(chunks.back().data.empty());
  }
  return chunks;
}

std::string Inflate(const std::vector<Chunk>& chunks, std::size_t expected) {
  std::string idat;
  for (const auto& c : chunks) {
    if (c.type == "IDAT") idat += c.data;
  }
  std::string raw(expected + 16, '\0');
  uLongf size = static_cast<uLongf>(raw.size());
  const int rc = uncompress(reinterpret_cast<Bytef*>(raw.data()),
                            &size,
                            reinterpret_cast<const Bytef*>(idat.data()),
                            static_cast<uLong>(idat.size()));
  EXPECT_EQ(rc, Z_OK);
  raw.resize(size);
  return raw;
}

/// Undoes the PNG row filters (bpp bytes per pixel).
std::vector<std::uint8_t> Unfilter(const std::string& raw, int width, int height, int bpp) {
  const std::size_t stride = static_cast<std::size_t>(width) * bpp;
  std::vector<std::uint8_t> out(stride * height, 0);
  EXPECT_EQ(raw.size(), (stride + 1) * height);
  if (raw.size() != (stride + 1) * height) return out;
  for (int y = 0; y < height; ++y) {
    const int filter = static_cast<std::uint8_t>(raw[y * (stride + 1)]);
    EXPECT_LE(filter, 4);
    for (std::size_t i = 0; i < stride; ++i) {
      const int x = static_cast<std::uint8_t>(raw[y * (stride + 1) + 1 + i]);
      const int a = i >= static_cast<std::size_t>(bpp) ? out[y * stride + i - bpp] : 0;
      const int b = y > 0 ? out[(y - 1) * stride + i] : 0;
      const int c =
          (y > 0 && i >= static_cast<std::size_t>(bpp)) ? out[(y - 1) * stride + i - bpp] : 0;
      int pred = 0;
      if (filter == 1) pred = a;
      if (filter == 2) pred = b;
      if (filter == 3) pred = (a + b) / 2;
      if (filter == 4) {
        const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
        pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
      }
      out[y * stride + i] = static_cast<std::uint8_t>((x + pred) & 0xFF);
    }
  }
  return out;
}

TEST(Png, RgbaRoundTripsThroughZlib) {
  const int w = 37, h = 23;
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(w) * h * 4);
  std::mt19937 rng(3);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &rgba[(static_cast<std::size_t>(y) * w + x) * 4];
      p[0] = static_cast<std::uint8_t>(x * 7);
      p[1] = static_cast<std::uint8_t>(y * 11);
      p[2] = static_cast<std::uint8_t>((x < 10) ? rng() : 128);  // noise and flat parts
      p[3] = static_cast<std::uint8_t>(255 - x);
    }
  }
  const std::string png = detail::EncodePngRgba(w, h, rgba);
  const auto chunks = ParsePng(png);
  ASSERT_GE(chunks.size(), 3u);
  const std::string& ihdr = chunks[0].data;
  ASSERT_EQ(ihdr.size(), 13u);
  EXPECT_EQ(U32(ihdr, 0), static_cast<std::uint32_t>(w));
  EXPECT_EQ(U32(ihdr, 4), static_cast<std::uint32_t>(h));
  EXPECT_EQ(ihdr[8], 8);   // bit depth
  EXPECT_EQ(ihdr[9], 6);   // RGBA
  EXPECT_EQ(ihdr[10], 0);  // deflate
  EXPECT_EQ(ihdr[11], 0);
  EXPECT_EQ(ihdr[12], 0);  // not interlaced
  const std::string raw = Inflate(chunks, (static_cast<std::size_t>(w) * 4 + 1) * h);
  EXPECT_EQ(Unfilter(raw, w, h, 4), rgba);
}

TEST(Png, IndexedHasPaletteTransparencyAndExactPixels) {
  const int w = 16, h = 5;
  std::vector<std::uint8_t> idx(static_cast<std::size_t>(w) * h);
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<std::uint8_t>(i % 3);
  const std::vector<detail::PaletteEntry> palette = {
      {255, 255, 255, 0}, {10, 20, 30, 255}, {200, 100, 50, 255}};
  const std::string png = detail::EncodePngIndexed(w, h, idx, palette);
  const auto chunks = ParsePng(png);
  ASSERT_EQ(chunks.size(), 5u);
  EXPECT_EQ(chunks[0].data[9], 3);  // indexed colour
  EXPECT_EQ(chunks[1].type, "PLTE");
  EXPECT_EQ(chunks[1].data, std::string("\xff\xff\xff\x0a\x14\x1e\xc8\x64\x32", 9));
  EXPECT_EQ(chunks[2].type, "tRNS");
  EXPECT_EQ(chunks[2].data, std::string("\x00", 1));  // only entry 0 is not opaque
  EXPECT_EQ(chunks[3].type, "IDAT");
  EXPECT_EQ(Unfilter(Inflate(chunks, (w + 1) * h), w, h, 1), idx);
  // Opaque palettes need no tRNS.
  const auto opaque = ParsePng(
      detail::EncodePngIndexed(w, h, std::vector<std::uint8_t>(w * h, 0), {{1, 2, 3, 255}}));
  ASSERT_EQ(opaque.size(), 4u);
  EXPECT_EQ(opaque[2].type, "IDAT");
}

TEST(Png, RejectsBadInput) {
  EXPECT_THROW(detail::EncodePngRgba(0, 5, {}), Error);
  EXPECT_THROW(detail::EncodePngRgba(2, 2, std::vector<std::uint8_t>(15)), Error);
  EXPECT_THROW(detail::EncodePngIndexed(2, 1, {0, 1}, {{0, 0, 0, 255}}), Error);  // index 1
  EXPECT_THROW(detail::EncodePngIndexed(1, 1, {0}, {}), Error);
  try {
    detail::EncodePngRgba(-1, 1, {});
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
  }
}

TEST(Png, Base64MatchesRfc4648) {
  EXPECT_EQ(detail::Base64(""), "");
  EXPECT_EQ(detail::Base64("f"), "Zg==");
  EXPECT_EQ(detail::Base64("fo"), "Zm8=");
  EXPECT_EQ(detail::Base64("foo"), "Zm9v");
  EXPECT_EQ(detail::Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(detail::Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(detail::Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(detail::Base64(std::string("\xff\x00\xfe", 3)), "/wD+");
  EXPECT_EQ(detail::PngDataUri("foo"), "data:image/png;base64,Zm9v");
}

// ---------------------------------------------------------------------------------------------
// Plot helpers

TEST(Svg, FormattingAndEscaping) {
  EXPECT_EQ(detail::Escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  EXPECT_EQ(detail::Fixed(1.23456, 2), "1.23");
  EXPECT_EQ(detail::Fixed(-0.0001, 2), "0.00");
  EXPECT_EQ(detail::Fixed(std::nan(""), 2), "n/a");
  EXPECT_EQ(detail::Fixed(HUGE_VAL, 2), "n/a");
  EXPECT_EQ(detail::Sci(0.000123, 2), "1.23e-04");
  EXPECT_EQ(detail::Rgb({255, 0, 16}).Hex(), "#ff0010");
}

TEST(Svg, NiceTicksAndRanges) {
  EXPECT_EQ(detail::NiceTicks(0.0, 10.0, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  const auto t = detail::NiceTicks(-0.37, 0.52, 4);
  ASSERT_FALSE(t.empty());
  EXPECT_DOUBLE_EQ(t.front(), -0.2);
  EXPECT_DOUBLE_EQ(t.back(), 0.4);
  EXPECT_EQ(detail::LogTicks(1e-4, 1.0), (std::vector<double>{1e-4, 1e-3, 1e-2, 1e-1, 1.0}));
  EXPECT_EQ(detail::LogTicks(1.0, 10.0), (std::vector<double>{1, 2, 5, 10}));
  double lo = 3e-4, hi = 2e-2;
  detail::NiceRange(&lo, &hi, true);
  EXPECT_DOUBLE_EQ(lo, 1e-4);
  EXPECT_DOUBLE_EQ(hi, 1e-1);
  lo = 0.13;
  hi = 0.97;
  detail::NiceRange(&lo, &hi, false);
  EXPECT_NEAR(lo, 0.0, 1e-12);
  EXPECT_NEAR(hi, 1.0, 1e-12);
  lo = hi = 5.0;  // degenerate
  detail::NiceRange(&lo, &hi, false);
  EXPECT_LT(lo, 5.0);
  EXPECT_GT(hi, 5.0);
}

TEST(Svg, PlotHasAxesLegendAndSkipsNonFinitePoints) {
  detail::Plot p("demo", 400, 300);
  p.title = "demo <plot>";
  p.x.lo = 0;
  p.x.hi = 10;
  p.x.label = "x [m]";
  p.y.log = true;
  p.y.lo = 1e-3;
  p.y.hi = 1;
  p.y.label = "cost";
  p.Line({0, 1, 2, 3}, {0.5, std::nan(""), -1.0, 0.01}, detail::SeriesColor(0));
  p.Legend({{"a & b", detail::SeriesColor(0), false, false},
            {"c", detail::SeriesColor(1), true, false}});
  const std::string svg = p.Render();
  EXPECT_TRUE(HasPlot(svg, "demo"));
  EXPECT_EQ(TagBalance(svg), "");
  EXPECT_NE(svg.find("demo &lt;plot&gt;"), std::string::npos);
  EXPECT_NE(svg.find("a &amp; b"), std::string::npos);
  EXPECT_NE(svg.find(">x [m]<"), std::string::npos);
  EXPECT_NE(svg.find(">0.001<"), std::string::npos);  // log tick label
  EXPECT_EQ(NonFiniteWord(svg), "");
  // The line breaks at the NaN and the non-positive value: two moves, no line-to.
  EXPECT_EQ(Count(svg, "<path d=\"M"), 1u);
  EXPECT_NE(svg.find(" M"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// The report

TEST(Report, ShowsEveryPlotOfAFullRun) {
  const Fixture& f = Shared();
  std::cout << "[ info ] simulate + calibrate + inputs: " << f.setup_s << " s; cloud samples "
            << f.input.before.points.size() << " + " << f.input.after.points.size() << " points\n";
  const std::string html = RenderReport(f.input);
  for (const auto& id : kAllPlots) EXPECT_TRUE(HasPlot(html, id)) << id;
  EXPECT_EQ(TagBalance(html), "");
  EXPECT_EQ(Count(html, "<svg"), Count(html, "</svg>"));
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  // The result table and the verdict.
  for (const char* s : {"roll [deg]",
                        "pitch [deg]",
                        "x [mm]",
                        "y [mm]",
                        "yaw [deg]",
                        "z [mm]",
                        "1-sigma",
                        "observability",
                        "truth",
                        "gauge",
                        "class=\"badge"}) {
    EXPECT_NE(html.find(s), std::string::npos) << s;
  }
  // The colour bars and the colouring toggle.
  EXPECT_NE(html.find("height z [m]"), std::string::npos);
  EXPECT_NE(html.find("motor angle [deg]"), std::string::npos);
  EXPECT_NE(html.find("id=\"colour-angle\""), std::string::npos);
  // Normal counts in the titles.
  const Diagnostics& d = f.result.diagnostics;
  EXPECT_NE(html.find(std::to_string(d.normals_before.size()) + " primitives before, " +
                      std::to_string(d.normals_after.size()) + " after homogenization"),
            std::string::npos);
  // Every cloud view is a PNG that decodes.
  const std::vector<std::string> images = DataUris(html);
  ASSERT_FALSE(images.empty());
  {
    const std::string& b64 = images.front();  // decode the first fully
    std::string bin;
    static const std::string kAlpha =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::uint32_t acc = 0;
    int bits = 0;
    for (const char c : b64) {
      if (c == '=') break;
      acc = (acc << 6) | static_cast<std::uint32_t>(kAlpha.find(c));
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        bin.push_back(static_cast<char>((acc >> bits) & 0xFF));
      }
    }
    const auto chunks = ParsePng(bin);
    ASSERT_FALSE(chunks.empty());
    EXPECT_EQ(U32(chunks[0].data, 0), 600u);
    EXPECT_EQ(U32(chunks[0].data, 4), 600u);  // the top view is square
  }
  EXPECT_EQ(images.size(), 8u);  // 4 views x (height, motor angle)
}

TEST(Report, IsSelfContainedAndHasOnlyFiniteNumbers) {
  const std::string html = RenderReport(Shared().input);
  std::string rest = html;
  const std::string ns = "xmlns=\"http://www.w3.org/2000/svg\"";
  for (std::size_t p = rest.find(ns); p != std::string::npos; p = rest.find(ns))
    rest.erase(p, ns.size());
  EXPECT_EQ(rest.find("http://"), std::string::npos);
  EXPECT_EQ(rest.find("https://"), std::string::npos);
  EXPECT_EQ(rest.find("<link"), std::string::npos);
  EXPECT_EQ(rest.find("<script"), std::string::npos);
  EXPECT_EQ(rest.find("@import"), std::string::npos);
  EXPECT_EQ(rest.find("url(http"), std::string::npos);
  EXPECT_EQ(rest.find(" src="), std::string::npos);
  // Every href is internal: a fragment or an inline image.
  for (const std::string& v : Hrefs(html)) {
    EXPECT_TRUE(v.rfind("#", 0) == 0 || v.rfind(kDataPrefix, 0) == 0) << v.substr(0, 60);
  }
  EXPECT_EQ(NonFiniteWord(WithoutDataUris(html)), "");
}

TEST(Report, EscapesText) {
  const Fixture& f = Shared();
  CalibrationResult r = f.result;
  r.warnings.push_back("bad <script>alert('x')</script> & \"quotes\"");
  ReportInput in = f.input;
  in.result = &r;
  in.title = "A & B <i>";
  in.command = "limo calibrate --rig \"a b.yaml\" <in >out";
  in.evaluation[0].label = "<b>initial</b>";
  const std::string html = RenderReport(in);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_NE(
      html.find("bad &lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; &quot;quotes&quot;"),
      std::string::npos);
  EXPECT_NE(html.find("<title>A &amp; B &lt;i&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("&lt;in &gt;out"), std::string::npos);
  EXPECT_EQ(html.find("<b>initial</b>"), std::string::npos);
  EXPECT_NE(html.find("&lt;b&gt;initial&lt;/b&gt;"), std::string::npos);
  EXPECT_EQ(TagBalance(html), "");
}

TEST(Report, OverallVerdictFollowsTheWorstParameter) {
  const Fixture& f = Shared();
  CalibrationResult r = f.result;
  r.uncertainty.parameters = {Parameter::kRoll, Parameter::kPitch, Parameter::kX, Parameter::kY};
  r.uncertainty.stddev = {0.001, 0.002, 0.0001, 0.0002};
  ReportInput in = f.input;
  in.result = &r;
  r.uncertainty.verdict = {
      ParameterVerdict::kOk, ParameterVerdict::kOk, ParameterVerdict::kOk, ParameterVerdict::kOk};
  EXPECT_NE(RenderReport(in).find("<span class=\"badge ok\">ok</span>"), std::string::npos);
  r.uncertainty.verdict = {
      ParameterVerdict::kOk, ParameterVerdict::kWeak, ParameterVerdict::kOk, ParameterVerdict::kOk};
  EXPECT_NE(RenderReport(in).find("<span class=\"badge weak\">weak</span>"), std::string::npos);
  r.uncertainty.verdict = {ParameterVerdict::kOk,
                           ParameterVerdict::kWeak,
                           ParameterVerdict::kUnconstrained,
                           ParameterVerdict::kOk};
  const std::string html = RenderReport(in);
  EXPECT_NE(html.find("<span class=\"badge bad\">unconstrained/degenerate</span>"),
            std::string::npos);
  EXPECT_NE(html.find("<td class=\"v-bad\">unconstrained</td>"), std::string::npos);
  // Sigmas in display units (x 0.1 mm, roll 0.001 deg) next to each parameter's verdict.
  const std::string x = ResultRow(html, "x [mm]"), roll = ResultRow(html, "roll [deg]");
  EXPECT_NE(x.find("<td class=\"num\">0.10</td><td class=\"v-bad\">unconstrained</td>"),
            std::string::npos)
      << x;
  EXPECT_NE(roll.find("<td class=\"num\">0.0010</td><td class=\"v-ok\">ok</td>"), std::string::npos)
      << roll;
  EXPECT_NE(ResultRow(html, "yaw [deg]").find("gauge"), std::string::npos);
  EXPECT_NE(ResultRow(html, "z [mm]").find("held"), std::string::npos);
  // An estimated time offset gets its row.
  EXPECT_EQ(ResultRow(html, "time offset [ms]"), "");
  r.time_offset_estimated = true;
  r.uncertainty.parameters.push_back(Parameter::kTimeOffset);
  r.uncertainty.stddev.push_back(0.0005);
  r.uncertainty.verdict.push_back(ParameterVerdict::kOk);
  in.calibrated.motor.time_offset_s = 0.0021;
  const std::string dt = ResultRow(RenderReport(in), "time offset [ms]");
  EXPECT_NE(dt.find("<td class=\"num\">2.100</td>"), std::string::npos) << dt;
  EXPECT_NE(dt.find("<td class=\"num\">0.500</td><td class=\"v-ok\">ok</td>"), std::string::npos)
      << dt;
}

TEST(Report, LeavesOutPartsWithoutData) {
  const Fixture& f = Shared();
  ReportInput in = f.input;
  in.sweep = nullptr;
  std::string html = RenderReport(in);
  EXPECT_FALSE(HasPlot(html, "sweep-error"));
  EXPECT_FALSE(HasPlot(html, "sweep-runtime"));
  EXPECT_TRUE(HasPlot(html, "stability-params"));
  in.stability = nullptr;
  html = RenderReport(in);
  EXPECT_FALSE(HasPlot(html, "stability-params"));
  EXPECT_FALSE(HasPlot(html, "stability-cost"));
  EXPECT_TRUE(HasPlot(html, "cost"));
  in.before = CloudSample{};
  html = RenderReport(in);
  EXPECT_FALSE(HasPlot(html, "cloud-top-before"));
  EXPECT_TRUE(HasPlot(html, "cloud-top-after"));
  in.after = CloudSample{};
  in.evaluation.clear();
  in.result = nullptr;
  html = RenderReport(in);
  for (const auto& id : kAllPlots) EXPECT_FALSE(HasPlot(html, id)) << id;
  EXPECT_NE(html.find("roll [deg]"), std::string::npos);  // the rigs are still shown
  EXPECT_EQ(TagBalance(html), "");
  // A default input renders too.
  html = RenderReport(ReportInput{});
  EXPECT_EQ(TagBalance(html), "");
  EXPECT_EQ(Count(html, "data-plot="), 0u);
  // Empty iteration costs and diagnostics: no cost / normals plots from a bare result.
  CalibrationResult bare;
  in = ReportInput{};
  in.result = &bare;
  html = RenderReport(in);
  EXPECT_FALSE(HasPlot(html, "cost"));
  EXPECT_FALSE(HasPlot(html, "normals-before"));
  EXPECT_EQ(TagBalance(html), "");
}

TEST(Report, HandlesDegenerateData) {
  const Fixture& f = Shared();
  ReportInput in = f.input;
  // Non-finite and degenerate values everywhere: nothing non-finite reaches the page.
  CalibrationResult r = f.result;
  r.passes.resize(1);
  r.passes[0].iteration_costs = {std::nan(""), 0.0, -1.0, HUGE_VAL};
  r.uncertainty.stddev.assign(r.uncertainty.parameters.size(), std::nan(""));
  r.diagnostics.normals_before = {
      Eigen::Vector3f::Zero(), Eigen::Vector3f(0, 0, -1), Eigen::Vector3f(std::nanf(""), 0, 0)};
  r.diagnostics.normals_after.clear();
  in.result = &r;
  in.before.points.assign(10, Eigen::Vector3f(1, 2, 3));  // all in one place
  in.before.motor_angle.clear();                          // no angles: height colouring only
  in.after.points = {Eigen::Vector3f(std::nanf(""), 0, 0), Eigen::Vector3f(1, 1, 1)};
  in.after.motor_angle = {0.0f, 1.0f};
  in.evaluation.resize(1);
  in.evaluation[0].distances = {0.0f, 0.0f, std::nanf("")};
  in.evaluation[0].regions[0].mse_m2 = 0.0;
  SweepResult sw = f.sweep;
  for (auto& c : sw.cells) c.ok = false;
  in.sweep = &sw;
  SweepResult bad = f.sweep;
  bad.cells.pop_back();
  StabilityResult st = f.stability;
  for (auto& b : st.results) b.ok = false;
  in.stability = &st;
  std::string html = RenderReport(in);
  EXPECT_EQ(TagBalance(html), "");
  EXPECT_EQ(NonFiniteWord(WithoutDataUris(html)), "");
  EXPECT_TRUE(HasPlot(html, "cloud-top-before"));
  in.sweep = &bad;  // inconsistent: a note, no plots
  html = RenderReport(in);
  EXPECT_FALSE(HasPlot(html, "sweep-error"));
  EXPECT_NE(html.find("inconsistent"), std::string::npos);
}

/// The element of the document that starts at `open` (e.g. "<section id=\"trust\">") up to the
/// first `close` after it ("" if there is none).
std::string Element(const std::string& html, const std::string& open, const std::string& close) {
  const std::size_t p = html.find(open);
  if (p == std::string::npos) return "";
  const std::size_t e = html.find(close, p);
  return e == std::string::npos ? "" : html.substr(p, e + close.size() - p);
}

TEST(Report, TrustSectionPlotsTheBenchmarkAndItsCoverage) {
  const Fixture& f = Shared();
  const std::vector<detail::BenchmarkPoint> points = detail::BenchmarkPoints();
  ASSERT_FALSE(points.empty()) << "src/report/benchmark_calibration.inc has no entries";
  ASSERT_FALSE(detail::BenchmarkConditions().empty());
  for (const auto& b : points) {
    ASSERT_GE(b.parameter, 0);
    ASSERT_LE(b.parameter, 3);
    ASSERT_GT(b.sigma, 0.0);
    ASSERT_GE(b.error, 0.0);
    ASSERT_GE(b.condition, 0);
    ASSERT_LT(static_cast<std::size_t>(b.condition), detail::BenchmarkConditions().size());
    ASSERT_LT(static_cast<std::size_t>(b.scene), detail::BenchmarkScenes().size());
  }
  const std::string html = RenderReport(f.input);
  // After the result section, in the navigation, with both panels inside one figure.
  const std::size_t result = html.find("<section id=\"result\">");
  const std::size_t trust = html.find("<section id=\"trust\">");
  ASSERT_NE(trust, std::string::npos);
  EXPECT_LT(result, trust);
  EXPECT_LT(trust, html.find("<section id=\"clouds\">"));
  EXPECT_NE(html.find("<a href=\"#trust\">"), std::string::npos);
  const std::string section = Element(html, "<section id=\"trust\">", "</section>");
  EXPECT_NE(section.find("<h2>Trust: the 1-sigma against the benchmark</h2>"), std::string::npos);
  for (const char* id : {"trust", "trust-rotation", "trust-translation"})
    EXPECT_TRUE(HasPlot(section, id)) << id;
  EXPECT_EQ(TagBalance(section), "");
  // Every embedded point is drawn once: one circle each, plus two per ringed marker of this run.
  const std::size_t own = Count(section, "class=\"this-run\"");
  EXPECT_EQ(Count(section, "<circle"), points.size() + 2 * own);
  // The caption's numbers are the table's, computed here independently.
  const std::string caption = Element(section, "<figcaption>", "</figcaption>");
  EXPECT_NE(caption.find("over all " + std::to_string(points.size()) + " (run, parameter) pairs"),
            std::string::npos)
      << caption;
  std::vector<double> z;
  std::size_t beyond3 = 0;
  for (const auto& b : points) {
    z.push_back(b.error / b.sigma);
    beyond3 += z.back() > 3.0 ? 1 : 0;
  }
  std::sort(z.begin(), z.end());
  const double pos = 0.95 * static_cast<double>(z.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(pos), hi = std::min(lo + 1, z.size() - 1);
  const double p95 = z[lo] + (pos - static_cast<double>(lo)) * (z[hi] - z[lo]);
  const detail::Coverage c = detail::CoverageOf(points, 0, 3);
  EXPECT_EQ(c.count, points.size());
  EXPECT_DOUBLE_EQ(c.p95, p95);
  EXPECT_DOUBLE_EQ(c.max, z.back());
  EXPECT_EQ(c.beyond3, beyond3);
  EXPECT_NE(
      caption.find("95th percentile " + detail::Fixed(p95, 2) + ", max " +
                   detail::Fixed(z.back(), 2) + ", " + std::to_string(beyond3) + " beyond 3 sigma"),
      std::string::npos)
      << caption;
  EXPECT_EQ(detail::CoverageOf(points, 0, 1).count + detail::CoverageOf(points, 2, 3).count,
            points.size());
  EXPECT_NE(caption.find("cluster-robust sandwich"), std::string::npos);
  EXPECT_NE(caption.find("sigma_scale"), std::string::npos);
  EXPECT_NE(caption.find("docs/trust.md"), std::string::npos);
  // The lines |error| = 1, 2, 3 sigma in each panel.
  for (const char* k : {">1\u03c3</text>", ">2\u03c3</text>", ">3\u03c3</text>"})
    EXPECT_EQ(Count(section, k), 2u) << k;
  // No result: no section; a bare result: the section with the benchmark alone.
  ReportInput in = f.input;
  in.result = nullptr;
  EXPECT_EQ(RenderReport(in).find("id=\"trust\""), std::string::npos);
  CalibrationResult bare;
  in.result = &bare;
  const std::string b = Element(RenderReport(in), "<section id=\"trust\">", "</section>");
  EXPECT_TRUE(HasPlot(b, "trust-rotation"));
  EXPECT_EQ(Count(b, "class=\"this-run\""), 0u);
  EXPECT_EQ(Count(b, "<circle"), points.size());
  EXPECT_EQ(NonFiniteWord(b), "");
}

TEST(Report, TrustSectionShowsThisRunsOwnErrorsWithATruth) {
  const Fixture& f = Shared();
  CalibrationResult r = f.result;
  r.uncertainty.parameters = {Parameter::kRoll, Parameter::kPitch, Parameter::kX, Parameter::kY};
  r.uncertainty.stddev = {0.002, 0.001, 0.0003, 0.0004};  // deg, deg, m, m
  r.uncertainty.stddev_independent = {0.001, 0.0005, 0.0001, 0.0002};
  r.uncertainty.verdict.assign(4, ParameterVerdict::kOk);
  r.uncertainty.covariance_model = "cluster_robust";
  r.uncertainty.clusters = 321;
  r.uncertainty.bins = 36;
  ReportInput in = f.input;
  in.result = &r;
  ASSERT_TRUE(in.truth.has_value());
  in.calibrated = *in.truth;
  in.calibrated.extrinsic.roll_rad += 0.004 / kRadToDeg;  // 2 sigma
  in.calibrated.extrinsic.translation.y() -= 0.0012;      // 3 sigma
  std::string section = Element(RenderReport(in), "<section id=\"trust\">", "</section>");
  const std::string rot = Element(section, "data-plot=\"trust-rotation\"", "</svg>");
  const std::string tra = Element(section, "data-plot=\"trust-translation\"", "</svg>");
  // One ringed marker per parameter, in its panel, and its sigma as a vertical line.
  EXPECT_EQ(Count(rot, "class=\"this-run\""), 2u);
  EXPECT_EQ(Count(tra, "class=\"this-run\""), 2u);
  for (const char* p : {"roll", "pitch"})
    EXPECT_NE(rot.find("data-parameter=\"" + std::string(p) + "\""), std::string::npos) << p;
  for (const char* p : {"x", "y"})
    EXPECT_NE(tra.find("data-parameter=\"" + std::string(p) + "\""), std::string::npos) << p;
  EXPECT_NE(rot.find("this run: roll 1-sigma and |error|"), std::string::npos);
  EXPECT_NE(tra.find("this run: y 1-sigma and |error|"), std::string::npos);
  EXPECT_EQ(Count(section, "<circle"), detail::BenchmarkPoints().size() + 8u);
  // This run's table: sigma, the independent one, their ratio, |error| and |error| / sigma.
  const std::string roll = ResultRow(section, "roll [deg]"), y = ResultRow(section, "y [mm]");
  EXPECT_NE(roll.find("<td class=\"num\">0.0020</td><td class=\"num\">0.0010</td>"
                      "<td class=\"num\">2.00</td><td class=\"num\">0.0040</td>"
                      "<td class=\"num\">2.00</td>"),
            std::string::npos)
      << roll;
  EXPECT_NE(y.find("<td class=\"num\">1.20</td><td class=\"num\">3.00</td>"), std::string::npos)
      << y;
  EXPECT_NE(section.find("This run: cluster_robust over 321 clusters and 36 motor-angle bins."),
            std::string::npos);
  EXPECT_EQ(TagBalance(section), "");
  EXPECT_EQ(NonFiniteWord(section), "");
  // An unconstrained parameter and a non-finite sigma are not drawn; without a truth, no markers.
  r.uncertainty.verdict[2] = ParameterVerdict::kUnconstrained;
  r.uncertainty.stddev[1] = std::nan("");
  section = Element(RenderReport(in), "<section id=\"trust\">", "</section>");
  EXPECT_EQ(Count(section, "class=\"this-run\""), 2u);
  EXPECT_EQ(section.find("data-parameter=\"x\""), std::string::npos);
  EXPECT_EQ(section.find("data-parameter=\"pitch\""), std::string::npos);
  EXPECT_NE(section.find("not drawn"), std::string::npos);
  EXPECT_EQ(NonFiniteWord(section), "");
  in.truth.reset();
  section = Element(RenderReport(in), "<section id=\"trust\">", "</section>");
  EXPECT_EQ(Count(section, "class=\"this-run\""), 0u);
  EXPECT_NE(section.find("this run: roll 1-sigma"), std::string::npos);
  EXPECT_EQ(section.find("|error|</th>"), std::string::npos);
}

TEST(Report, IsDeterministicAndSmall) {
  const Fixture& f = Shared();
  const std::string a = RenderReport(f.input);
  const ReportInput copy = f.input;
  const std::string b = RenderReport(copy);
  EXPECT_EQ(a, b);
  std::cout << "[ info ] report size: " << a.size() << " bytes for " << f.input.before.points.size()
            << " + " << f.input.after.points.size() << " cloud points\n";
  EXPECT_LT(a.size(), 3u * 1024 * 1024);
  EXPECT_GT(f.input.before.points.size() + f.input.after.points.size(), 100000u);
}

TEST(WriteReport, WritesAtomicallyAndThrowsIo) {
  const Fixture& f = Shared();
  TempDir dir("write");
  const fs::path path = dir.path / "report.html";
  {
    std::ofstream old(path);
    old << "old content";
  }
  WriteReport(path.string(), f.input);
  EXPECT_EQ(ReadFile(path), RenderReport(f.input));
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir.path)) {
    ++files;
    EXPECT_EQ(e.path().filename(), "report.html");
  }
  EXPECT_EQ(files, 1u);  // no temporary left
  try {
    WriteReport((dir.path / "missing" / "report.html").string(), f.input);
    ADD_FAILURE() << "no exception";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kIo);
  }
}

// ---------------------------------------------------------------------------------------------
// Headless Chromium

const char* ChromiumPath() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (::access(p, X_OK) == 0) return p;
  }
  return nullptr;
}

struct ChromiumRun {
  int exit_code = -1;
  std::string stdout_text;
  std::string log;
  /// Console messages (Chromium logs them to stderr as "...:CONSOLE..." lines): console.*
  /// calls, uncaught exceptions, and SVG/HTML attribute parse errors.
  std::vector<std::string> console;
};

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// Runs headless Chromium on a file with `mode` ("--dump-dom" or "--screenshot=<png>").
ChromiumRun RunChromium(const fs::path& html, const std::string& mode, const fs::path& work) {
  ChromiumRun run;
  const fs::path home = work / "home", profile = work / "profile";
  fs::create_directories(home);
  const fs::path out = work / "stdout.txt", err = work / "stderr.txt";
  const std::string cmd =
      "HOME=" + Quote(home.string()) + " XDG_CONFIG_HOME=" + Quote(home.string()) +
      " XDG_CACHE_HOME=" + Quote(home.string()) + " timeout 60 " + ChromiumPath() +
      " --headless=new --no-sandbox --disable-gpu --no-first-run --no-default-browser-check"
      " --disable-dev-shm-usage --disable-extensions --disable-background-networking "
      "--enable-logging=stderr --v=0"
      " --user-data-dir=" +
      Quote(profile.string()) + " --window-size=1280,4000 --virtual-time-budget=3000 " + mode +
      " " + Quote("file://" + html.string()) + " > " + Quote(out.string()) + " 2> " +
      Quote(err.string()) + " < /dev/null";
  const int status = std::system(cmd.c_str());
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.stdout_text = ReadFile(out);
  run.log = ReadFile(err);
  std::istringstream lines(run.log);
  for (std::string line; std::getline(lines, line);) {
    if (line.find(":CONSOLE") != std::string::npos) run.console.push_back(line);
  }
  return run;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

#define REQUIRE_CHROMIUM()                                                             \
  if (!ChromiumPath()) {                                                               \
    FAIL() << "headless Chromium is required for this test: apt-get install chromium"; \
  }

TEST(Chromium, RendersTheReportWithEveryPlotAndNoConsoleMessage) {
  REQUIRE_CHROMIUM();
  const Fixture& f = Shared();
  TempDir dir("chromium");
  const fs::path html = dir.path / "report.html";
  WriteReport(html.string(), f.input);
  const ChromiumRun dom = RunChromium(html, "--dump-dom", dir.path);
  ASSERT_EQ(dom.exit_code, 0) << dom.log;
  EXPECT_NE(dom.stdout_text.find("</html>"), std::string::npos);
  for (const auto& id : kAllPlots) EXPECT_TRUE(HasPlot(dom.stdout_text, id)) << id;
  EXPECT_EQ(Count(dom.stdout_text, "<svg"), Count(ReadFile(html), "<svg"));
  EXPECT_TRUE(dom.console.empty()) << "console messages:\n" << Join(dom.console);

  const fs::path shot = dir.path / "shot.png";
  const ChromiumRun s = RunChromium(html, "--screenshot=" + Quote(shot.string()), dir.path);
  ASSERT_EQ(s.exit_code, 0) << s.log;
  EXPECT_TRUE(s.console.empty()) << Join(s.console);
  ASSERT_TRUE(fs::exists(shot));
  const std::string png = ReadFile(shot);
  EXPECT_GT(png.size(), 100u * 1024) << "screenshot too small to show the plots";
  ASSERT_GE(png.size(), 24u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(U32(png, 16), 1280u);  // IHDR width
  if (const char* keep = std::getenv("LIMO_REPORT_KEEP")) {
    fs::copy_file(html, fs::path(keep) / "report.html", fs::copy_options::overwrite_existing);
    fs::copy_file(shot, fs::path(keep) / "report.png", fs::copy_options::overwrite_existing);
  }
}

TEST(Chromium, ConsoleCheckCatchesErrors) {
  REQUIRE_CHROMIUM();
  TempDir dir("chromium_negative");
  // A page that logs an error, and one with an SVG attribute Chromium cannot parse.
  const fs::path a = dir.path / "console_error.html";
  std::ofstream(a) << "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>x</title></head>"
                      "<body><svg data-plot=\"x\"></svg><script>console.error('limo-negative-"
                      "control')</script></body></html>\n";
  const ChromiumRun ra = RunChromium(a, "--dump-dom", dir.path);
  EXPECT_EQ(ra.exit_code, 0) << ra.log;
  ASSERT_EQ(ra.console.size(), 1u) << ra.log;
  EXPECT_NE(ra.console[0].find("limo-negative-control"), std::string::npos);
  EXPECT_TRUE(HasPlot(ra.stdout_text, "x"));

  const fs::path b = dir.path / "bad_svg.html";
  std::ofstream(b) << "<!DOCTYPE html><html><body><svg width=\"10\" height=\"10\">"
                      "<rect width=\"NaN\" height=\"-1\"/></svg></body></html>\n";
  const ChromiumRun rb = RunChromium(b, "--dump-dom", dir.path);
  EXPECT_EQ(rb.exit_code, 0) << rb.log;
  EXPECT_GE(rb.console.size(), 1u) << rb.log;
}

}  // namespace
}  // namespace limo
