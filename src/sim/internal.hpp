// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Internals of the ground-truth simulator (not installed): random numbers, the Mid-360
/// firing pattern, scene primitives with ray casting, and the scene generators.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "limo/core/units.hpp"
#include "limo/sim/simulate.hpp"

namespace limo::detail {

// ------------------------------------------------------------------------------------------
// Random numbers: counter-based seeding so results never depend on thread scheduling.
// ------------------------------------------------------------------------------------------

/// @brief Independent random streams derived from SimulationConfig::seed.
enum class Stream : std::uint64_t {
  kScene = 1,      ///< scene layout
  kTruth = 2,      ///< truth mount offsets
  kMotor = 3,      ///< initial motor angle, ripple phase
  kVibration = 4,  ///< vibration frequencies and phases
  kEncoder = 5,    ///< encoder timing jitter (one draw per sample index)
  kFiring = 6,     ///< per-block noise draws (one generator per block of firings)
  kPeople = 7,     ///< walking people: paths
  kRoughness = 8,  ///< surface roughness field: wave vectors and phases
};

/// @brief SplitMix64 finaliser: a bijective 64-bit mixer.
inline std::uint64_t Mix64(std::uint64_t x) {
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// @brief A well-mixed seed for (seed, stream, index).
inline std::uint64_t DeriveSeed(std::uint64_t seed, Stream stream, std::uint64_t index = 0) {
  constexpr std::uint64_t kGolden = 0x9e3779b97f4a7c15ULL;
  return Mix64(Mix64(Mix64(seed + kGolden) ^ static_cast<std::uint64_t>(stream)) + index * kGolden);
}

/// @brief Maps 64 random bits to a double in [0, 1) (53-bit resolution).
inline double ToUnit(std::uint64_t bits) {
  return static_cast<double>(bits >> 11) * (1.0 / 9007199254740992.0);
}

/// @brief Small, fast, portable generator (SplitMix64) with uniform and normal draws.
/// Identical output on every platform (std:: distributions are implementation-defined).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    state_ += 0x9e3779b97f4a7c15ULL;
    return Mix64(state_);
  }
  /// @brief Uniform in [0, 1).
  double Uniform() { return ToUnit(Next()); }
  /// @brief Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// @brief Uniform integer in [lo, hi] (inclusive).
  int UniformInt(int lo, int hi) {
    return lo + static_cast<int>(Uniform() * static_cast<double>(hi - lo + 1));
  }
  /// @brief Random sign, +1 or -1.
  double Sign() { return Uniform() < 0.5 ? -1.0 : 1.0; }
  /// @brief Standard normal draw (Box-Muller; the second value of each pair is cached).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(1.0 - Uniform()));  // 1 - U in (0, 1]
    const double phi = kTwoPi * Uniform();
    spare_ = r * std::sin(phi);
    has_spare_ = true;
    return r * std::cos(phi);
  }

 private:
  std::uint64_t state_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// ------------------------------------------------------------------------------------------
// Mid-360 beam table and firing pattern (sim_mid360.cpp).
// ------------------------------------------------------------------------------------------

/// @brief One row of the Livox beam table.
struct BeamRow {
  std::int64_t index = 0;    ///< 1-based firing index (column 0, "Time/s" in the header)
  double azimuth_deg = 0.0;  ///< [deg] counter-clockwise from +X about +Z
  double zenith_deg = 0.0;   ///< [deg] polar angle down from +Z
};

/// @brief Reads a Livox beam-table CSV (header `Time/s,Azimuth/deg,Zenith/deg`, then rows
/// `index,azimuth,zenith` with consecutive 1-based indices). Throws kIo if unreadable, kParse if
/// malformed or empty.
std::vector<BeamRow> ReadBeamTable(const std::string& path);

