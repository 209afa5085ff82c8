// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Scene primitives, ray casting with a uniform grid, and the seeded analytic scene generators
// standing in for the paper's three sites (Sec. V). The sensor (B origin) is always clear of
// objects, with the floor 0.5-0.8 m below it; every dimension below is drawn from the seed.
//  - room:  a 12-25 x 8-15 x 3-6 m hall at a random yaw, the sensor off-centre; floor, ceiling,
//           four walls, one with a doorway onto a corridor wall; 2-6 pillars (square or round),
//           4-12 crates, 1-4 shelves against the walls, 0-3 tables.
//  - trees: ground sloped by up to 3 deg; one or two buildings whose facades face the sensor from
//           8-20 m; 10-25 trees (trunk r 0.1-0.4 m, foliage crown 1.2-3.5 m radii, volumetric);
//           5-15 bushes (volumetric), 2-5 poles, 0-2 cars. Few planes, much clutter.
//  - pipes: a 25-50 x 20-40 x 6-10 m industrial hall; floor, one or two walls, a roof over
//           30-70 % of it; 4-12 columns, 2-6 vertical pipes, 1-4 tanks, 2-6 machines; overhead
//           2-4 pipe racks of 2-6 parallel pipes and 5-15 single pipes (r 0.05-0.4 m, 2.5-5 m
//           above the floor, various directions), 4-10 I-beams 4-6 m above the floor.
// Volumetric foliage returns at an exponentially distributed depth inside the ellipsoid, or lets
// the ray through (pass probability, or the depth falls beyond the exit).

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "limo/core/error.hpp"
#include "limo/core/units.hpp"
#include "sim/internal.hpp"

namespace limo::detail {
namespace {

constexpr double kParallelEps = 1e-12;

// Acceleration structure.
constexpr double kGlobalDiagonalM = 8.0;  ///< [m] planar primitives larger than this skip the grid
constexpr std::size_t kCellsPerPrimitive = 8;
constexpr std::size_t kMinCells = 4096;
constexpr std::size_t kMaxCells = std::size_t{1} << 21;
constexpr int kMaxCellsPerAxis = 1024;

// Scene generators.
constexpr int kPlacementTries = 100;
constexpr std::uint64_t kRoomTag = 101, kTreesTag = 102, kPipesTag = 103, kFloorTag = 104,
                        kCorridorTag = 105;

// ---------------------------------------------------------------------------------------------
// Intersection of one primitive in its local frame.
// ---------------------------------------------------------------------------------------------

/// @brief Rectangle or disc in the local xy plane.
bool IntersectPlanar(const Primitive& p,
                     const Eigen::Vector3d& o,
                     const Eigen::Vector3d& d,
                     double tmin,
                     double tmax,
                     double* t,
                     Eigen::Vector3d* n) {
  if (std::abs(d.z()) < kParallelEps) return false;
  const double tt = -o.z() / d.z();
  if (tt < tmin || tt > tmax) return false;
  const double x = o.x() + tt * d.x(), y = o.y() + tt * d.y();
  const bool inside = p.shape == Shape::kRect
                          ? std::abs(x) <= p.half.x() && std::abs(y) <= p.half.y()
                          : x * x + y * y <= p.half.x() * p.half.x();
  if (!inside) return false;
  *t = tt;
  *n = Eigen::Vector3d::UnitZ();
  return true;
}

/// @brief Solid box: the entry face, or the exit face if the ray starts inside.
bool IntersectBox(const Primitive& p,
                  const Eigen::Vector3d& o,
                  const Eigen::Vector3d& d,
                  double tmin,
                  double tmax,
                  double* t,
                  Eigen::Vector3d* n) {
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  int a_near = 0, a_far = 0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < kParallelEps) {
      if (std::abs(o[a]) > p.half[a]) return false;
      continue;
    }
    double t1 = (-p.half[a] - o[a]) / d[a], t2 = (p.half[a] - o[a]) / d[a];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_near) t_near = t1, a_near = a;
    if (t2 < t_far) t_far = t2, a_far = a;
  }
  if (t_near > t_far) return false;
  int axis = a_near;
  if (t_near >= tmin && t_near <= tmax) {
    *t = t_near;
  } else if (t_far >= tmin && t_far <= tmax && t_near < tmin) {
    *t = t_far, axis = a_far;
  } else {
    return false;
  }
  *n = Eigen::Vector3d::Unit(axis);
  return true;
}

/// @brief Cylinder along the local z axis, with end discs if capped.
bool IntersectCylinder(const Primitive& p,
                       const Eigen::Vector3d& o,
                       const Eigen::Vector3d& d,
                       double tmin,
                       double tmax,
                       double* t,
                       Eigen::Vector3d* n) {
  const double r = p.half.x(), h = p.half.z();
  double best = tmax;
  bool found = false;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > kParallelEps) {
    const double b = o.x() * d.x() + o.y() * d.y();
    const double c = o.x() * o.x() + o.y() * o.y() - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0.0) {
      const double s = std::sqrt(disc);
      for (const double root : {(-b - s) / a, (-b + s) / a}) {
        if (root < tmin || root > best || std::abs(o.z() + root * d.z()) > h) continue;
        best = root, found = true;
        *n = Eigen::Vector3d(o.x() + root * d.x(), o.y() + root * d.y(), 0.0) / r;
        break;
      }
    }
  }
  if (p.capped && std::abs(d.z()) > kParallelEps) {
    for (const double z : {-h, h}) {
      const double tc = (z - o.z()) / d.z();
      if (tc < tmin || tc > best) continue;
      const double x = o.x() + tc * d.x(), y = o.y() + tc * d.y();
      if (x * x + y * y > r * r) continue;
      best = tc, found = true;
      *n = Eigen::Vector3d::UnitZ();
    }
  }
  *t = best;
  return found;
}

