// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Basin benchmark: how far off may the initial guess be? Produces the tables of docs/basin.md
// (./scripts/bench_basin.sh). Two modes:
//  - --grid (issue 15, item 3): per named condition (bench/conditions.hpp) and scene, the
//    calibration runs first from the truth (the reference run), then from starts displaced in
//    roll, pitch, x and y at once: every sign combination of (+-a deg, +-a deg, +-b m, +-b m) for
//    each magnitude pair (a, b), and optionally random draws uniform in the largest 4-D box. A
//    run succeeds when it ends within 0.01 deg (roll, pitch) and 0.5 mm (x, y) of the reference
//    run's result, throws nothing and its verdict is not degenerate. One markdown table per
//    condition, a summary line, and with --csv one row per run.
//  - the tables (default): for each simulated scene, starts from the truth displaced by a grid
//    of rotation errors (roll/pitch, in several directions) and translation errors (x/y, in
//    several directions); a run succeeds when it lands within the tolerance of the truth.
// Not a timed test: it measures convergence; the median runtime is given beside it.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "conditions.hpp"
#include "limo/core/error.hpp"
#include "limo/io/config_yaml.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/sim/simulate.hpp"

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kRadToDeg = 180.0 / M_PI;

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ---------------------------------------------------------------------------------------------
// The tables mode: errors of a grid of sizes in several directions, success against the truth.
// ---------------------------------------------------------------------------------------------

struct Outcome {
  bool success = false;
  double seconds = 0.0;
  int starts = 0, agreed = 0;
};

struct Tolerance {
  double rotation_deg = 0.05;
  double translation_m = 0.003;
};

Outcome Run(const limo::Simulation& sim,
            const limo::Rig& start,
            const limo::CalibrationConfig& config,
            const Tolerance& tol) {
  Outcome o;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const limo::CalibrationResult r = limo::Calibrate(sim.scan, sim.encoder, start, config);
    o.seconds = Since(t0);
    const limo::Extrinsic& a = r.rig.extrinsic;
    const limo::Extrinsic& t = sim.truth.extrinsic;
    o.success = std::abs(a.roll_rad - t.roll_rad) < tol.rotation_deg * kDeg &&
                std::abs(a.pitch_rad - t.pitch_rad) < tol.rotation_deg * kDeg &&
                std::abs(a.translation.x() - t.translation.x()) < tol.translation_m &&
                std::abs(a.translation.y() - t.translation.y()) < tol.translation_m &&
                r.verdict != limo::Verdict::kDegenerate;
    o.starts = r.starts.total;
    o.agreed = r.starts.agreed;
  } catch (const limo::Error&) {
    o.seconds = Since(t0);
  }
  return o;
}