/// @brief The extended Mid-360 firing sequence: the table replayed at a fixed rate, each replay
/// turned about the LiDAR z axis.
class FiringPattern {
 public:
  /// @param rows beam table (non-empty)
  /// @param rate_hz [1/s] firing rate
  /// @param replay_step_deg [deg] azimuth turn added per replay of the table
  FiringPattern(const std::vector<BeamRow>& rows, double rate_hz, double replay_step_deg);
  /// @brief Number of table rows (one replay).
  std::size_t rows() const { return cos_az_.size(); }
  /// @brief [s] time of firing i relative to the first firing.
  double Time(std::uint64_t i) const { return static_cast<double>(i) / rate_hz_; }
  /// @brief Unit beam direction of firing i in the LiDAR frame.
  Eigen::Vector3d Direction(std::uint64_t i) const;

 private:
  std::vector<double> cos_az_, sin_az_, sin_zen_, cos_zen_;
  double rate_hz_;
  double replay_step_rad_;
};

// ------------------------------------------------------------------------------------------
// Scene primitives and ray casting (sim_scene.cpp).
// ------------------------------------------------------------------------------------------

/// @brief Primitive shapes. All are expressed in a local frame (centre + orthonormal axes).
enum class Shape : std::uint8_t {
  kRect,      ///< rectangle in the local xy plane, half sizes half.x, half.y
  kDisc,      ///< disc in the local xy plane, radius half.x (surfels)
  kBox,       ///< solid box, half extents half
  kCylinder,  ///< solid cylinder along local z, radius half.x, half length half.z
  kVolume,    ///< volumetric clutter (foliage): ellipsoid with radii half
};

/// @brief One scene primitive in the base frame B.
struct Primitive {
  Shape shape = Shape::kRect;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();    ///< [m] in B
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< columns: local x, y, z in B
  Eigen::Vector3d half = Eigen::Vector3d::Zero();      ///< [m] see Shape
  float reflectivity = 0.5f;                           ///< [0, 1], drives intensity
  float mean_free_path_m = 0.5f;                       ///< kVolume: mean depth of a return
  float pass_probability = 0.0f;  ///< kVolume: chance a ray crosses without any return
  bool capped = true;             ///< kCylinder: closed by end discs
};

/// @brief A ray-surface intersection.
struct Hit {
  double range = 0.0;                                 ///< [m] distance along the unit ray
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit normal facing the ray
  float reflectivity = 0.5f;
};

/// @brief Uniform grid over primitive bounding boxes, traversed with a 3D DDA.
class UniformGrid {
 public:
  /// @brief Bins primitives `ids` of `prims` by their bounding boxes.
  void Build(const std::vector<Primitive>& prims, const std::vector<std::uint32_t>& ids);
  bool empty() const { return items_.empty(); }
  /// @brief Visits the primitives of every cell the ray crosses in [tmin, *tmax], in order.
  /// visit(id) may lower *tmax (a nearer hit); traversal stops once *tmax is behind the cell.
  template <typename Visit>
  void Traverse(const Eigen::Vector3d& o,
                const Eigen::Vector3d& d,
                double tmin,
                double* tmax,
                Visit&& visit) const;

 private:
  Eigen::Vector3d lo_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d cell_ = Eigen::Vector3d::Ones();  ///< [m] cell size per axis
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<std::uint32_t> start_;  ///< CSR offsets, one per cell + 1
  std::vector<std::uint32_t> items_;  ///< primitive ids
};

/// @brief A set of primitives with an acceleration structure. Large primitives (walls,
/// floors) are tested for every ray; the rest are found through a uniform grid.
class Scene {
 public:
  void Add(const Primitive& p) { prims_.push_back(p); }
  /// @brief Builds the acceleration structure; call once after the last Add().
  void Build();
  /// @brief Nearest hit of the ray o + t d (d unit) with t in [tmin, tmax]. `ray_key` is a random
  /// 64-bit key of this ray; volumetric primitives draw their random return depth from it.
  bool Cast(const Eigen::Vector3d& o,
            const Eigen::Vector3d& d,
            double tmin,
            double tmax,
            std::uint64_t ray_key,
            Hit* hit) const;
  /// @brief [m] unsigned distance from p to the nearest surface (0 inside volumetric clutter).
  /// Brute force; for tests and diagnostics.
  double Distance(const Eigen::Vector3d& p) const;
  const std::vector<Primitive>& primitives() const { return prims_; }