/// @brief Volumetric clutter: a ray entering the ellipsoid returns at an exponentially
/// distributed depth (mean free path) or, with pass_probability, crosses it without a return.
/// Both draws come from (ray_key, id), so repeated tests of the same ray agree.
bool IntersectVolume(const Primitive& p,
                     std::uint32_t id,
                     const Eigen::Vector3d& o,
                     const Eigen::Vector3d& d,
                     double tmin,
                     double tmax,
                     std::uint64_t ray_key,
                     double* t) {
  const Eigen::Vector3d q = o.cwiseQuotient(p.half), e = d.cwiseQuotient(p.half);
  const double a = e.squaredNorm(), b = q.dot(e), c = q.squaredNorm() - 1.0;
  const double disc = b * b - a * c;
  if (disc < 0.0) return false;
  const double s = std::sqrt(disc);
  const double t_in = std::max((-b - s) / a, tmin), t_out = (-b + s) / a;
  if (t_out <= t_in) return false;
  const std::uint64_t h = Mix64(ray_key ^ Mix64(static_cast<std::uint64_t>(id) + 1));
  if (ToUnit(h) < p.pass_probability) return false;
  const double depth = -p.mean_free_path_m * std::log(1.0 - ToUnit(Mix64(h)));
  const double tt = t_in + depth;
  if (tt > t_out || tt > tmax) return false;
  *t = tt;
  return true;
}

// ---------------------------------------------------------------------------------------------
// Primitive construction helpers.
// ---------------------------------------------------------------------------------------------

/// @brief An orthonormal frame whose third column is z (unit).
Eigen::Matrix3d AxesFromZ(const Eigen::Vector3d& z) {
  const Eigen::Vector3d ref =
      std::abs(z.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d x = ref.cross(z).normalized();
  Eigen::Matrix3d a;
  a << x, z.cross(x), z;
  return a;
}

float Reflectivity(Rng& rng, double lo, double hi) {
  return static_cast<float>(rng.Uniform(lo, hi));
}

/// Half sizes drawn uniformly in [x.first, x.second] etc., in a fixed order (z, y, x). Every
/// statement draws at most once per expression whose order C++ leaves open (function arguments,
/// operands), so the scene is the same whatever the compiler.
Eigen::Vector3d DrawHalfSizes(Rng& rng,
                              std::pair<double, double> x,
                              std::pair<double, double> y,
                              std::pair<double, double> z) {
  const double hz = rng.Uniform(z.first, z.second);
  const double hy = rng.Uniform(y.first, y.second);
  const double hx = rng.Uniform(x.first, x.second);
  return {hx, hy, hz};
}

/// @brief Horizontal rectangle (floor, ceiling) of half sizes hx, hy turned by yaw.
Primitive HorizontalRect(const Eigen::Vector3d& c, double yaw, double hx, double hy, float refl) {
  Primitive p;
  p.shape = Shape::kRect;
  p.center = c;
  p.axes = RotZ(yaw);
  p.half = {hx, hy, 0.0};
  p.reflectivity = refl;
  return p;
}

/// @brief Vertical rectangle between the 2D points a and b, from height z0 to z1.
Primitive VerticalRect(
    const Eigen::Vector2d& a, const Eigen::Vector2d& b, double z0, double z1, float refl) {
  const Eigen::Vector2d u = (b - a).normalized();
  Primitive p;
  p.shape = Shape::kRect;
  p.center = {0.5 * (a.x() + b.x()), 0.5 * (a.y() + b.y()), 0.5 * (z0 + z1)};
  p.axes << u.x(), 0.0, u.y(), u.y(), 0.0, -u.x(), 0.0, 1.0, 0.0;  // x along wall, y up
  p.half = {0.5 * (b - a).norm(), 0.5 * (z1 - z0), 0.0};
  p.reflectivity = refl;
  return p;
}

/// @brief Solid box with half extents `half`, turned by yaw about z.
Primitive Box(const Eigen::Vector3d& c, double yaw, const Eigen::Vector3d& half, float refl) {
  Primitive p;
  p.shape = Shape::kBox;
  p.center = c;
  p.axes = RotZ(yaw);
  p.half = half;
  p.reflectivity = refl;
  return p;
}

/// @brief Box between two 3D points along its length, with a cross-section (width, height) and
/// the width axis horizontal.
Primitive Beam(
    const Eigen::Vector3d& a, const Eigen::Vector3d& b, double width, double height, float refl) {
  const Eigen::Vector3d dir = (b - a).normalized();
  return Box(0.5 * (a + b),
             std::atan2(dir.y(), dir.x()),
             {0.5 * (b - a).norm(), 0.5 * width, 0.5 * height},
             refl);
}

/// @brief Cylinder of radius r between the points a and b.
Primitive Cylinder(
    const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, float refl, bool capped = true) {
  Primitive p;
  p.shape = Shape::kCylinder;
  p.center = 0.5 * (a + b);
  p.axes = AxesFromZ((b - a).normalized());
  p.half = {r, r, 0.5 * (b - a).norm()};
  p.reflectivity = refl;
  p.capped = capped;
  return p;
}

/// @brief Volumetric ellipsoid (foliage) with radii `radii`, turned by yaw.
Primitive Foliage(const Eigen::Vector3d& c,
                  double yaw,
                  const Eigen::Vector3d& radii,
                  double mean_free_path,
                  double pass_probability,
                  float refl) {
  Primitive p;
  p.shape = Shape::kVolume;
  p.center = c;
  p.axes = RotZ(yaw);
  p.half = radii;
  p.mean_free_path_m = static_cast<float>(mean_free_path);
  p.pass_probability = static_cast<float>(pass_probability);
  p.reflectivity = refl;
  return p;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Primitive queries.
// ---------------------------------------------------------------------------------------------

bool IntersectPrimitive(const Primitive& p,
                        std::uint32_t id,
                        const Eigen::Vector3d& o,
                        const Eigen::Vector3d& d,
                        double tmin,
                        double tmax,
                        std::uint64_t ray_key,
                        double* t,
                        Eigen::Vector3d* normal) {
  const Eigen::Vector3d lo = p.axes.transpose() * (o - p.center);
  const Eigen::Vector3d ld = p.axes.transpose() * d;
  Eigen::Vector3d n_local = Eigen::Vector3d::UnitZ();
  bool hit = false;
  switch (p.shape) {
    case Shape::kRect:
    case Shape::kDisc:
      hit = IntersectPlanar(p, lo, ld, tmin, tmax, t, &n_local);
      break;
    case Shape::kBox:
      hit = IntersectBox(p, lo, ld, tmin, tmax, t, &n_local);
      break;
    case Shape::kCylinder:
      hit = IntersectCylinder(p, lo, ld, tmin, tmax, t, &n_local);
      break;
    case Shape::kVolume:
      hit = IntersectVolume(p, id, lo, ld, tmin, tmax, ray_key, t);
      n_local = -ld;  // foliage: treat the return as facing the ray
      break;
  }
  if (!hit) return false;
  *normal = p.axes * n_local;
  if (normal->dot(d) > 0.0) *normal = -*normal;
  return true;
}

double DistanceToPrimitive(const Primitive& p, const Eigen::Vector3d& x) {
  const Eigen::Vector3d q = p.axes.transpose() * (x - p.center);
  const double rho = std::hypot(q.x(), q.y());
  switch (p.shape) {
    case Shape::kRect: {
      const double dx = std::max(std::abs(q.x()) - p.half.x(), 0.0);
      const double dy = std::max(std::abs(q.y()) - p.half.y(), 0.0);
      return std::sqrt(dx * dx + dy * dy + q.z() * q.z());
    }
    case Shape::kDisc:
      return std::hypot(std::max(rho - p.half.x(), 0.0), q.z());
    case Shape::kBox: {
      const Eigen::Vector3d a = q.cwiseAbs() - p.half;
      const double outside = a.cwiseMax(0.0).norm();
      return outside > 0.0 ? outside : -a.maxCoeff();
    }
    case Shape::kCylinder: {
      const double dr = rho - p.half.x(), dz = std::abs(q.z()) - p.half.z();
      if (!p.capped) return dz <= 0.0 ? std::abs(dr) : std::hypot(dr, dz);
      if (dr <= 0.0 && dz <= 0.0) return std::min(-dr, -dz);
      return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0));
    }
    case Shape::kVolume: {
      const double k = q.cwiseQuotient(p.half).norm();
      return k <= 1.0 ? 0.0 : (k - 1.0) * p.half.minCoeff();
    }
  }
  return std::numeric_limits<double>::infinity();
}