void RunTables(const std::vector<std::string>& scenes,
               const std::vector<double>& rotations_deg,
               const std::vector<double>& translations_m,
               int directions,
               std::size_t points,
               std::uint64_t seed,
               const limo::CalibrationConfig& config,
               const Tolerance& tol) {
  for (const std::string& scene : scenes) {
    limo::SimulationConfig sc;
    sc.scene = limo::SceneKindFromString(scene);
    sc.seed = seed;
    sc.num_points = points;
    const limo::Simulation sim = limo::Simulate(sc);
    std::printf("\n### %s\n\n", scene.c_str());
    std::printf(
        "Success rate (of %d directions), median runtime and starts that agreed (median)."
        "\n\n",
        directions);
    std::printf("| roll/pitch error \\ x/y error |");
    for (double t : translations_m) std::printf(" %.0f mm |", t * 1e3);
    std::printf("\n|---|");
    for (std::size_t i = 0; i < translations_m.size(); ++i) std::printf("---|");
    std::printf("\n");
    for (double rot : rotations_deg) {
      std::printf("| %.0f deg |", rot);
      for (double tr : translations_m) {
        int ok = 0;
        std::vector<double> seconds, agreed;
        int starts = 0;
        for (int d = 0; d < directions; ++d) {
          // Rotation and translation errors in independent directions, so that the grid does
          // not only probe errors that one another might compensate.
          const double a = 2.0 * M_PI * (d + 0.5) / directions;
          const double b = 2.0 * M_PI * (d * 3 + 1.25) / directions;
          limo::Rig start = sim.truth;
          start.extrinsic.roll_rad += rot * kDeg * std::cos(a);
          start.extrinsic.pitch_rad += rot * kDeg * std::sin(a);
          start.extrinsic.translation.x() += tr * std::cos(b);
          start.extrinsic.translation.y() += tr * std::sin(b);
          const Outcome o = Run(sim, start, config, tol);
          ok += o.success;
          seconds.push_back(o.seconds);
          agreed.push_back(o.agreed);
          starts = std::max(starts, o.starts);
          std::fprintf(stderr,
                       "%s rot %.0f deg tr %.0f mm dir %d: %s %.2f s, %d/%d starts agreed\n",
                       scene.c_str(),
                       rot,
                       tr * 1e3,
                       d,
                       o.success ? "ok" : "FAILED",
                       o.seconds,
                       o.agreed,
                       o.starts);
        }
        std::printf(
            " %d/%d, %.2f s, %.0f/%d |", ok, directions, Median(seconds), Median(agreed), starts);
        std::fflush(stdout);
      }
      std::printf("\n");
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The grid mode (issue 15, item 3): success against the run from the truth.
// ---------------------------------------------------------------------------------------------

/// @brief One calibration of the grid mode.
struct GridRun {
  std::string group;               ///< the column: "10 deg / 10 cm", "random", "reference"
  double start[4] = {0, 0, 0, 0};  ///< start - truth: roll, pitch [deg], x, y [mm]
  bool threw = false;
  std::string error;
  double result[4] = {0, 0, 0, 0};       ///< result: roll, pitch [rad], x, y [m]
  double dev[4] = {NAN, NAN, NAN, NAN};  ///< result - reference: deg, deg, mm, mm
  double err[4] = {NAN, NAN, NAN, NAN};  ///< result - truth: deg, deg, mm, mm
  limo::Verdict verdict = limo::Verdict::kUnknown;
  bool converged = false, success = false;
  int agreed = 0, starts = 0;
  double seconds = 0.0;
};

struct GridTolerance {
  double rotation_deg = 0.01;
  double translation_m = 0.0005;
};

GridRun CalibrateFrom(const limo::Simulation& sim,
                      const limo::CalibrationConfig& config,
                      const std::string& group,
                      const double offset[4]) {  // roll, pitch [deg], x, y [m]
  GridRun g;
  g.group = group;
  limo::Rig start = sim.truth;
  start.extrinsic.roll_rad += offset[0] * kDeg;
  start.extrinsic.pitch_rad += offset[1] * kDeg;
  start.extrinsic.translation.x() += offset[2];
  start.extrinsic.translation.y() += offset[3];
  g.start[0] = offset[0], g.start[1] = offset[1];
  g.start[2] = offset[2] * 1e3, g.start[3] = offset[3] * 1e3;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const limo::CalibrationResult r = limo::Calibrate(sim.scan, sim.encoder, start, config);
    g.seconds = Since(t0);
    const limo::Extrinsic& a = r.rig.extrinsic;
    const limo::Extrinsic& t = sim.truth.extrinsic;
    g.result[0] = a.roll_rad, g.result[1] = a.pitch_rad;
    g.result[2] = a.translation.x(), g.result[3] = a.translation.y();
    g.err[0] = (a.roll_rad - t.roll_rad) * kRadToDeg;
    g.err[1] = (a.pitch_rad - t.pitch_rad) * kRadToDeg;
    g.err[2] = (a.translation.x() - t.translation.x()) * 1e3;
    g.err[3] = (a.translation.y() - t.translation.y()) * 1e3;
    g.verdict = r.verdict;
    g.converged = r.converged;
    g.agreed = r.starts.agreed;
    g.starts = r.starts.total;
  } catch (const limo::Error& e) {
    g.seconds = Since(t0);
    g.threw = true;
    g.error = std::string(limo::ToString(e.code())) + ": " + e.what();
    for (char& ch : g.error)
      if (ch == ',' || ch == '\n' || ch == '\r' || ch == '"') ch = ';';
  }
  return g;
}

/// @brief Fills g.dev and g.success against the reference run (which did not throw).
void Judge(const GridRun& ref, const GridTolerance& tol, GridRun* g) {
  if (g->threw) return;
  g->dev[0] = (g->result[0] - ref.result[0]) * kRadToDeg;
  g->dev[1] = (g->result[1] - ref.result[1]) * kRadToDeg;
  g->dev[2] = (g->result[2] - ref.result[2]) * 1e3;
  g->dev[3] = (g->result[3] - ref.result[3]) * 1e3;
  g->success = std::abs(g->dev[0]) <= tol.rotation_deg && std::abs(g->dev[1]) <= tol.rotation_deg &&
               std::abs(g->dev[2]) <= tol.translation_m * 1e3 &&
               std::abs(g->dev[3]) <= tol.translation_m * 1e3 &&
               g->verdict != limo::Verdict::kDegenerate;
}

std::string Num(double v, int digits = 6) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
  return buf;
}

const char* kCsvHeader =
    "condition,scene,seed,points,group,start_roll_deg,start_pitch_deg,start_x_mm,start_y_mm,"
    "dev_roll_deg,dev_pitch_deg,dev_x_mm,dev_y_mm,err_roll_deg,err_pitch_deg,err_x_mm,err_y_mm,"
    "threw,error,verdict,success,runtime_s,starts_agreed,starts_total,converged\n";

void WriteCsvRow(std::ofstream& out,
                 const std::string& condition,
                 const std::string& scene,
                 std::uint64_t seed,
                 std::size_t points,
                 const GridRun& g) {
  if (!out.is_open()) return;
  out << condition << ',' << scene << ',' << seed << ',' << points << ',' << g.group;
  for (double v : g.start) out << ',' << Num(v);
  for (double v : g.dev) out << ',' << Num(v);
  for (double v : g.err) out << ',' << Num(v);
  out << ',' << (g.threw ? 1 : 0) << ',' << g.error << ','
      << (g.threw ? "-" : limo::ToString(g.verdict)) << ',' << (g.success ? 1 : 0) << ','
      << Num(g.seconds, 4) << ',' << g.agreed << ',' << g.starts << ',' << (g.converged ? 1 : 0)
      << '\n';
  out.flush();
}

void Progress(const std::string& condition,
              const std::string& scene,
              std::uint64_t seed,
              const GridRun& g) {
  std::fprintf(stderr,
               "%s %s seed %llu %s start (%+.2f, %+.2f deg, %+.1f, %+.1f mm): ",
               condition.c_str(),
               scene.c_str(),
               static_cast<unsigned long long>(seed),
               g.group.c_str(),
               g.start[0],
               g.start[1],
               g.start[2],
               g.start[3]);
  if (g.threw) {
    std::fprintf(stderr, "THREW %s (%.2f s)\n", g.error.c_str(), g.seconds);
    return;
  }
  std::fprintf(stderr,
               "%s dev (%.4f, %.4f deg, %.3f, %.3f mm) err (%.4f, %.4f deg, %.3f, %.3f mm) %s "
               "%s %.2f s, %d/%d starts agreed\n",
               g.group == "reference" ? "ref" : (g.success ? "ok" : "FAILED"),
               g.dev[0],
               g.dev[1],
               g.dev[2],
               g.dev[3],
               g.err[0],
               g.err[1],
               g.err[2],
               g.err[3],
               limo::ToString(g.verdict),
               g.converged ? "converged" : "not converged",
               g.seconds,
               g.agreed,
               g.starts);
}

/// @brief The magnitude pair's column name: "10 deg / 10 cm".
std::string GroupName(double deg, double m) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%g deg / %g cm", deg, m * 100.0);
  return buf;
}

