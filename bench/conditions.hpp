// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The named adverse conditions of issue 15 (each a corner of speed ripple, motor speed,
/// encoder, beam noise, vibration, room size, rough surfaces, point count, truth offsets), shared
/// by the benchmark programs limo_matrix (docs/matrix.md) and limo_basin (docs/basin.md).
/// Header-only; not part of the library.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "limo/sim/simulate.hpp"

namespace limo::bench {

/// @brief One named corner of the matrix: how it changes the default simulation.
struct Condition {
  std::string name;
  std::string description;
  std::function<void(limo::SimulationConfig&)> apply;
  bool room_only = false;  ///< only meaningful on the room scene (its size)
};

/// @brief A 30 x 20 x 8 m hall whose walls are 10-15 m from the sensor.
inline void Hall(limo::SimulationConfig& c) {
  c.room_length_min_m = c.room_length_max_m = 30.0;
  c.room_width_min_m = c.room_width_max_m = 20.0;
  c.room_height_min_m = c.room_height_max_m = 8.0;
  c.room_sensor_offset_fraction = 0.2;  // walls 10-15 m away
}

/// @brief Surfaces rough at the centimetre scale: 1 cm 1-sigma, 0.1 m correlation length.
inline void Rough(limo::SimulationConfig& c) {
  c.surface_roughness_m = 0.01;
  c.surface_roughness_length_m = 0.1;
}

/// @brief Issue 15's combined case: its recordings' motor, encoder, noise, vibration, hall and
/// truth offsets.
inline void Issue15(limo::SimulationConfig& c) {
  c.motor_speed_rad_s = 3.0;
  c.speed_ripple = 0.12, c.speed_ripple_hz = 0.7;
  c.encoder_counts_per_rev = 16384, c.encoder_rate_hz = 200.0;
  c.angular_noise_deg = 0.05;
  c.vibration_deg = 0.02, c.vibration_m = 0.0003;
  if (c.scene == limo::SceneKind::kRoom) Hall(c);
  c.min_angle_offset_deg = 0.5, c.max_angle_offset_deg = 3.0;
  c.min_translation_offset_m = 0.005, c.max_translation_offset_m = 0.03;
}

/// @brief Every named condition, in the matrix's order.
inline std::vector<Condition> AllConditions() {
  using C = limo::SimulationConfig;
  return {
      {"easy", "simulator defaults (2.51 rad/s, 16 bit 500 Hz, 0.02 deg, 500k)", [](C&) {}},
      {"ripple15",
       "speed ripple 15 % at 0.7 Hz",
       [](C& c) { c.speed_ripple = 0.15, c.speed_ripple_hz = 0.7; }},
      {"slow0.5", "mean speed 0.5 rad/s", [](C& c) { c.motor_speed_rad_s = 0.5; }},
      {"fast3.5", "mean speed 3.5 rad/s", [](C& c) { c.motor_speed_rad_s = 3.5; }},
      {"enc12bit100Hz",
       "encoder 12 bit at 100 Hz",
       [](C& c) { c.encoder_counts_per_rev = 4096, c.encoder_rate_hz = 100.0; }},
      {"angular0.05", "beam direction noise 0.05 deg", [](C& c) { c.angular_noise_deg = 0.05; }},
      {"vibration",
       "mount vibration 0.02 deg / 0.3 mm",
       [](C& c) { c.vibration_deg = 0.02, c.vibration_m = 0.0003; }},
      {"hall30x20", "room 30 x 20 x 8 m, walls 10-15 m away", Hall, true},
      {"rough", "rough surfaces: 1 cm 1-sigma, 0.1 m correlation", Rough},
      {"100k", "100k points (0.5 s: a fifth of a motor turn)", [](C& c) { c.num_points = 100000; }},
      {"rough100k",
       "rough surfaces and 100k points (a fifth of a turn)",
       [](C& c) {
         Rough(c);
         c.num_points = 100000;
       }},
      {"100k1turn",
       "100k points over one motor turn (40 kHz firing)",
       [](C& c) {
         c.num_points = 100000;
         c.point_rate_hz = 40000.0;
       }},
      {"rough100k1turn",
       "rough surfaces and 100k points over one motor turn (40 kHz firing)",
       [](C& c) {
         Rough(c);
         c.num_points = 100000;
         c.point_rate_hz = 40000.0;
       }},
      {"far",
       "truth 10 deg / 10 cm from the nominal in every parameter, random signs",
       [](C& c) {
         c.min_angle_offset_deg = c.max_angle_offset_deg = 10.0;
         c.min_translation_offset_m = c.max_translation_offset_m = 0.1;
       }},
      {"issue15",
       "ripple 12 % at 0.7 Hz on 3 rad/s, 14 bit 200 Hz, 0.05 deg, vibration 0.02 deg / 0.3 mm, "
       "30x20x8 m hall (room), truth 0.5-3 deg / 5-30 mm",
       Issue15},
      {"issue15hall",
       "issue15 with the truth 2.5-3 deg / 20-30 mm away (the issue's hall: 2.7 deg / 22 mm)",
       [](C& c) {
         Issue15(c);
         c.min_angle_offset_deg = 2.5, c.max_angle_offset_deg = 3.0;
         c.min_translation_offset_m = 0.02, c.max_translation_offset_m = 0.03;
       },
       true},
      {"issue15far",
       "issue15 with the truth 10 deg / 10 cm away in every parameter, random signs",
       [](C& c) {
         Issue15(c);
         c.min_angle_offset_deg = c.max_angle_offset_deg = 10.0;
         c.min_translation_offset_m = c.max_translation_offset_m = 0.1;
       }},
  };
}

/// @brief The conditions named in `names`, in AllConditions()' order (all of them when `names`
/// is empty); false when a name is unknown.
inline bool SelectConditions(const std::vector<std::string>& names, std::vector<Condition>* out) {
  out->clear();
  for (const Condition& c : AllConditions())
    if (names.empty() || std::find(names.begin(), names.end(), c.name) != names.end())
      out->push_back(c);
  return names.empty() || out->size() == names.size();
}

/// @brief The simulation of `scene` under `cond`: the simulator's defaults with the scene, the
/// real scan (scene real), the seed and then the condition applied, in that order.
inline limo::SimulationConfig ConditionConfig(const Condition& cond,
                                              const std::string& scene,
                                              std::uint64_t seed,
                                              const std::string& real_scan) {
  limo::SimulationConfig sc;
  sc.scene = limo::SceneKindFromString(scene);
  sc.real_scan_path = real_scan;
  sc.seed = seed;
  cond.apply(sc);
  return sc;
}

}  // namespace limo::bench
