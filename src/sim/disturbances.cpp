// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// What a real site adds to the ideal scene (SimulationConfig, "Disturbances"): the robot's own
// body under the motor, people walking through the scan, airborne dust and multipath returns,
// and rough surfaces. Each is off by default and draws from its own random stream, so a run
// without it is unchanged bit for bit.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "limo/core/units.hpp"
#include "sim/internal.hpp"

namespace limo::detail {
namespace {

// Robot body (a mid-sized quadruped, motor axis at the B origin above the body's centre).
constexpr double kBodyHalfX = 0.45, kBodyHalfY = 0.2;      ///< [m] body half length and width
constexpr double kBodyTopZ = -0.15, kBodyBottomZ = -0.45;  ///< [m] below the motor origin
constexpr double kLegX = 0.32, kLegY = 0.25;               ///< [m] hips, beside the body
constexpr double kLegRadius = 0.045;                       ///< [m]
constexpr double kFootZ = -0.9;  ///< [m] below any scene's floor (hidden there)
constexpr float kBodyReflectivity = 0.35f;

// People.
constexpr double kPersonRadius = 0.25;    ///< [m]
constexpr double kPersonHeight = 1.7;     ///< [m]
constexpr double kWalkSpeed = 1.2;        ///< [m/s]
constexpr double kMinPathRange = 2.0;     ///< [m] path midpoint from the sensor, horizontally
constexpr double kMaxPathRange = 7.0;     ///< [m]
constexpr double kMinApproach = 1.5;      ///< [m] no path comes closer to the sensor
constexpr double kFloorProbeM = 3.0;      ///< [m] the floor is looked for this far down
constexpr double kDefaultFloorZ = -0.65;  ///< [m] when no floor is found under a path
constexpr int kPathTries = 50;            ///< redraws of a path the sensor cannot see
constexpr float kPersonReflectivity = 0.4f;

// Dust and multipath.
constexpr std::uint64_t kDisturbSalt = 0x5bd1e9955bd1e995ULL;  ///< separates it from other draws
constexpr double kDustMinM = 0.3, kDustMaxM = 4.0;             ///< [m] dust return range
constexpr double kMultipathMinM = 0.2, kMultipathMaxM = 3.0;   ///< [m] extra path length
constexpr float kDustIntensity = 8.0f;
constexpr float kMultipathIntensityFactor = 0.5f;

Primitive Solid(Shape shape, const Eigen::Vector3d& center, const Eigen::Vector3d& half) {
  Primitive p;
  p.shape = shape;
  p.center = center;
  p.half = half;
  p.reflectivity = kBodyReflectivity;
  return p;
}

Primitive PersonAt(const Walker& w, double s) {
  const Eigen::Vector2d xy = w.start + s * w.velocity;
  Primitive p;
  p.shape = Shape::kCylinder;
  p.center = {xy.x(), xy.y(), w.floor_z + 0.5 * kPersonHeight};
  p.half = {kPersonRadius, kPersonRadius, 0.5 * kPersonHeight};
  p.reflectivity = kPersonReflectivity;
  return p;
}

/// Distance from the origin to the segment a-b.
double SegmentRange(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double u = std::clamp(-a.dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + u * ab).norm();
}

/// The sensor sees the point p (at its own height) when nothing is in front of it.
bool InSight(const Scene& scene, const Eigen::Vector2d& p) {
  const double range = p.norm();
  const Eigen::Vector3d d(p.x() / range, p.y() / range, 0.0);
  Hit hit;
  return !scene.Cast(Eigen::Vector3d::Zero(), d, 0.0, range, 0, &hit);
}

}  // namespace

Roughness::Roughness(double sigma_m, double length_m, std::uint64_t seed) {
  active_ = sigma_m > 0.0 && length_m > 0.0;
  if (!active_) return;
  // Wave vectors ~ N(0, I / L^2) give E[cos(k.d)] = exp(-|d|^2 / (2 L^2)): a Gaussian
  // correlation of length L; uniform phases make the sum stationary with variance sigma^2.
  Rng rng(DeriveSeed(seed, Stream::kRoughness));
  for (int w = 0; w < kWaves; ++w) {
    const double kx = rng.Normal(), ky = rng.Normal(), kz = rng.Normal();
    k_[w] = Eigen::Vector3d(kx, ky, kz) / length_m;
    phase_[w] = rng.Uniform(0.0, kTwoPi);
  }
  amplitude_ = sigma_m * std::sqrt(2.0 / kWaves);
}

double Roughness::At(const Eigen::Vector3d& x) const {
  if (!active_) return 0.0;
  double h = 0.0;
  for (int w = 0; w < kWaves; ++w) h += std::cos(k_[w].dot(x) + phase_[w]);
  return amplitude_ * h;
}

void AddRobotBody(Scene* scene) {
  const double mid_z = 0.5 * (kBodyTopZ + kBodyBottomZ);
  scene->Add(Solid(
      Shape::kBox, {0.0, 0.0, mid_z}, {kBodyHalfX, kBodyHalfY, 0.5 * (kBodyTopZ - kBodyBottomZ)}));
  const double leg_half = 0.5 * (kBodyTopZ - kFootZ);
  for (const double x : {-kLegX, kLegX})
    for (const double y : {-kLegY, kLegY})
      scene->Add(Solid(
          Shape::kCylinder, {x, y, kBodyTopZ - leg_half}, {kLegRadius, kLegRadius, leg_half}));
}

std::vector<Walker> DrawWalkers(const Scene& scene,
                                int count,
                                double duration_s,
                                std::uint64_t seed) {
  Rng rng(DeriveSeed(seed, Stream::kPeople));
  std::vector<Walker> walkers;
  for (int k = 0; k < count; ++k) {
    Walker w;
    for (int attempt = 0; attempt < kPathTries; ++attempt) {
      const double r = rng.Uniform(kMinPathRange, kMaxPathRange), a = rng.Uniform(0.0, kTwoPi);
      const double heading = rng.Uniform(0.0, kTwoPi);
      const Eigen::Vector2d mid(r * std::cos(a), r * std::sin(a));
      w.velocity = kWalkSpeed * Eigen::Vector2d(std::cos(heading), std::sin(heading));
      w.start = mid - 0.5 * duration_s * w.velocity;
      const Eigen::Vector2d end = mid + 0.5 * duration_s * w.velocity;
      if (SegmentRange(w.start, end) < kMinApproach) continue;
      if (InSight(scene, w.start) && InSight(scene, mid) && InSight(scene, end)) break;
    }
    // Feet on whatever is below the path's midpoint (the floor, or the ground outdoors).
    const Eigen::Vector2d mid = w.start + 0.5 * duration_s * w.velocity;
    Hit floor;
    w.floor_z =
        scene.Cast({mid.x(), mid.y(), 0.0}, -Eigen::Vector3d::UnitZ(), 0.0, kFloorProbeM, 0, &floor)
            ? -floor.range
            : kDefaultFloorZ;
    walkers.push_back(w);
  }
  return walkers;
}

bool CastWalkers(const std::vector<Walker>& walkers,
                 double s,
                 const Eigen::Vector3d& o,
                 const Eigen::Vector3d& d,
                 double tmin,
                 double tmax,
                 Hit* hit) {
  bool found = false;
  for (std::size_t k = 0; k < walkers.size(); ++k) {
    const Primitive p = PersonAt(walkers[k], s);
    double t = 0.0;
    Eigen::Vector3d n;
    if (!IntersectPrimitive(p, static_cast<std::uint32_t>(k), o, d, tmin, tmax, 0, &t, &n))
      continue;
    tmax = t;
    hit->range = t;
    hit->normal = n;
    hit->reflectivity = p.reflectivity;
    found = true;
  }
  return found;
}

void Disturb(const SimulationConfig& c,
             std::uint64_t ray_key,
             double surface_m,
             double* range,
             float* intensity) {
  const std::uint64_t h = Mix64(ray_key ^ kDisturbSalt);
  const double u = ToUnit(h), v = ToUnit(Mix64(h));
  if (u < c.dust_fraction) {
    if (surface_m <= kDustMinM) return;  // no room for dust in front of the surface
    *range = kDustMinM + (std::min(kDustMaxM, surface_m) - kDustMinM) * v;
    *intensity = kDustIntensity;
  } else if (u < c.dust_fraction + c.multipath_fraction) {
    *range += kMultipathMinM + (kMultipathMaxM - kMultipathMinM) * v;
    *intensity *= kMultipathIntensityFactor;
  }
}

}  // namespace limo::detail
