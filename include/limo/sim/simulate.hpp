// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Ground-truth simulator: a Livox Mid-360 on a spinning motor in a seeded scene.
///
/// The simulated point obeys the library's model exactly:
///   p_B = Rz(theta_true(t)) * (R_true * p_L + t_true)   (+ mount vibration, noise, outliers)
/// and the encoder reports theta_true through the rig's motor model (sign, offset, units,
/// quantisation, rate, time offset). The truth file is the true rig.
///
/// Modelling notes:
///  - Firing i happens at start_time_s + i / point_rate_hz along row i mod N of the beam table,
///    turned about the LiDAR z axis by (i div N) * replay_azimuth_step_deg (the real pattern is
///    non-repetitive). A firing without a hit in [min_range_m, max_range_m] gives no point.
///  - The encoder samples theta_true at true time tau (encoder_rate_hz, seeded jitter) and stamps
///    it tau + encoder_time_offset_s, so theta(t) = interp(encoder, t + truth.motor.time_offset_s).
///  - The ray leaves the true, vibrating LiDAR pose along the beam perturbed by angular noise; the
///    point is reported as (range + noise) * table direction, in the LiDAR frame.
///  - Results depend only on the config (seed included), not on the number of threads.

#include <cstdint>
#include <string>
#include <vector>

#include "limo/core/types.hpp"
#include "limo/core/units.hpp"

namespace limo {

/// @brief Scene families, like the paper's three sites, plus scenes seeded from a real scan.
enum class SceneKind {
  kRoom,   ///< walls and floors (Site 1): a hall with a ceiling, pillars, boxes
  kTrees,  ///< few planes, trees and clutter (Site 2): ground, one facade, trunks, crowns
  kPipes,  ///< pipes and overhead structures (Site 3): floor, columns, overhead pipes, beams
  kReal,   ///< surfels fitted to a real scan (SimulationConfig::real_scan_path)
  // Scenes that cannot constrain every parameter (tests of the observability verdict):
  kFloor,     ///< a flat ground plane and nothing else
  kCorridor,  ///< a long narrow corridor: floor, ceiling and two long walls, open ends
};
const char* ToString(SceneKind k);
SceneKind SceneKindFromString(const std::string& s);

/// @brief Everything the simulator needs. Defaults give the benchmark's standard scene.
struct SimulationConfig {
  SceneKind scene = SceneKind::kRoom;
  std::string real_scan_path;     ///< kReal: PCD/PLY of a real scan to build surfels from
  double real_min_range_m = 0.5;  ///< [m] kReal: scan points closer than this are dropped
  double real_voxel_m = 0.2;      ///< [m] kReal: one surfel per occupied voxel of this size
  double real_surfel_radius_factor = 0.75;  ///< kReal: surfel disc radius / real_voxel_m
  /// kReal: add a floor disc fitted to the scan's dominant horizontal surface below the sensor,
  /// filling the hole a single scan leaves around and under its own sensor.
  bool real_fill_floor = true;
  std::uint64_t seed = 1;           ///< seeds the scene, the truth offsets and every noise draw
  std::size_t num_points = 500000;  ///< returns to produce (points without a return don't count)
  std::string beam_table_path;  ///< Livox mid360 CSV; empty: livox/mid360_first10000.csv, found by
                                ///< FindDataFile

  // Sensor (Mid-360 from the Livox beam table, 200 kHz, extended by rotating each replay).
  double point_rate_hz = 200000.0;             ///< [1/s] firing rate of the table rows
  double replay_azimuth_step_deg = 137.50776;  ///< [deg] azimuth turn of each 10k-row replay
  double range_noise_m = 0.02;                 ///< [m] 1-sigma range noise
  double angular_noise_deg = 0.02;             ///< [deg] 1-sigma beam direction noise
  double outlier_fraction = 0.002;     ///< share of returns replaced by a uniform random range
  double min_range_m = 0.1;            ///< [m] sensor blind zone
  double max_range_m = 40.0;           ///< [m] no return beyond this
  double start_time_s = 1700000000.0;  ///< [s] absolute time of the first firing

  // Room scene (kRoom) size: length, width and height drawn uniformly in [min, max] (equal
  // bounds: that size exactly); the defaults are the benchmark's rooms. 30 x 20 x 8 m with
  // room_sensor_offset_fraction 0.2 is a large hall whose walls are 10-15 m from the sensor.
  double room_length_min_m = 12.0, room_length_max_m = 25.0;  ///< [m] >= 6
  double room_width_min_m = 8.0, room_width_max_m = 15.0;     ///< [m] >= 6
  double room_height_min_m = 3.0, room_height_max_m = 6.0;    ///< [m] >= 2.5
  /// How far off the room's centre the sensor may stand, as a fraction of (half size - 2.5 m),
  /// per axis, uniform in [-f, f]; 0: at the centre. In [0, 1].
  double room_sensor_offset_fraction = 0.7;

