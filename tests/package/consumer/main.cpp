// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
// A user's program built against the installed package: simulates a small room scan (the
// simulator reads the installed Mid-360 beam table), calibrates it and checks the result against
// the truth. Exit code 0: within tolerance; 1: not; 2: an error.
#include <cmath>
#include <cstdio>
#include <exception>

#include <limo/limo.hpp>
#include <limo/sim/simulate.hpp>

int main() {
  try {
    limo::SimulationConfig sim_config;
    sim_config.scene = limo::SceneKind::kRoom;
    sim_config.seed = 21;
    sim_config.num_points = 200000;
    const limo::Simulation sim = limo::Simulate(sim_config);
    const limo::CalibrationResult r =
        limo::Calibrate(sim.scan, sim.encoder, sim.initial, limo::CalibrationConfig{});
    const limo::Extrinsic& e = r.rig.extrinsic;
    const limo::Extrinsic& t = sim.truth.extrinsic;
    constexpr double kDeg = 180.0 / M_PI;
    const double roll_err_deg = std::abs(e.roll_rad - t.roll_rad) * kDeg;
    const double pitch_err_deg = std::abs(e.pitch_rad - t.pitch_rad) * kDeg;
    const double x_err_m = std::abs(e.translation.x() - t.translation.x());
    const double y_err_m = std::abs(e.translation.y() - t.translation.y());
    std::printf(
        "roll %.4f deg (truth %.4f), pitch %.4f deg (truth %.4f), x %.4f m (truth %.4f),"
        " y %.4f m (truth %.4f)\n",
        e.roll_rad * kDeg,
        t.roll_rad * kDeg,
        e.pitch_rad * kDeg,
        t.pitch_rad * kDeg,
        e.translation.x(),
        t.translation.x(),
        e.translation.y(),
        t.translation.y());
    const bool ok =
        roll_err_deg < 0.05 && pitch_err_deg < 0.05 && x_err_m < 0.005 && y_err_m < 0.005;
    std::printf("%s\n", ok ? "within tolerance" : "NOT within tolerance");
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "limo_consumer: %s\n", e.what());
    return 2;
  }
}
