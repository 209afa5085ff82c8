// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Accuracy benchmark: simulated scenes with known truth, calibrated by each method, errors
// against the truth. Produces the table of docs/benchmark.md:
//   build/bin/limo_accuracy --seeds 5 > docs/accuracy.md
// (not a timed test: it measures accuracy; timing is bench/bench_speed.cpp's job).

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

constexpr double kRadToDeg = 180.0 / M_PI;

struct Method {
  std::string name;
  limo::CalibrationConfig config;
};

struct Errors {
  double roll_deg = NAN, pitch_deg = NAN, x_mm = NAN, y_mm = NAN, dt_ms = NAN, seconds = NAN;
  bool failed = false;
  std::string note;
};

Errors Evaluate(const limo::Simulation& sim, const Method& m) {
  Errors e;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    const limo::CalibrationResult r = limo::Calibrate(sim.scan, sim.encoder, sim.initial, m.config);
    e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const limo::Extrinsic& a = r.rig.extrinsic;
    const limo::Extrinsic& t = sim.truth.extrinsic;  // same yaw and z as the initial rig
    e.roll_deg = (a.roll_rad - t.roll_rad) * kRadToDeg;
    e.pitch_deg = (a.pitch_rad - t.pitch_rad) * kRadToDeg;
    e.x_mm = (a.translation.x() - t.translation.x()) * 1e3;
    e.y_mm = (a.translation.y() - t.translation.y()) * 1e3;
    e.dt_ms = (r.rig.motor.time_offset_s - sim.truth.motor.time_offset_s) * 1e3;
    if (!r.converged) e.note = "not converged";
  } catch (const limo::Error& err) {
    e.failed = true;
    e.note = err.what();
  }
  return e;
}

double MaxAbs(const std::vector<Errors>& v, double Errors::*field) {
  double m = 0.0;
  for (const auto& e : v) m = std::max(m, std::abs(e.*field));
  return m;
}

double Rms(const std::vector<Errors>& v, double Errors::*field) {
  double s = 0.0;
  for (const auto& e : v) s += (e.*field) * (e.*field);
  return std::sqrt(s / static_cast<double>(v.size()));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"limo accuracy benchmark on simulated scenes with ground truth"};
  int seeds = 3;
  std::size_t points = 500000;
  std::vector<std::string> scenes = {"room", "trees", "pipes", "real", "real-hdl32"};
  std::vector<std::string> configs;
  std::string real_scan = std::string(LIMO_DATA_DIR) + "/real/pjlab_factory_room_pandar64_1.pcd";
  double ripple = 0.0, time_offset = 0.0, noise = 0.02;
  bool per_run = false, clean = false, no_vibration = false, no_outliers = false,
       no_angular = false, no_vanilla = false;
  std::vector<Method> methods;
  app.add_option("--seeds", seeds, "seeds per scene")->capture_default_str();
  app.add_option("--points", points, "points per scene")->capture_default_str();
  app.add_option("--scenes", scenes, "scene kinds")->capture_default_str();
  app.add_option("--config", configs, "extra method: name=path.yaml (over the limo defaults)");
  app.add_option("--real-scan", real_scan, "scan for the 'real' scene")->capture_default_str();
  app.add_option("--ripple", ripple, "motor speed ripple")->capture_default_str();
  app.add_option("--time-offset", time_offset, "true encoder time offset [s]")
      ->capture_default_str();
  app.add_option("--range-noise", noise, "range noise [m]")->capture_default_str();
  app.add_flag("--per-run", per_run, "print every run");
  app.add_flag("--clean", clean, "no noise, outliers or vibration (model check)");
  app.add_flag("--no-vibration", no_vibration, "no mount vibration");
  app.add_flag("--no-outliers", no_outliers, "no outliers");
  app.add_flag("--no-angular", no_angular, "no angular noise");
  app.add_flag("--no-vanilla", no_vanilla, "skip the (slow) vanilla baseline");
  CLI11_PARSE(app, argc, argv);
  if (!no_vanilla) methods.push_back({"vanilla", limo::MakeVanillaConfig()});
  methods.push_back({"limo", {}});

  for (const auto& c : configs) {
    const auto eq = c.find('=');
    methods.push_back({c.substr(0, eq), limo::LoadConfig(c.substr(eq + 1))});
  }
  std::printf(
      "| scene | method | roll max [deg] | pitch max [deg] | x max [mm] | y max [mm] | "
      "roll rms | pitch rms | x rms | y rms | dt max [ms] | time [s] | failed |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& scene : scenes) {
    std::vector<limo::Simulation> sims;
    for (int s = 0; s < seeds; ++s) {
      limo::SimulationConfig sc;
      // "real" is the Pandar64 room (or --real-scan), "real-hdl32" the HDL-32 street scan.
      const bool hdl32 = scene == "real-hdl32";
      sc.scene = limo::SceneKindFromString(hdl32 ? "real" : scene);
      sc.real_scan_path =
          hdl32 ? std::string(LIMO_DATA_DIR) + "/real/fastgicp_hdl32_251370668.pcd" : real_scan;
      sc.seed = static_cast<std::uint64_t>(101 + s);
      sc.num_points = points;
      sc.speed_ripple = ripple;
      sc.encoder_time_offset_s = time_offset;
      sc.range_noise_m = noise;
      if (no_vibration) sc.vibration_deg = sc.vibration_m = 0.0;
      if (no_outliers) sc.outlier_fraction = 0.0;
      if (no_angular) sc.angular_noise_deg = 0.0;
      if (clean) {
        sc.range_noise_m = sc.angular_noise_deg = sc.outlier_fraction = 0.0;
        sc.vibration_deg = sc.vibration_m = 0.0;
      }
      sims.push_back(limo::Simulate(sc));
    }
    for (const auto& m : methods) {
      std::vector<Errors> ok;
      int failed = 0;
      double seconds = 0.0;
      for (std::size_t s = 0; s < sims.size(); ++s) {
        const Errors e = Evaluate(sims[s], m);
        if (per_run)
          std::fprintf(stderr,
                       "%s seed %zu %s: roll %+.4f pitch %+.4f deg x %+.3f y %+.3f mm dt %+.3f ms "
                       "%.2f s %s\n",
                       scene.c_str(),
                       s,
                       m.name.c_str(),
                       e.roll_deg,
                       e.pitch_deg,
                       e.x_mm,
                       e.y_mm,
                       e.dt_ms,
                       e.seconds,
                       e.note.c_str());
        if (e.failed) {
          ++failed;
          continue;
        }
        seconds += e.seconds;
        ok.push_back(e);
      }
      if (ok.empty()) {
        std::printf("| %s | %s | - | - | - | - | - | - | - | - | - | - | %d |\n",
                    scene.c_str(),
                    m.name.c_str(),
                    failed);
        continue;
      }
      std::printf(
          "| %s | %s | %.4f | %.4f | %.3f | %.3f | %.4f | %.4f | %.3f | %.3f | %.3f | %.2f | %d "
          "|\n",
          scene.c_str(),
          m.name.c_str(),
          MaxAbs(ok, &Errors::roll_deg),
          MaxAbs(ok, &Errors::pitch_deg),
          MaxAbs(ok, &Errors::x_mm),
          MaxAbs(ok, &Errors::y_mm),
          Rms(ok, &Errors::roll_deg),
          Rms(ok, &Errors::pitch_deg),
          Rms(ok, &Errors::x_mm),
          Rms(ok, &Errors::y_mm),
          MaxAbs(ok, &Errors::dt_ms),
          seconds / static_cast<double>(ok.size()),
          failed);
      std::fflush(stdout);
    }
  }
  return 0;
}