void PrimitiveBounds(const Primitive& p, Eigen::Vector3d* lo, Eigen::Vector3d* hi) {
  const Eigen::Matrix3d abs_axes = p.axes.cwiseAbs();
  Eigen::Vector3d ext = Eigen::Vector3d::Zero();
  switch (p.shape) {
    case Shape::kRect:
      ext = abs_axes.col(0) * p.half.x() + abs_axes.col(1) * p.half.y();
      break;
    case Shape::kDisc:
      ext = p.half.x() *
            (Eigen::Vector3d::Ones() - p.axes.col(2).cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
      break;
    case Shape::kBox:
      ext = abs_axes * p.half;
      break;
    case Shape::kCylinder:
      ext = abs_axes.col(2) * p.half.z() +
            p.half.x() *
                (Eigen::Vector3d::Ones() - p.axes.col(2).cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
      break;
    case Shape::kVolume:
      ext = (p.axes * p.half.asDiagonal()).rowwise().norm();
      break;
  }
  *lo = p.center - ext;
  *hi = p.center + ext;
}

// ---------------------------------------------------------------------------------------------
// Uniform grid and scene.
// ---------------------------------------------------------------------------------------------

void UniformGrid::Build(const std::vector<Primitive>& prims,
                        const std::vector<std::uint32_t>& ids) {
  items_.clear();
  start_.clear();
  if (ids.empty()) return;
  std::vector<Eigen::Vector3d> los(ids.size()), his(ids.size());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    PrimitiveBounds(prims[ids[k]], &los[k], &his[k]);
    lo = lo.cwiseMin(los[k]);
    hi = hi.cwiseMax(his[k]);
  }
  constexpr double kPad = 1e-3;  // [m] keeps boundary surfaces strictly inside
  lo_ = lo.array() - kPad;
  const Eigen::Vector3d ext = (hi - lo).array() + 2.0 * kPad;
  const std::size_t target = std::clamp(ids.size() * kCellsPerPrimitive, kMinCells, kMaxCells);
  const double cell = std::cbrt(ext.prod() / static_cast<double>(target));
  for (int a = 0; a < 3; ++a) {
    dims_[a] = std::clamp(static_cast<int>(std::ceil(ext[a] / cell)), 1, kMaxCellsPerAxis);
    cell_[a] = ext[a] / dims_[a];
  }
  const auto cell_range = [&](const Eigen::Vector3d& p) {
    Eigen::Vector3i c;
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp(static_cast<int>(std::floor((p[a] - lo_[a]) / cell_[a])), 0, dims_[a] - 1);
    return c;
  };
  const std::size_t n_cells = static_cast<std::size_t>(dims_.prod());
  std::vector<std::uint32_t> count(n_cells + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {  // pass 0 counts, pass 1 fills
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const Eigen::Vector3i c0 = cell_range(los[k]), c1 = cell_range(his[k]);
      for (int z = c0.z(); z <= c1.z(); ++z)
        for (int y = c0.y(); y <= c1.y(); ++y)
          for (int x = c0.x(); x <= c1.x(); ++x) {
            const std::size_t cell_id = (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x;
            if (pass == 0)
              ++count[cell_id + 1];
            else
              items_[count[cell_id]++] = ids[k];
          }
    }
    if (pass == 0) {
      for (std::size_t c = 0; c < n_cells; ++c) count[c + 1] += count[c];
      start_ = count;
      items_.resize(count[n_cells]);
    }
  }
}

void Scene::Build() {
  std::vector<std::uint32_t> small;
  global_.clear();
  for (std::uint32_t id = 0; id < prims_.size(); ++id) {
    // Large walls and floors cross most cells: test them for every ray instead. Long pipes and
    // beams go into the grid (their boxes are thin along at least one axis).
    const Primitive& p = prims_[id];
    Eigen::Vector3d lo, hi;
    PrimitiveBounds(p, &lo, &hi);
    const bool planar = p.shape == Shape::kRect || p.shape == Shape::kDisc;
    (planar && (hi - lo).norm() > kGlobalDiagonalM ? global_ : small).push_back(id);
  }
  grid_.Build(prims_, small);
}

bool Scene::Cast(const Eigen::Vector3d& o,
                 const Eigen::Vector3d& d,
                 double tmin,
                 double tmax,
                 std::uint64_t ray_key,
                 Hit* hit) const {
  double best = tmax;
  std::int64_t best_id = -1;
  Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
  const auto test = [&](std::uint32_t id) {
    double t;
    Eigen::Vector3d n;
    if (IntersectPrimitive(prims_[id], id, o, d, tmin, best, ray_key, &t, &n))
      best = t, best_id = id, best_n = n;
  };
  for (const std::uint32_t id : global_) test(id);
  grid_.Traverse(o, d, tmin, &best, test);
  if (best_id < 0) return false;
  hit->range = best;
  hit->normal = best_n;
  hit->reflectivity = prims_[static_cast<std::size_t>(best_id)].reflectivity;
  return true;
}

double Scene::Distance(const Eigen::Vector3d& p) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Primitive& prim : prims_) best = std::min(best, DistanceToPrimitive(prim, p));
  return best;
}