/// @brief One table cell: the runs of one group of one scene.
std::string CellText(const std::vector<GridRun>& runs, bool have_reference) {
  if (!have_reference) return "reference threw | - | - | - | -";
  int ok = 0, threw = 0, converged = 0;
  double worst_deg = 0.0, worst_mm = 0.0;
  std::vector<double> secs, agreed;
  int starts = 0;
  for (const GridRun& g : runs) {
    ok += g.success;
    threw += g.threw;
    secs.push_back(g.seconds);
    if (g.threw) continue;
    worst_deg = std::max({worst_deg, std::abs(g.dev[0]), std::abs(g.dev[1])});
    worst_mm = std::max({worst_mm, std::abs(g.dev[2]), std::abs(g.dev[3])});
    agreed.push_back(g.agreed);
    starts = std::max(starts, g.starts);
    converged += g.converged;
  }
  char buf[200];
  std::snprintf(buf,
                sizeof(buf),
                "%d/%zu%s | %.4f deg, %.3f mm | %.2f s | %.0f/%d | %d/%zu",
                ok,
                runs.size(),
                threw ? (" (" + std::to_string(threw) + " threw)").c_str() : "",
                worst_deg,
                worst_mm,
                Median(secs),
                Median(agreed),
                starts,
                converged,
                runs.size());
  return buf;
}