 private:
  std::vector<Primitive> prims_;
  std::vector<std::uint32_t> global_;  ///< ids tested for every ray
  UniformGrid grid_;
};

/// @brief Intersects one primitive (id = its index, used to key volumetric draws).
bool IntersectPrimitive(const Primitive& p,
                        std::uint32_t id,
                        const Eigen::Vector3d& o,
                        const Eigen::Vector3d& d,
                        double tmin,
                        double tmax,
                        std::uint64_t ray_key,
                        double* t,
                        Eigen::Vector3d* normal);

/// @brief [m] unsigned distance from p to the surface of one primitive (0 inside kVolume).
double DistanceToPrimitive(const Primitive& p, const Eigen::Vector3d& x);

/// @brief Axis-aligned bounding box of a primitive in B.
void PrimitiveBounds(const Primitive& p, Eigen::Vector3d* lo, Eigen::Vector3d* hi);

/// @brief Size ranges of the room scene (SimulationConfig::room_*).
struct RoomSize {
  double length_min = 12.0, length_max = 25.0;  ///< [m]
  double width_min = 8.0, width_max = 15.0;     ///< [m]
  double height_min = 3.0, height_max = 6.0;    ///< [m]
  double sensor_offset_fraction = 0.7;          ///< see SimulationConfig
};

/// @brief Indoor hall (Site 1): floor, ceiling, four walls with a doorway, pillars, furniture.
Scene MakeRoomScene(std::uint64_t seed, const RoomSize& size = RoomSize{});

/// @brief Surface roughness (SimulationConfig::surface_roughness_m): a stationary Gaussian random
/// field over B as a sum of random cosines (random Fourier features of a Gaussian correlation),
/// seeded from Stream::kRoughness. Thread-safe after construction.
class Roughness {
 public:
  /// @param sigma_m [m] 1-sigma; @param length_m [m] correlation length; 0 sigma: inactive.
  Roughness(double sigma_m, double length_m, std::uint64_t seed);
  bool active() const { return active_; }
  /// @brief [m] displacement of the surface along its normal at the point x of B.
  double At(const Eigen::Vector3d& x) const;

 private:
  static constexpr int kWaves = 64;
  Eigen::Vector3d k_[kWaves];  ///< [rad/m] wave vectors
  double phase_[kWaves] = {};
  double amplitude_ = 0.0;  ///< sigma * sqrt(2 / kWaves)
  bool active_ = false;
};
/// @brief Outdoor (Site 2): sloped ground, facades, trees with foliage crowns, bushes, poles.
Scene MakeTreesScene(std::uint64_t seed);
/// @brief Industrial (Site 3): floor, walls, columns, overhead pipes and beams, tanks.
Scene MakePipesScene(std::uint64_t seed);
/// @brief A flat ground plane 0.6-0.9 m below the sensor, nothing else (x, y unobservable).
Scene MakeFloorScene(std::uint64_t seed);
/// @brief A corridor 1.6-2.4 m wide, 2.5-3 m high and 80 m long, open at both ends.
Scene MakeCorridorScene(std::uint64_t seed);

/// @brief Options of the surfel scene built from a real scan.
struct RealSceneOptions {
  double min_range_m = 0.5;     ///< [m] scan points closer than this are dropped
  double voxel_m = 0.2;         ///< [m] surfel voxel size
  double radius_factor = 0.75;  ///< surfel radius = radius_factor * voxel_m
  bool fill_floor = true;       ///< add a floor disc under the scan's nadir hole
};

/// @brief Surfel scene fitted to a real scan (sim_real_scene.cpp); the scan origin is B's origin.
Scene MakeRealScene(const std::string& path, const RealSceneOptions& options);

/// @brief The scene a config asks for (seeded by config.seed), with the robot's body if
/// config.robot_body.
Scene BuildScene(const SimulationConfig& config);

// ------------------------------------------------------------------------------------------
// Disturbances: the robot's body, walking people, dust and multipath (sim_disturbances.cpp).
// ------------------------------------------------------------------------------------------