// ---------------------------------------------------------------------------------------------
// Scene generators. The sensor (B origin) stands at the origin; the floor is 0.5-0.8 m below.
// ---------------------------------------------------------------------------------------------

namespace {

/// @brief A horizontally rotated and shifted layout frame: local (u, v) -> B (x, y).
struct Layout {
  Eigen::Matrix2d rot = Eigen::Matrix2d::Identity();
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  double yaw = 0.0;
  Eigen::Vector2d ToB(double u, double v) const { return rot * Eigen::Vector2d(u, v) + shift; }
  Eigen::Vector3d ToB(double u, double v, double z) const {
    const Eigen::Vector2d p = ToB(u, v);
    return {p.x(), p.y(), z};
  }
};

/// @brief Layout with a random yaw, placing the local point `sensor` at the B origin.
Layout MakeLayout(double yaw, const Eigen::Vector2d& sensor) {
  Layout l;
  l.yaw = yaw;
  l.rot = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  l.shift = -(l.rot * sensor);
  return l;
}

/// @brief Draws a point in [lo, hi] at least `clearance` from `avoid`; false after many tries.
bool DrawClearPoint(Rng& rng,
                    const Eigen::Vector2d& lo,
                    const Eigen::Vector2d& hi,
                    const Eigen::Vector2d& avoid,
                    double clearance,
                    Eigen::Vector2d* out) {
  for (int k = 0; k < kPlacementTries; ++k) {
    const double py = rng.Uniform(lo.y(), hi.y());  // draws in a fixed order (y first)
    const double px = rng.Uniform(lo.x(), hi.x());
    const Eigen::Vector2d p(px, py);
    if ((p - avoid).norm() < clearance) continue;
    *out = p;
    return true;
  }
  return false;
}

/// @brief Draws a point at a horizontal range in [r0, r1] around the origin.
Eigen::Vector2d DrawRingPoint(Rng& rng, double r0, double r1) {
  const double r = rng.Uniform(r0, r1), a = rng.Uniform(0.0, kTwoPi);
  return {r * std::cos(a), r * std::sin(a)};
}

// ----- Room -----

struct Room {
  double length = 0, width = 0, height = 0, floor_z = 0;
  Eigen::Vector2d sensor = Eigen::Vector2d::Zero();  ///< sensor in room coordinates
  Layout layout;
};

Room DrawRoom(Rng& rng, const RoomSize& size) {
  Room r;
  r.length = rng.Uniform(size.length_min, size.length_max);
  r.width = rng.Uniform(size.width_min, size.width_max);
  r.height = rng.Uniform(size.height_min, size.height_max);
  r.floor_z = -rng.Uniform(0.5, 0.8);
  constexpr double kWallClearance = 2.5;  // [m] sensor to the nearest wall, at least
  const double f = size.sensor_offset_fraction;
  r.sensor = {rng.Uniform(-1.0, 1.0) * (0.5 * r.length - kWallClearance) * f,
              rng.Uniform(-1.0, 1.0) * (0.5 * r.width - kWallClearance) * f};
  r.layout = MakeLayout(rng.Uniform(0.0, kTwoPi), r.sensor);
  return r;
}

/// @brief Floor and ceiling (extended past the walls, seen through the doorway) and four walls,
/// one with a doorway opening onto a corridor wall.
void AddRoomShell(const Room& r, Rng& rng, Scene* s) {
  constexpr double kOverhang = 5.0;  // [m] floor/ceiling beyond the walls
  const double hl = 0.5 * r.length, hw = 0.5 * r.width, z0 = r.floor_z, z1 = z0 + r.height;
  const Eigen::Vector2d c = r.layout.ToB(0.0, 0.0);
  s->Add(HorizontalRect({c.x(), c.y(), z0},
                        r.layout.yaw,
                        hl + kOverhang,
                        hw + kOverhang,
                        Reflectivity(rng, 0.15, 0.4)));
  s->Add(HorizontalRect({c.x(), c.y(), z1},
                        r.layout.yaw,
                        hl + kOverhang,
                        hw + kOverhang,
                        Reflectivity(rng, 0.5, 0.9)));
  const Eigen::Vector2d corner[4] = {{-hl, -hw}, {hl, -hw}, {hl, hw}, {-hl, hw}};
  const int door_wall = rng.UniformInt(0, 3);
  for (int w = 0; w < 4; ++w) {
    const Eigen::Vector2d a = corner[w], b = corner[(w + 1) % 4];
    const float refl = Reflectivity(rng, 0.3, 0.8);
    if (w != door_wall) {
      s->Add(VerticalRect(r.layout.ToB(a.x(), a.y()), r.layout.ToB(b.x(), b.y()), z0, z1, refl));
      continue;
    }
    const double len = (b - a).norm(), door_w = rng.Uniform(1.2, 2.5);
    const double door_h = std::min(rng.Uniform(2.1, 2.8), r.height - 0.3);
    const double at = rng.Uniform(1.0, len - door_w - 1.0);
    const Eigen::Vector2d u = (b - a) / len, out(u.y(), -u.x());  // corner order: CCW
    const Eigen::Vector2d d0 = a + u * at, d1 = d0 + u * door_w;
    const auto to_b = [&](const Eigen::Vector2d& p) { return r.layout.ToB(p.x(), p.y()); };
    s->Add(VerticalRect(to_b(a), to_b(d0), z0, z1, refl));
    s->Add(VerticalRect(to_b(d1), to_b(b), z0, z1, refl));
    s->Add(VerticalRect(to_b(d0), to_b(d1), z0 + door_h, z1, refl));
    const double gap = rng.Uniform(2.0, 4.0);  // corridor wall behind the doorway
    s->Add(VerticalRect(to_b(d0 + out * gap - u * 2.0),
                        to_b(d1 + out * gap + u * 2.0),
                        z0,
                        z1,
                        Reflectivity(rng, 0.3, 0.8)));
  }
}

/// @brief Pillars (square or round) from floor to ceiling, clear of the sensor.
void AddPillars(const Room& r, Rng& rng, Scene* s) {
  const int n = rng.UniformInt(2, 6);
  const double hl = 0.5 * r.length - 1.0, hw = 0.5 * r.width - 1.0;
  for (int k = 0; k < n; ++k) {
    const double size = rng.Uniform(0.3, 0.8);
    Eigen::Vector2d p;
    if (!DrawClearPoint(rng, {-hl, -hw}, {hl, hw}, r.sensor, 1.5 + size, &p)) continue;
    const Eigen::Vector3d base = r.layout.ToB(p.x(), p.y(), r.floor_z);
    const Eigen::Vector3d top = base + Eigen::Vector3d(0.0, 0.0, r.height);
    const float refl = Reflectivity(rng, 0.3, 0.7);
    if (rng.Uniform() < 0.3) {
      s->Add(Cylinder(base, top, 0.5 * size, refl));
    } else {
      s->Add(Box(0.5 * (base + top), r.layout.yaw, {0.5 * size, 0.5 * size, 0.5 * r.height}, refl));
    }
  }
}

/// @brief A table: a thin top on four legs.
void AddTable(const Room& r, const Eigen::Vector2d& p, double yaw, Rng& rng, Scene* s) {
  const double len = rng.Uniform(1.2, 2.0), dep = rng.Uniform(0.7, 1.0), h = 0.75;
  constexpr double kTop = 0.04, kLeg = 0.05;  // [m] top thickness, leg size
  const float refl = Reflectivity(rng, 0.2, 0.7);
  const Eigen::Vector3d c = r.layout.ToB(p.x(), p.y(), r.floor_z + h - 0.5 * kTop);
  s->Add(Box(c, yaw, {0.5 * len, 0.5 * dep, 0.5 * kTop}, refl));
  const Eigen::Matrix2d rot = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  for (const double su : {-1.0, 1.0})
    for (const double sv : {-1.0, 1.0}) {
      const Eigen::Vector2d off =
          rot * Eigen::Vector2d(su * (0.5 * len - kLeg), sv * (0.5 * dep - kLeg));
      const Eigen::Vector3d leg(c.x() + off.x(), c.y() + off.y(), r.floor_z + 0.5 * (h - kTop));
      s->Add(Box(leg, yaw, {0.5 * kLeg, 0.5 * kLeg, 0.5 * (h - kTop)}, refl));
    }
}

/// @brief Crates and cabinets on the floor, some turned against the room.
void AddCrates(const Room& r, Rng& rng, Scene* s) {
  const double hl = 0.5 * r.length, hw = 0.5 * r.width;
  const int n_boxes = rng.UniformInt(4, 12);
  for (int k = 0; k < n_boxes; ++k) {
    const Eigen::Vector3d half = DrawHalfSizes(rng, {0.2, 1.0}, {0.2, 0.75}, {0.2, 1.0});
    const double reach = half.head<2>().norm();
    Eigen::Vector2d p;
    if (!DrawClearPoint(
            rng, {-hl + reach, -hw + reach}, {hl - reach, hw - reach}, r.sensor, 1.2 + reach, &p))
      continue;
    const double yaw = r.layout.yaw + (rng.Uniform() < 0.5 ? 0.0 : rng.Uniform(0.0, kPi));
    s->Add(Box(
        r.layout.ToB(p.x(), p.y(), r.floor_z + half.z()), yaw, half, Reflectivity(rng, 0.1, 0.8)));
  }
}

/// @brief Shelves against the long walls, a few tables.
void AddFurniture(const Room& r, Rng& rng, Scene* s) {
  const double hl = 0.5 * r.length, hw = 0.5 * r.width;
  const int n_shelves = rng.UniformInt(1, 4);
  for (int k = 0; k < n_shelves; ++k) {  // against the long walls (v = +-hw)
    const Eigen::Vector3d half = DrawHalfSizes(rng, {0.5, 1.5}, {0.2, 0.3}, {0.9, 1.25});
    const double side = rng.Sign();
    const double u = rng.Uniform(-hl + half.x() + 0.2, hl - half.x() - 0.2);
    const double v = side * (hw - half.y() - 0.02);
    if ((Eigen::Vector2d(u, v) - r.sensor).norm() < 1.5 + half.x()) continue;
    s->Add(Box(
        r.layout.ToB(u, v, r.floor_z + half.z()), r.layout.yaw, half, Reflectivity(rng, 0.2, 0.7)));
  }
  const int n_tables = rng.UniformInt(0, 3);
  for (int k = 0; k < n_tables; ++k) {
    Eigen::Vector2d p;
    if (!DrawClearPoint(rng, {-hl + 1.5, -hw + 1.5}, {hl - 1.5, hw - 1.5}, r.sensor, 2.0, &p))
      continue;
    AddTable(r, p, r.layout.yaw + rng.Uniform(-0.3, 0.3), rng, s);
  }
}

// ----- Trees -----

/// @brief A gently sloped ground plane through (0, 0, z0).
struct Ground {
  double z0 = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double Z(const Eigen::Vector2d& p) const {
    return z0 - (normal.x() * p.x() + normal.y() * p.y()) / normal.z();
  }
  Eigen::Vector3d At(const Eigen::Vector2d& p) const { return {p.x(), p.y(), Z(p)}; }
};

/// @brief A building footprint (for keeping trees out of buildings).
struct Footprint {
  Eigen::Vector2d center;
  Eigen::Matrix2d rot;
  Eigen::Vector2d half;
  bool Contains(const Eigen::Vector2d& p, double margin) const {
    const Eigen::Vector2d q = (rot.transpose() * (p - center)).cwiseAbs();
    return q.x() < half.x() + margin && q.y() < half.y() + margin;
  }
};

bool InsideAny(const std::vector<Footprint>& fps, const Eigen::Vector2d& p, double margin) {
  for (const Footprint& f : fps)
    if (f.Contains(p, margin)) return true;
  return false;
}

/// @brief Draws a ground point at a horizontal range in [r0, r1], `margin` clear of every
/// building; false after many tries.
bool DrawOutdoorPoint(Rng& rng,
                      double r0,
                      double r1,
                      const std::vector<Footprint>& fps,
                      double margin,
                      Eigen::Vector2d* out) {
  for (int k = 0; k < kPlacementTries; ++k) {
    *out = DrawRingPoint(rng, r0, r1);
    if (!InsideAny(fps, *out, margin)) return true;
  }
  return false;
}

/// @brief One or two buildings whose facades face the sensor from 8-20 m.
std::vector<Footprint> AddFacades(const Ground& g, Rng& rng, Scene* s) {
  std::vector<Footprint> fps;
  const int n = rng.UniformInt(1, 2);
  const double first_dir = rng.Uniform(0.0, kTwoPi);
  for (int k = 0; k < n; ++k) {
    const double dir = k == 0 ? first_dir : first_dir + rng.Uniform(80.0, 280.0) * kDegToRad;
    const double dist = rng.Uniform(8.0, 20.0), depth = rng.Uniform(8.0, 15.0);
    const double length = rng.Uniform(15.0, 40.0), height = rng.Uniform(6.0, 15.0);
    constexpr double kSink = 2.0;  // [m] below the ground so slopes leave no gap
    const Eigen::Vector2d c = (dist + 0.5 * depth) * Eigen::Vector2d(std::cos(dir), std::sin(dir));
    const Eigen::Vector3d half(0.5 * depth, 0.5 * length, 0.5 * (height + kSink));
    s->Add(Box(
        {c.x(), c.y(), g.Z(c) + 0.5 * (height - kSink)}, dir, half, Reflectivity(rng, 0.3, 0.8)));
    fps.push_back({c, Eigen::Rotation2Dd(dir).toRotationMatrix(), half.head<2>()});
  }
  return fps;
}

/// @brief Trees: a vertical trunk reaching into a volumetric crown.
void AddTrees(const Ground& g, const std::vector<Footprint>& fps, Rng& rng, Scene* s) {
  const int n = rng.UniformInt(10, 25);
  for (int k = 0; k < n; ++k) {
    const double rc = rng.Uniform(1.2, 3.5), rcz = rng.Uniform(1.2, 3.5);
    const double trunk_r = rng.Uniform(0.1, 0.4), base_h = rng.Uniform(1.5, 4.0);
    Eigen::Vector2d p;
    if (!DrawOutdoorPoint(rng, 2.5, 25.0, fps, rc + 0.5, &p)) continue;
    const Eigen::Vector3d foot = g.At(p) - Eigen::Vector3d(0.0, 0.0, 0.5);
    const Eigen::Vector3d crown = g.At(p) + Eigen::Vector3d(0.0, 0.0, base_h + rcz);
    s->Add(Cylinder(foot, crown, trunk_r, Reflectivity(rng, 0.2, 0.45)));
    // Drawn in a fixed order (the last argument first).
    const float refl = Reflectivity(rng, 0.3, 0.6);
    const double gap = rng.Uniform(0.05, 0.3), density = rng.Uniform(0.3, 1.0);
    const double stretch = rng.Uniform(0.8, 1.2), yaw = rng.Uniform(0.0, kPi);
    s->Add(Foliage(crown, yaw, {rc, rc * stretch, rcz}, density, gap, refl));
  }
}

/// @brief Bushes (dense low foliage), poles and a few parked cars.
void AddClutter(const Ground& g, const std::vector<Footprint>& fps, Rng& rng, Scene* s) {
  const int n_bushes = rng.UniformInt(5, 15);
  for (int k = 0; k < n_bushes; ++k) {
    const double rh = rng.Uniform(0.4, 1.2), rv = rng.Uniform(0.3, 0.9);
    Eigen::Vector2d p;
    if (!DrawOutdoorPoint(rng, 2.0 + rh, 20.0, fps, rh, &p)) continue;
    const float refl = Reflectivity(rng, 0.3, 0.6);  // drawn last argument first
    const double gap = rng.Uniform(0.0, 0.1), density = rng.Uniform(0.15, 0.4);
    const double stretch = rng.Uniform(0.7, 1.0), yaw = rng.Uniform(0.0, kPi);
    s->Add(Foliage(g.At(p) + Eigen::Vector3d(0.0, 0.0, 0.6 * rv),
                   yaw,
                   {rh, rh * stretch, rv},
                   density,
                   gap,
                   refl));
  }
  const int n_poles = rng.UniformInt(2, 5);
  for (int k = 0; k < n_poles; ++k) {
    Eigen::Vector2d p;
    if (!DrawOutdoorPoint(rng, 2.0, 20.0, fps, 0.5, &p)) continue;
    const Eigen::Vector3d foot = g.At(p) - Eigen::Vector3d(0.0, 0.0, 0.3);
    const float refl = Reflectivity(rng, 0.3, 0.8);  // drawn last argument first
    const double radius = rng.Uniform(0.05, 0.12), height = rng.Uniform(3.0, 8.0);
    s->Add(Cylinder(foot, foot + Eigen::Vector3d(0.0, 0.0, height), radius, refl));
  }
  const int n_cars = rng.UniformInt(0, 2);
  for (int k = 0; k < n_cars; ++k) {
    Eigen::Vector2d p;
    if (!DrawOutdoorPoint(rng, 4.0, 20.0, fps, 3.0, &p)) continue;
    const Eigen::Vector3d half(2.25, 0.9, 0.75);
    const float refl = Reflectivity(rng, 0.1, 0.9);  // drawn last argument first
    const double yaw = rng.Uniform(0.0, kPi);
    s->Add(Box(g.At(p) + Eigen::Vector3d(0.0, 0.0, half.z() - 0.1), yaw, half, refl));
  }
}

// ----- Pipes -----

struct Hall {
  double length = 0, width = 0, height = 0, floor_z = 0;
  Layout layout;  ///< hall centre at local (0, 0)
  Eigen::Vector2d sensor = Eigen::Vector2d::Zero();
};

Hall DrawHall(Rng& rng) {
  Hall h;
  h.length = rng.Uniform(25.0, 50.0);
  h.width = rng.Uniform(20.0, 40.0);
  h.height = rng.Uniform(6.0, 10.0);
  h.floor_z = -rng.Uniform(0.5, 0.8);
  h.sensor = {rng.Uniform(-0.25, 0.25) * h.length, rng.Uniform(-0.25, 0.25) * h.width};
  h.layout = MakeLayout(rng.Uniform(0.0, kTwoPi), h.sensor);
  return h;
}

/// @brief Floor, one or two end walls and a partial ceiling (roof over part of the hall).
void AddHallShell(const Hall& h, Rng& rng, Scene* s) {
  const double hl = 0.5 * h.length, hw = 0.5 * h.width, z0 = h.floor_z, z1 = z0 + h.height;
  const Eigen::Vector2d c = h.layout.ToB(0.0, 0.0);
  s->Add(HorizontalRect(
      {c.x(), c.y(), z0}, h.layout.yaw, hl + 5.0, hw + 5.0, Reflectivity(rng, 0.1, 0.35)));
  const double far_end = h.sensor.x() > 0.0 ? -hl : hl;  // the wall farther from the sensor
  s->Add(VerticalRect(
      h.layout.ToB(far_end, -hw), h.layout.ToB(far_end, hw), z0, z1, Reflectivity(rng, 0.3, 0.8)));
  if (rng.Uniform() < 0.5) {
    const double side = rng.Sign() * hw;
    s->Add(VerticalRect(
        h.layout.ToB(-hl, side), h.layout.ToB(hl, side), z0, z1, Reflectivity(rng, 0.3, 0.8)));
  }
  const double covered = rng.Uniform(0.3, 0.7) * h.length;
  const double u0 = rng.Sign() > 0 ? hl - 0.5 * covered : -hl + 0.5 * covered;
  const Eigen::Vector2d rc = h.layout.ToB(u0, 0.0);
  s->Add(HorizontalRect(
      {rc.x(), rc.y(), z1}, h.layout.yaw, 0.5 * covered, hw, Reflectivity(rng, 0.3, 0.7)));
}

/// @brief Columns (square or I-section), vertical pipes, tanks and machinery on the floor.
void AddFloorStructures(const Hall& h, Rng& rng, Scene* s) {
  const Eigen::Vector2d lo(-0.5 * h.length + 1.0, -0.5 * h.width + 1.0), hi = -lo;
  const double z0 = h.floor_z, z1 = z0 + h.height;
  Eigen::Vector2d p;
  const int n_columns = rng.UniformInt(4, 12);
  for (int k = 0; k < n_columns; ++k) {
    const double size = rng.Uniform(0.3, 0.6);
    if (!DrawClearPoint(rng, lo, hi, h.sensor, 1.5 + size, &p)) continue;
    s->Add(Box(h.layout.ToB(p.x(), p.y(), 0.5 * (z0 + z1)),
               h.layout.yaw,
               {0.5 * size, 0.5 * size, 0.5 * h.height},
               Reflectivity(rng, 0.2, 0.7)));
  }
  const int n_vertical = rng.UniformInt(2, 6);
  for (int k = 0; k < n_vertical; ++k) {
    if (!DrawClearPoint(rng, lo, hi, h.sensor, 2.0, &p)) continue;
    const Eigen::Vector3d a = h.layout.ToB(p.x(), p.y(), z0);
    const float refl = Reflectivity(rng, 0.2, 0.8);  // drawn last argument first
    const double radius = rng.Uniform(0.05, 0.2);
    s->Add(Cylinder(a, a + Eigen::Vector3d(0.0, 0.0, h.height), radius, refl));
  }
  const int n_tanks = rng.UniformInt(1, 4);
  for (int k = 0; k < n_tanks; ++k) {
    const double r = rng.Uniform(1.0, 2.5);
    if (!DrawClearPoint(rng, lo, hi, h.sensor, 4.0 + r, &p)) continue;
    const Eigen::Vector3d a = h.layout.ToB(p.x(), p.y(), z0 - 0.1);
    const float refl = Reflectivity(rng, 0.3, 0.8);  // drawn last argument first
    const double height = rng.Uniform(2.0, 6.0);
    s->Add(Cylinder(a, a + Eigen::Vector3d(0.0, 0.0, height), r, refl));
  }
  const int n_machines = rng.UniformInt(2, 6);
  for (int k = 0; k < n_machines; ++k) {
    const Eigen::Vector3d half = DrawHalfSizes(rng, {0.5, 1.5}, {0.5, 1.5}, {0.4, 1.2});
    if (!DrawClearPoint(rng, lo, hi, h.sensor, 1.5 + half.head<2>().norm(), &p)) continue;
    const float refl = Reflectivity(rng, 0.1, 0.8);  // drawn last argument first
    const double yaw = h.layout.yaw + rng.Uniform(0.0, kPi);
    s->Add(Box(h.layout.ToB(p.x(), p.y(), z0 + half.z()), yaw, half, refl));
  }
}

/// @brief A straight horizontal run between two points in B.
struct Run {
  Eigen::Vector3d a, b;
};

/// @brief A run of direction angle `dir` at height z, 10-30 m long, passing within 10 m of the
/// sensor.
Run DrawRun(Rng& rng, double dir, double z) {
  const Eigen::Vector2d u(std::cos(dir), std::sin(dir)), n(-u.y(), u.x());
  const double along = rng.Uniform(-5.0, 5.0);  // drawn in a fixed order
  const double across = rng.Uniform(-10.0, 10.0);
  const Eigen::Vector2d mid = n * across + u * along;
  const double half = 0.5 * rng.Uniform(10.0, 30.0);
  const Eigen::Vector2d a = mid - u * half, b = mid + u * half;
  return {{a.x(), a.y(), z}, {b.x(), b.y(), z}};
}

/// @brief Pipe racks (parallel bundles), single pipes in various directions, and I-beams.
void AddOverhead(const Hall& h, Rng& rng, Scene* s) {
  const double z_max = h.floor_z + h.height - 0.3;
  const int n_racks = rng.UniformInt(2, 4);
  for (int k = 0; k < n_racks; ++k) {
    double dir = 0.0;
    if (rng.Uniform() < 0.7) {
      const int quarter = rng.UniformInt(0, 1);  // drawn in a fixed order
      dir = h.layout.yaw + quarter * 0.5 * kPi + rng.Uniform(-5.0, 5.0) * kDegToRad;
    } else {
      dir = rng.Uniform(0.0, kPi);
    }
    const double z = std::min(h.floor_z + rng.Uniform(2.5, 5.0), z_max);
    const Run run = DrawRun(rng, dir, z);
    const Eigen::Vector3d u = (run.b - run.a).normalized();
    const Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(u);
    const int n_pipes = rng.UniformInt(2, 6);
    double offset = 0.0;
    for (int i = 0; i < n_pipes; ++i) {
      const double r = rng.Uniform(0.05, 0.4);
      offset += r;
      const Eigen::Vector3d shift = side * offset;
      s->Add(Cylinder(run.a + shift, run.b + shift, r, Reflectivity(rng, 0.2, 0.9)));
      offset += r + rng.Uniform(0.1, 0.4);
    }
  }
  const int n_single = rng.UniformInt(5, 15);
  for (int k = 0; k < n_single; ++k) {
    const double z = std::min(h.floor_z + rng.Uniform(2.5, 5.0), z_max);
    const Run run = DrawRun(rng, rng.Uniform(0.0, kPi), z);
    const float refl = Reflectivity(rng, 0.2, 0.9);  // drawn last argument first
    s->Add(Cylinder(run.a, run.b, rng.Uniform(0.05, 0.4), refl));
  }
  const int n_beams = rng.UniformInt(4, 10);
  for (int k = 0; k < n_beams; ++k) {
    const double dir = h.layout.yaw + rng.UniformInt(0, 1) * 0.5 * kPi;
    const double depth = rng.Uniform(0.3, 0.6), flange = rng.Uniform(0.15, 0.3);
    const double z = std::min(h.floor_z + rng.Uniform(4.0, 6.0), z_max - 0.5 * depth);
    const Run run = DrawRun(rng, dir, z);
    const Eigen::Vector3d up(0.0, 0.0, 0.5 * depth - 0.0125);
    const float refl = Reflectivity(rng, 0.2, 0.7);
    s->Add(Beam(run.a + up, run.b + up, flange, 0.025, refl));  // top flange
    s->Add(Beam(run.a - up, run.b - up, flange, 0.025, refl));  // bottom flange
    s->Add(Beam(run.a, run.b, 0.015, depth - 0.05, refl));      // web
  }
}

}  // namespace