  /// [m] 1-sigma roughness of every surface: each surface is displaced along its normal by a
  /// smooth, stationary Gaussian random field of the hit point (the same spot always gets the
  /// same displacement: returns from one spot agree, unlike range_noise_m), whose correlation is
  /// exp(-d^2 / (2 L^2)) with L = surface_roughness_length_m. The range changes by the
  /// displacement / |cos(incidence)| (|cos| floored at 0.25). 0: ideal surfaces. Drawn from its
  /// own random stream: turning it on changes no other draw.
  double surface_roughness_m = 0.0;
  double surface_roughness_length_m = 0.1;  ///< [m] correlation length L of the roughness, > 0

  // Disturbances of a real site, all off by default (docs/method.md, "Outliers, people and the
  // robot's own body"). Each draws from its own random stream: turning one on leaves every
  // other draw, and so a run without it, unchanged.
  /// Share of returns replaced by airborne dust: a return at a range uniform in 0.3..4 m (never
  /// behind the surface the beam would have hit).
  double dust_fraction = 0.0;
  /// Share of returns lengthened by a uniform 0.2..3 m (a second bounce, multipath).
  double multipath_fraction = 0.0;
  /// People walking through the scene: vertical cylinders (radius 0.25 m, 1.7 m tall, standing on
  /// the floor) on straight lines at 1.2 m/s, 2-7 m from the sensor, seen where they are at each
  /// firing's time (a scan smears them along their paths).
  int people = 0;
  /// A quadruped's body fixed in B under the motor: a box x in [-0.45, 0.45], y in [-0.2, 0.2],
  /// z in [-0.45, -0.15] m and four legs (cylinders of radius 0.045 m at x = +-0.32, y = +-0.25
  /// down to z = -0.9 m). Its returns lie within about 1 m of the sensor.
  bool robot_body = false;

  // Motor.
  double motor_speed_rad_s = 2.513274;  ///< [rad/s] mean speed (one turn per 2.5 s = 500k pts)
  double speed_ripple = 0.0;         ///< relative amplitude of the sinusoidal speed ripple, [0, 1)
  double speed_ripple_hz = 0.8;      ///< [Hz] ripple frequency
  double encoder_rate_hz = 500.0;    ///< [Hz] encoder sample rate
  double encoder_jitter_s = 2.0e-5;  ///< [s] sample-time jitter, uniform +- (< 1/4 period)
  std::int64_t encoder_counts_per_rev = 65536;  ///< quantisation (0: none)
  double encoder_time_offset_s = 0.0;  ///< [s] true motor.time_offset_s written in the truth
  bool encoder_wraps = true;           ///< raw angle wraps at one turn (else accumulates)
  /// How the raw encoder value is recorded (units, sign, offset, counts_per_rev; for units =
  /// counts, counts_per_rev = 0 means encoder_counts_per_rev). Its time_offset_s is ignored: the
  /// truth's time offset is encoder_time_offset_s.
  MotorModel motor;

  // Mount: nominal rig and random truth offsets drawn uniformly in +-max; with a min > 0 (of
  // either kind) each offset is instead a random sign times a magnitude uniform in [min, max].
  Extrinsic nominal{0.0, DegToRad(-60.0), 0.0, Eigen::Vector3d::Zero()};
  double max_angle_offset_deg = 3.0;       ///< [deg] roll and pitch offsets of the truth
  double max_translation_offset_m = 0.03;  ///< [m] x and y offsets of the truth
  double min_angle_offset_deg = 0.0;       ///< [deg] least |roll|, |pitch| offset, <= max
  double min_translation_offset_m = 0.0;   ///< [m] least |x|, |y| offset, <= max
  double vibration_deg = 0.005;            ///< [deg] 1-sigma mount vibration (roll/pitch), 20-80 Hz
  double vibration_m = 0.0002;             ///< [m] 1-sigma mount vibration (translation)
};

/// @brief A simulated recording.
struct Simulation {
  Scan scan;               ///< LiDAR-frame points with absolute times
  EncoderSamples encoder;  ///< raw encoder samples in motor.units
  Rig truth;               ///< the true rig (motor model included)
  Rig initial;             ///< the nominal rig a user would start from (truth's motor model)
};

/// @brief Runs the simulator. Deterministic for a given config (seed included).
/// Throws limo::Error(kInvalidConfig) on bad parameters, kIo/kParse on unreadable tables.
Simulation Simulate(const SimulationConfig& config);

}  // namespace limo