/// @brief Adds a quadruped's body box and four legs, fixed in B under the motor (see
/// SimulationConfig::robot_body). Call Scene::Build() afterwards.
void AddRobotBody(Scene* scene);

/// @brief A person walking a straight line at constant speed: a vertical capped cylinder.
struct Walker {
  Eigen::Vector2d start = Eigen::Vector2d::Zero();     ///< [m] axis in B at the first firing
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< [m/s]
  double floor_z = 0.0;                                ///< [m] feet, on the scene's floor
};

/// @brief Draws `count` walkers (seeded, Stream::kPeople) whose paths over `duration_s` keep at
/// least 1.5 m from the sensor and are in its line of sight where the scene allows.
std::vector<Walker> DrawWalkers(const Scene& scene,
                                int count,
                                double duration_s,
                                std::uint64_t seed);

/// @brief Nearest hit of the ray o + t d with a walker where it is at time s [s after the
/// first firing], t in [tmin, tmax]; replaces *hit only by a hit nearer than tmax.
bool CastWalkers(const std::vector<Walker>& walkers,
                 double s,
                 const Eigen::Vector3d& o,
                 const Eigen::Vector3d& d,
                 double tmin,
                 double tmax,
                 Hit* hit);

/// @brief Dust and multipath (SimulationConfig::dust_fraction, multipath_fraction) applied to
/// one return: drawn from the ray's key, never from the block's generator, so that runs without
/// them are unchanged. @param surface_m [m] the true range of the surface hit.
void Disturb(const SimulationConfig& c,
             std::uint64_t ray_key,
             double surface_m,
             double* range,
             float* intensity);

// ------------------------------------------------------------------------------------------
// Template implementation.
// ------------------------------------------------------------------------------------------

template <typename Visit>
void UniformGrid::Traverse(const Eigen::Vector3d& o,
                           const Eigen::Vector3d& d,
                           double tmin,
                           double* tmax,
                           Visit&& visit) const {
  if (items_.empty()) return;
  constexpr double kTiny = 1e-12;
  constexpr double kInf = 1e300;
  double t0 = tmin, t1 = *tmax;
  for (int a = 0; a < 3; ++a) {  // clip the ray to the grid box
    const double hi = lo_[a] + cell_[a] * dims_[a];
    if (std::abs(d[a]) < kTiny) {
      if (o[a] < lo_[a] || o[a] > hi) return;
      continue;
    }
    double ta = (lo_[a] - o[a]) / d[a], tb = (hi - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return;
  Eigen::Vector3i c, step;
  Eigen::Vector3d t_next, t_delta;
  for (int a = 0; a < 3; ++a) {
    const double x = (o[a] + d[a] * t0 - lo_[a]) / cell_[a];
    c[a] = std::clamp(static_cast<int>(std::floor(x)), 0, dims_[a] - 1);
    if (std::abs(d[a]) < kTiny) {
      step[a] = 0, t_next[a] = kInf, t_delta[a] = kInf;
      continue;
    }
    step[a] = d[a] > 0 ? 1 : -1;
    const double boundary = lo_[a] + cell_[a] * (c[a] + (d[a] > 0 ? 1 : 0));
    t_next[a] = (boundary - o[a]) / d[a];
    t_delta[a] = cell_[a] / std::abs(d[a]);
  }
  while (true) {
    const std::size_t cell = (static_cast<std::size_t>(c[2]) * dims_[1] + c[1]) * dims_[0] + c[0];
    for (std::uint32_t k = start_[cell]; k < start_[cell + 1]; ++k) visit(items_[k]);
    int a = 0;
    if (t_next[1] < t_next[a]) a = 1;
    if (t_next[2] < t_next[a]) a = 2;
    if (*tmax <= t_next[a] || t_next[a] > t1) return;
    c[a] += step[a];
    if (c[a] < 0 || c[a] >= dims_[a]) return;
    t_next[a] += t_delta[a];
  }
}

}  // namespace limo::detail