Scene MakeRoomScene(std::uint64_t seed, const RoomSize& size) {
  Rng rng(DeriveSeed(seed, Stream::kScene, kRoomTag));
  const Room room = DrawRoom(rng, size);
  Scene s;
  AddRoomShell(room, rng, &s);
  AddPillars(room, rng, &s);
  AddCrates(room, rng, &s);
  AddFurniture(room, rng, &s);
  s.Build();
  return s;
}

Scene MakeTreesScene(std::uint64_t seed) {
  Rng rng(DeriveSeed(seed, Stream::kScene, kTreesTag));
  Ground g;
  g.z0 = -rng.Uniform(0.5, 0.8);
  const double slope = rng.Uniform(0.0, 3.0) * kDegToRad, slope_dir = rng.Uniform(0.0, kTwoPi);
  g.normal = {std::sin(slope) * std::cos(slope_dir),
              std::sin(slope) * std::sin(slope_dir),
              std::cos(slope)};
  constexpr double kGroundHalf = 60.0;  // [m] beyond the 40 m maximum range
  Scene s;
  Primitive ground;
  ground.shape = Shape::kRect;
  ground.center = {0.0, 0.0, g.z0};
  ground.axes = AxesFromZ(g.normal);
  ground.half = {kGroundHalf, kGroundHalf, 0.0};
  ground.reflectivity = Reflectivity(rng, 0.1, 0.3);
  s.Add(ground);
  const std::vector<Footprint> fps = AddFacades(g, rng, &s);
  AddTrees(g, fps, rng, &s);
  AddClutter(g, fps, rng, &s);
  s.Build();
  return s;
}