struct GridOptions {
  std::vector<std::string> scenes, conditions;
  std::vector<double> magnitudes_deg, magnitudes_m;
  int random = 0;
  std::uint64_t random_seed = 15;
  std::uint64_t seed = 201;
  int seeds = 1;
  std::size_t points = 0;  ///< 0: the condition's
  std::string real_scan, csv;
  GridTolerance tol;
};

int RunGrid(const GridOptions& o, const limo::CalibrationConfig& config) {
  std::vector<limo::bench::Condition> conditions;
  for (const std::string& name : o.conditions) {
    std::vector<limo::bench::Condition> one;
    if (!limo::bench::SelectConditions({name}, &one)) {
      std::fprintf(stderr, "unknown condition %s (limo_matrix --list shows them)\n", name.c_str());
      return 2;
    }
    conditions.push_back(one.front());
  }
  if (o.magnitudes_deg.size() != o.magnitudes_m.size() || o.magnitudes_deg.empty()) {
    std::fprintf(stderr, "--grid-deg and --grid-m need the same number (>= 1) of values\n");
    return 2;
  }
  std::ofstream csv;
  if (!o.csv.empty()) {
    csv.open(o.csv, std::ios::trunc);
    if (!csv) {
      std::fprintf(stderr, "cannot write %s\n", o.csv.c_str());
      return 2;
    }
    csv << kCsvHeader;
  }
  std::vector<std::string> groups;
  for (std::size_t k = 0; k < o.magnitudes_deg.size(); ++k)
    groups.push_back(GroupName(o.magnitudes_deg[k], o.magnitudes_m[k]));
  if (o.random > 0) groups.push_back("random");
  // The headline: the largest magnitude pair's corners.
  std::size_t largest = 0;
  for (std::size_t k = 1; k < o.magnitudes_deg.size(); ++k)
    if (o.magnitudes_deg[k] > o.magnitudes_deg[largest]) largest = k;
  const double box_deg = o.magnitudes_deg[largest], box_m = o.magnitudes_m[largest];
  const std::vector<std::string> well_posed = {"room", "pipes", "trees", "real"};
  int all_ok = 0, all_n = 0, wp_ok = 0, wp_n = 0, all_conv = 0;
  double all_deg = 0.0, all_mm = 0.0;  // the worst deviation of the headline runs
  for (const limo::bench::Condition& cond : conditions) {
    std::printf("\n### %s\n\n%s%s.\n\n",
                cond.name.c_str(),
                cond.description.c_str(),
                cond.room_only ? " (room scene only)" : "");
    std::printf("| scene | seed | reference: error vs truth | ");
    for (const std::string& g : groups)
      std::printf("%s: success | worst deviation | median time | starts agreed | converged | ",
                  g.c_str());
    std::printf("\n|---|---|---|");
    for (std::size_t i = 0; i < groups.size(); ++i) std::printf("---|---|---|---|---|");
    std::printf("\n");
    std::fflush(stdout);
    int cond_ok = 0, cond_n = 0, cond_conv = 0;
    double cond_deg = 0.0, cond_mm = 0.0;
    for (const std::string& scene : o.scenes) {
      if (cond.room_only && scene != "room") continue;
      for (int s = 0; s < o.seeds; ++s) {
        const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(s);
        limo::SimulationConfig sc = limo::bench::ConditionConfig(cond, scene, seed, o.real_scan);
        if (o.points > 0) sc.num_points = o.points;
        limo::Simulation sim;
        try {
          sim = limo::Simulate(sc);
        } catch (const limo::Error& e) {
          std::fprintf(
              stderr, "%s %s: simulation threw: %s\n", cond.name.c_str(), scene.c_str(), e.what());
          std::printf("| %s | %llu | simulation threw |\n",
                      scene.c_str(),
                      static_cast<unsigned long long>(seed));
          continue;
        }
        const double zero[4] = {0, 0, 0, 0};
        GridRun ref = CalibrateFrom(sim, config, "reference", zero);
        const bool have_ref = !ref.threw;
        if (have_ref) Judge(ref, o.tol, &ref);
        ref.success = false;  // the reference is not a grid run
        Progress(cond.name, scene, seed, ref);
        WriteCsvRow(csv, cond.name, scene, seed, sc.num_points, ref);
        std::vector<std::vector<GridRun>> cells(groups.size());
        for (std::size_t k = 0; k < groups.size(); ++k) {
          std::vector<std::array<double, 4>> offsets;
          if (k < o.magnitudes_deg.size()) {
            const double a = o.magnitudes_deg[k], b = o.magnitudes_m[k];
            for (int c = 0; c < 16; ++c)
              offsets.push_back({c & 1 ? -a : a, c & 2 ? -a : a, c & 4 ? -b : b, c & 8 ? -b : b});
          } else {
            std::mt19937_64 rng(o.random_seed);  // the same draws for every scene
            std::uniform_real_distribution<double> u(-1.0, 1.0);
            for (int i = 0; i < o.random; ++i) {
              std::array<double, 4> off{};
              off[0] = box_deg * u(rng), off[1] = box_deg * u(rng);
              off[2] = box_m * u(rng), off[3] = box_m * u(rng);
              offsets.push_back(off);
            }
          }
          for (const std::array<double, 4>& off : offsets) {
            GridRun g = CalibrateFrom(sim, config, groups[k], off.data());
            if (have_ref) Judge(ref, o.tol, &g);
            Progress(cond.name, scene, seed, g);
            WriteCsvRow(csv, cond.name, scene, seed, sc.num_points, g);
            cells[k].push_back(g);
            if (k == largest) {
              const bool wp =
                  std::find(well_posed.begin(), well_posed.end(), scene) != well_posed.end();
              cond_ok += g.success, ++cond_n;
              all_ok += g.success, ++all_n;
              wp_ok += wp && g.success, wp_n += wp;
              cond_conv += g.converged, all_conv += g.converged;
              if (!g.threw) {
                cond_deg = std::max({cond_deg, std::abs(g.dev[0]), std::abs(g.dev[1])});
                cond_mm = std::max({cond_mm, std::abs(g.dev[2]), std::abs(g.dev[3])});
              }
            }
          }
        }
        std::string ref_text = "threw: " + ref.error.substr(0, 60);
        if (have_ref) {
          char buf[160];
          std::snprintf(buf,
                        sizeof(buf),
                        "%.4f, %.4f deg, %.3f, %.3f mm, %s%s, %.2f s",
                        ref.err[0],
                        ref.err[1],
                        ref.err[2],
                        ref.err[3],
                        limo::ToString(ref.verdict),
                        ref.converged ? ", converged" : ", not converged",
                        ref.seconds);
          ref_text = buf;
        }
        std::printf("| %s | %llu | %s |",
                    scene.c_str(),
                    static_cast<unsigned long long>(seed),
                    ref_text.c_str());
        for (const std::vector<GridRun>& cell : cells)
          std::printf(" %s |", CellText(cell, have_ref).c_str());
        std::printf("\n");
        std::fflush(stdout);
      }
    }
    std::printf(
        "\n**%s:** %d of %d runs from the %s corners succeeded (%.0f %%); the worst deviation from "
        "the reference run %.4f deg, %.3f mm; %d of them reported converged.\n",
        cond.name.c_str(),
        cond_ok,
        cond_n,
        groups[largest].c_str(),
        cond_n ? 100.0 * cond_ok / cond_n : 0.0,
        cond_deg,
        cond_mm,
        cond_conv);
    all_deg = std::max(all_deg, cond_deg), all_mm = std::max(all_mm, cond_mm);
    std::fflush(stdout);
  }
  std::printf(
      "\n**Overall:** %d of %d runs from the %s corners succeeded (%.0f %%), over every "
      "condition, scene and seed above; on the well-posed scenes (room, pipes, trees, real) %d of "
      "%d (%.0f %%). The worst deviation from the reference run %.4f deg, %.3f mm; %d of %d "
      "reported converged.\n",
      all_ok,
      all_n,
      groups[largest].c_str(),
      all_n ? 100.0 * all_ok / all_n : 0.0,
      wp_ok,
      wp_n,
      wp_n ? 100.0 * wp_ok / wp_n : 0.0,
      all_deg,
      all_mm,
      all_conv,
      all_n);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"limo basin benchmark: success rate over a grid of initial errors"};
  std::vector<std::string> scenes = {"room", "trees", "pipes"};
  std::vector<double> rotations_deg = {0, 5, 10, 15, 20, 30};
  std::vector<double> translations_m = {0, 0.05, 0.10, 0.20};
  int directions = 8;
  std::size_t points = 500000;
  std::uint64_t seed = 201;
  std::string config_path;
  Tolerance tol;
  bool grid = false;
  GridOptions g;
  g.conditions = {"issue15", "easy"};
  g.magnitudes_deg = {10.0, 5.0};
  g.magnitudes_m = {0.10, 0.05};
  g.real_scan = std::string(LIMO_DATA_DIR) + "/real/pjlab_factory_room_pandar64_1.pcd";
  app.add_option("--scenes",
                 scenes,
                 "scene kinds (default: room trees pipes; with --grid room pipes trees real "
                 "corridor)");
  app.add_option("--rotations", rotations_deg, "roll/pitch error magnitudes [deg]")
      ->capture_default_str();
  app.add_option("--translations", translations_m, "x/y error magnitudes [m]")
      ->capture_default_str();
  app.add_option("--directions", directions, "directions per magnitude")->capture_default_str();
  app.add_option("--points",
                 points,
                 "points per scene (with --grid: default the condition's, 500k unless it says)")
      ->capture_default_str();
  app.add_option("--seed", seed, "simulation seed")->capture_default_str();
  app.add_option("--config", config_path, "calibration config YAML (default: the defaults)");
  app.add_option("--tol-deg", tol.rotation_deg, "success: |roll|, |pitch| error below [deg]")
      ->capture_default_str();
  app.add_option("--tol-m", tol.translation_m, "success: |x|, |y| error below [m]")
      ->capture_default_str();
  app.add_flag("--grid",
               grid,
               "issue 15's basin: per condition and scene, a reference run from the truth, then "
               "every sign corner of (+-a deg, +-a deg, +-b m, +-b m) at once");
  app.add_option("--conditions", g.conditions, "--grid: named conditions (limo_matrix --list)")
      ->capture_default_str();
  app.add_option("--grid-deg", g.magnitudes_deg, "--grid: roll/pitch magnitudes a [deg]")
      ->capture_default_str();
  app.add_option("--grid-m", g.magnitudes_m, "--grid: x/y magnitudes b [m], one per --grid-deg")
      ->capture_default_str();
  app.add_option(
         "--random", g.random, "--grid: also N starts uniform in the largest magnitude's 4-D box")
      ->capture_default_str();
  app.add_option("--random-seed", g.random_seed, "--grid: seed of the random starts")
      ->capture_default_str();
  app.add_option("--seeds", g.seeds, "--grid: simulation seeds per scene (--seed, --seed + 1, ...)")
      ->capture_default_str();
  app.add_option("--real-scan", g.real_scan, "--grid: scan of the 'real' scene")
      ->capture_default_str();
  app.add_option("--grid-tol-deg",
                 g.tol.rotation_deg,
                 "--grid success: |roll|, |pitch| within this of the reference run [deg]")
      ->capture_default_str();
  app.add_option("--grid-tol-m",
                 g.tol.translation_m,
                 "--grid success: |x|, |y| within this of the reference run [m]")
      ->capture_default_str();
  app.add_option("--csv", g.csv, "--grid: write every run to this CSV");
  CLI11_PARSE(app, argc, argv);
  const limo::CalibrationConfig config =
      config_path.empty() ? limo::CalibrationConfig{} : limo::LoadConfig(config_path);
  if (grid) {
    g.scenes = app.count("--scenes")
                   ? scenes
                   : std::vector<std::string>{"room", "pipes", "trees", "real", "corridor"};
    g.seed = seed;
    g.points = app.count("--points") ? points : 0;
    return RunGrid(g, config);
  }
  RunTables(scenes, rotations_deg, translations_m, directions, points, seed, config, tol);
  return 0;
}
