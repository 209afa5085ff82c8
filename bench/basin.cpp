// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Basin benchmark: how far off may the initial guess be? For each simulated scene, the
// calibration starts from the truth displaced by a grid of rotation errors (roll/pitch, in
// several directions) and translation errors (x/y, in several directions); a run succeeds when
// it lands within the success tolerance of the truth. Produces the tables of docs/basin.md:
//   ./scripts/bench_basin.sh
// (not a timed test: it measures convergence; the median runtime per cell is given beside it).

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "limo/core/error.hpp"
#include "limo/io/config_yaml.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/sim/simulate.hpp"

namespace {

constexpr double kDeg = M_PI / 180.0;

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
    o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
    o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return o;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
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
  app.add_option("--scenes", scenes, "scene kinds")->capture_default_str();
  app.add_option("--rotations", rotations_deg, "roll/pitch error magnitudes [deg]")
      ->capture_default_str();
  app.add_option("--translations", translations_m, "x/y error magnitudes [m]")
      ->capture_default_str();
  app.add_option("--directions", directions, "directions per magnitude")->capture_default_str();
  app.add_option("--points", points, "points per scene")->capture_default_str();
  app.add_option("--seed", seed, "simulation seed")->capture_default_str();
  app.add_option("--config", config_path, "calibration config YAML (default: the defaults)");
  app.add_option("--tol-deg", tol.rotation_deg, "success: |roll|, |pitch| error below [deg]")
      ->capture_default_str();
  app.add_option("--tol-m", tol.translation_m, "success: |x|, |y| error below [m]")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const limo::CalibrationConfig config =
      config_path.empty() ? limo::CalibrationConfig{} : limo::LoadConfig(config_path);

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
  return 0;
}