Scene MakePipesScene(std::uint64_t seed) {
  Rng rng(DeriveSeed(seed, Stream::kScene, kPipesTag));
  const Hall hall = DrawHall(rng);
  Scene s;
  AddHallShell(hall, rng, &s);
  AddFloorStructures(hall, rng, &s);
  AddOverhead(hall, rng, &s);
  s.Build();
  return s;
}

Scene MakeFloorScene(std::uint64_t seed) {
  Rng rng(DeriveSeed(seed, Stream::kScene, kFloorTag));
  Scene s;
  const float refl = Reflectivity(rng, 0.1, 0.3);  // drawn last argument first
  s.Add(HorizontalRect({0.0, 0.0, -rng.Uniform(0.6, 0.9)}, 0.0, 60.0, 60.0, refl));
  s.Build();
  return s;
}

Scene MakeCorridorScene(std::uint64_t seed) {
  Rng rng(DeriveSeed(seed, Stream::kScene, kCorridorTag));
  const double yaw = rng.Uniform(0.0, kPi), half_width = 0.5 * rng.Uniform(1.6, 2.4);
  const double floor_z = -rng.Uniform(0.6, 0.9), ceiling_z = floor_z + rng.Uniform(2.5, 3.0);
  const double offset = rng.Uniform(-0.3, 0.3) * half_width;  // the sensor off the centre line
  const Eigen::Vector2d along(std::cos(yaw), std::sin(yaw)), across(-std::sin(yaw), std::cos(yaw));
  constexpr double kHalfLength = 40.0;
  Scene s;
  const Eigen::Vector2d c = -offset * across;
  s.Add(HorizontalRect(
      {c.x(), c.y(), floor_z}, yaw, kHalfLength, half_width, Reflectivity(rng, 0.1, 0.3)));
  s.Add(HorizontalRect(
      {c.x(), c.y(), ceiling_z}, yaw, kHalfLength, half_width, Reflectivity(rng, 0.2, 0.5)));
  for (const double side : {-1.0, 1.0}) {
    const Eigen::Vector2d w = c + side * half_width * across;
    s.Add(VerticalRect(w - kHalfLength * along,
                       w + kHalfLength * along,
                       floor_z,
                       ceiling_z,
                       Reflectivity(rng, 0.3, 0.7)));
  }
  s.Build();
  return s;
}

namespace {

Scene BuildSite(const SimulationConfig& config) {
  switch (config.scene) {
    case SceneKind::kRoom: {
      RoomSize size;
      size.length_min = config.room_length_min_m, size.length_max = config.room_length_max_m;
      size.width_min = config.room_width_min_m, size.width_max = config.room_width_max_m;
      size.height_min = config.room_height_min_m, size.height_max = config.room_height_max_m;
      size.sensor_offset_fraction = config.room_sensor_offset_fraction;
      return MakeRoomScene(config.seed, size);
    }
    case SceneKind::kTrees:
      return MakeTreesScene(config.seed);
    case SceneKind::kPipes:
      return MakePipesScene(config.seed);
    case SceneKind::kFloor:
      return MakeFloorScene(config.seed);
    case SceneKind::kCorridor:
      return MakeCorridorScene(config.seed);
    case SceneKind::kReal: {
      RealSceneOptions o;
      o.min_range_m = config.real_min_range_m;
      o.voxel_m = config.real_voxel_m;
      o.radius_factor = config.real_surfel_radius_factor;
      o.fill_floor = config.real_fill_floor;
      return MakeRealScene(config.real_scan_path, o);
    }
  }
  throw Error(ErrorCode::kInvalidConfig, "unknown scene kind");
}

}  // namespace

Scene BuildScene(const SimulationConfig& config) {
  Scene s = BuildSite(config);
  if (config.robot_body) {
    AddRobotBody(&s);
    s.Build();
  }
  return s;
}

}  // namespace limo::detail
