// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/eval/evaluate.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "eval/internal.hpp"
#include "limo/core/error.hpp"
#include "limo/core/problems.hpp"
#include "limo/core/units.hpp"
#include "limo/io/files.hpp"
#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/kernels.hpp"

namespace limo {
namespace {

// Region finding: a voxel's points are fitted, points farther than kTrimFactor x
// max_voxel_thickness_m from the plane are dropped (clutter, outliers, a neighbouring surface
// grazing the voxel) and the plane refitted, twice. The voxel is a plane candidate when
//  - at least min_voxel_points points and kMinInlierFraction of its points are inliers,
//  - the inliers' rms distance to the plane sqrt(l0) is at most max_voxel_thickness_m,
//  - the patch is a surface, not a line: sqrt(l1) >= kMinPlanarRatio x sqrt(l0) and
//    sqrt(l1) >= kMinPatchWidth x voxel_size (a uniform strip of width w has sqrt(l1) = w /
//    sqrt(12): the patch is at least about a third of a voxel wide in its narrow direction).
// Candidates that are 26-neighbours merge (union-find) when their normals are within
// merge_angle_deg and each centroid is within merge_offset_m of the other's plane. A merged
// region is refitted to all its inliers; it must be thin as a whole (rms distance to its plane
// at most max_voxel_thickness_m: a gently curved surface whose voxel planes chain is not a
// plane). It then takes the points of the neighbouring voxels outside it (its corners with other
// surfaces, its ragged border) that lie within the trimming band of its plane, so the box reaches
// the surface's real border. The box: n towards the base origin (the sensor's side), u and v
// along the minimum-area rectangle around the points on the plane (u the longer side),
// stopping box_half_thickness_m short of the points on every side (a surface meeting the
// region's border at 45 deg or steeper stays out of the box), at least kMinRegionWidth voxels
// wide along v (a single column of voxels, which can cut a thin strip out of a curved surface
// such as a pipe, never is), with at least min_region_points points and min_region_area_m2.
constexpr double kTrimFactor = 3.0;
constexpr int kTrimIterations = 2;
constexpr double kMinInlierFraction = 0.8;
constexpr double kMinPlanarRatio = 4.0;
constexpr double kMinPatchWidth = 0.1;
constexpr double kMinRegionWidth = 1.5;
// Regions with fewer points than this are not evaluated (zero points reported).
constexpr std::size_t kMinEvaluatedPoints = 10;

bool Finite(double v) { return std::isfinite(v); }

/// Mean and population covariance of a set of points (two passes, for precision).
struct Moments {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  std::size_t n = 0;
};

template <class Get>
Moments ComputeMoments(std::size_t n, const Get& get) {
  Moments m;
  m.n = n;
  if (n == 0) return m;
  for (std::size_t i = 0; i < n; ++i) m.mean += get(i);
  m.mean /= static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = get(i) - m.mean;
    m.cov.noalias() += d * d.transpose();
  }
  m.cov /= static_cast<double>(n);
  return m;
}

/// Eigen decomposition, eigenvalues ascending (clamped at 0), eigenvectors as columns.
struct Spectrum3 {
  Eigen::Vector3d values = Eigen::Vector3d::Zero();
  Eigen::Matrix3d vectors = Eigen::Matrix3d::Identity();
};

Spectrum3 Decompose(const Eigen::Matrix3d& cov) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Spectrum3 s;
  if (es.info() != Eigen::Success) return s;
  s.values = es.eigenvalues().cwiseMax(0.0);
  s.vectors = es.eigenvectors();
  return s;
}

/// Flips v so that its largest-magnitude component (lowest index on ties) is positive.
Eigen::Vector3d CanonicalSign(const Eigen::Vector3d& v) {
  int k = 0;
  for (int i = 1; i < 3; ++i) {
    if (std::abs(v[i]) > std::abs(v[k])) k = i;
  }
  return v[k] < 0.0 ? Eigen::Vector3d(-v) : v;
}

struct UnionFind {
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t Find(std::size_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void Unite(std::size_t a, std::size_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    parent[a] = b;  // the smaller index is the root: independent of the order of unions
  }
  std::vector<std::size_t> parent;
};

/// A voxel's plane fit (valid = plane candidate).
struct VoxelPlane {
  bool valid = false;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  std::vector<std::uint32_t> inliers;
};

VoxelPlane FitVoxel(const VoxelGrid& grid,
                    std::size_t v,
                    const std::vector<Eigen::Vector3d>& p,
                    const EvaluationConfig& config) {
  VoxelPlane out;
  const std::size_t count = grid.count(v);
  if (count < static_cast<std::size_t>(config.min_voxel_points)) return out;
  std::vector<std::uint32_t> members(grid.begin(v), grid.end(v));
  const double band = kTrimFactor * config.max_voxel_thickness_m;
  Moments m;
  Spectrum3 s;
  for (int it = 0;; ++it) {
    m = ComputeMoments(members.size(), [&](std::size_t i) { return p[members[i]]; });
    s = Decompose(m.cov);
    if (it == kTrimIterations) break;
    const Eigen::Vector3d n = s.vectors.col(0);
    std::vector<std::uint32_t> kept;
    kept.reserve(members.size());
    for (std::uint32_t i : members) {
      if (std::abs(n.dot(p[i] - m.mean)) <= band) kept.push_back(i);
    }
    if (kept.size() == members.size()) break;
    members.swap(kept);
    if (members.size() < 3) return out;
  }
  const std::size_t inliers = members.size();
  if (inliers < static_cast<std::size_t>(config.min_voxel_points)) return out;
  if (static_cast<double>(inliers) < kMinInlierFraction * static_cast<double>(count)) return out;
  const double thickness = std::sqrt(s.values[0]);
  const double width = std::sqrt(s.values[1]);
  if (thickness > config.max_voxel_thickness_m) return out;
  if (width < kMinPlanarRatio * thickness) return out;
  if (width < kMinPatchWidth * config.voxel_size_m) return out;
  out.valid = true;
  out.centroid = m.mean;
  out.normal = s.vectors.col(0);
  out.inliers = std::move(members);
  return out;
}

/// Convex hull (Andrew's monotone chain), counter-clockwise, without collinear points.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  const auto cross =
      [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
        return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
      };
  std::vector<Eigen::Vector2d> h(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0.0) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0.0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

/// One merged region before sorting and naming.
struct Candidate {
  PlaneRegion region;
  std::size_t points = 0;
  std::size_t first_voxel = 0;  // tie-break, deterministic (voxel order = first appearance)
};

/// The region of one group of merged voxels: the plane of their inliers `idx`, grown by the
/// points of `fringe` (the points of the other voxels next to the group: the corners with other
/// surfaces, the ragged borders) within the trimming band of that plane.
std::optional<Candidate> MakeRegion(const std::vector<Eigen::Vector3d>& p,
                                    std::vector<std::uint32_t> idx,
                                    const std::vector<std::uint32_t>& fringe,
                                    const EvaluationConfig& config) {
  if (idx.size() < 3) return std::nullopt;
  const Moments m = ComputeMoments(idx.size(), [&](std::size_t i) { return p[idx[i]]; });
  const Spectrum3 s = Decompose(m.cov);
  if (std::sqrt(s.values[0]) > config.max_voxel_thickness_m) return std::nullopt;
  const double band = kTrimFactor * config.max_voxel_thickness_m;
  for (std::uint32_t i : fringe) {
    if (std::abs(s.vectors.col(0).dot(p[i] - m.mean)) <= band) idx.push_back(i);
  }
  if (idx.size() < config.min_region_points) return std::nullopt;
  // Normal towards the base origin (the sensor's side of the surface); u with its largest
  // component positive; v = n x u makes (u, v, n) right-handed.
  Eigen::Vector3d n = s.vectors.col(0).normalized();
  const double side = n.dot(m.mean);
  if (std::abs(side) > 1e-9) {
    if (side > 0.0) n = -n;
  } else {
    n = CanonicalSign(n);
  }
  // In-plane axes: the minimum-area rectangle around the points projected on the plane (edge
  // of their convex hull), u along its longer side; principal axes would turn the box off an
  // irregularly covered rectangular face and poke its corners through the neighbouring walls.
  const Eigen::Vector3d e1 = (s.vectors.col(2) - s.vectors.col(2).dot(n) * n).normalized();
  const Eigen::Vector3d e2 = n.cross(e1);  // (a, b) -> a e1 + b e2; n x (a, b) = (-b, a)
  std::vector<Eigen::Vector2d> flat(idx.size());
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const Eigen::Vector3d d = p[idx[i]] - m.mean;
    flat[i] = Eigen::Vector2d(d.dot(e1), d.dot(e2));
  }
  const std::vector<Eigen::Vector2d> hull = ConvexHull(std::move(flat));
  const auto extent =
      [&](const Eigen::Vector2d& a, double* lo_a, double* hi_a, double* lo_b, double* hi_b) {
        const Eigen::Vector2d b(-a.y(), a.x());
        *lo_a = *lo_b = std::numeric_limits<double>::infinity();
        *hi_a = *hi_b = -std::numeric_limits<double>::infinity();
        for (const auto& q : hull) {
          *lo_a = std::min(*lo_a, q.dot(a));
          *hi_a = std::max(*hi_a, q.dot(a));
          *lo_b = std::min(*lo_b, q.dot(b));
          *hi_b = std::max(*hi_b, q.dot(b));
        }
      };
  Eigen::Vector2d u2 = Eigen::Vector2d::UnitX();
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d edge = hull[(i + 1) % hull.size()] - hull[i];
    if (!(edge.norm() > 0.0)) continue;
    const Eigen::Vector2d a = edge.normalized();
    double la = 0.0, ha = 0.0, lb = 0.0, hb = 0.0;
    extent(a, &la, &ha, &lb, &hb);
    const double area = (ha - la) * (hb - lb);
    if (area < best * (1.0 - 1e-12)) {
      best = area;
      u2 = (ha - la) >= (hb - lb) ? a : Eigen::Vector2d(-a.y(), a.x());
    }
  }
  Eigen::Vector3d u = u2.x() * e1 + u2.y() * e2;
  if (CanonicalSign(u) != u) {
    u = -u;
    u2 = -u2;
  }
  const Eigen::Vector3d v = n.cross(u);
  double lo_u = 0.0, hi_u = 0.0, lo_v = 0.0, hi_v = 0.0;
  extent(u2, &lo_u, &hi_u, &lo_v, &hi_v);
  // The box stops box_half_thickness_m short of the points' extent: a surface meeting the
  // region at its border (a wall on the floor) at 45 deg or steeper stays out of the box.
  const double margin = config.box_half_thickness_m;
  const double hu = 0.5 * (hi_u - lo_u) - margin, hv = 0.5 * (hi_v - lo_v) - margin;
  if (hu <= 0.0 || hv <= 0.0) return std::nullopt;
  if (4.0 * hu * hv < config.min_region_area_m2) return std::nullopt;
  if (2.0 * std::min(hu, hv) < kMinRegionWidth * config.voxel_size_m) return std::nullopt;
  Candidate c;
  c.points = idx.size();
  c.region.center = m.mean + 0.5 * (lo_u + hi_u) * u + 0.5 * (lo_v + hi_v) * v;
  c.region.axes.col(0) = u;
  c.region.axes.col(1) = v;
  c.region.axes.col(2) = n;
  c.region.half_size = Eigen::Vector3d(hu, hv, config.box_half_thickness_m);
  return c;
}

// ---------------------------------------------------------------------------------------------
// YAML
// ---------------------------------------------------------------------------------------------

std::string Where(std::size_t i, const std::string& name) {
  std::string s = "regions[" + std::to_string(i) + "]";
  if (!name.empty()) s += " ('" + name + "')";
  return s;
}

int Line(const YAML::Node& node) { return node.Mark().line + 1; }

double ReadNumber(const YAML::Node& node, const std::string& what) {
  double v = 0.0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, v)) {
    throw Error(ErrorCode::kParse,
                what + " must be a number (line " + std::to_string(Line(node)) + ")");
  }
  if (!Finite(v)) {
    throw Error(ErrorCode::kParse,
                what + " must be finite (line " + std::to_string(Line(node)) + ")");
  }
  return v;
}

Eigen::Vector3d ReadVector(const YAML::Node& node, const std::string& what) {
  if (!node.IsSequence() || node.size() != 3) {
    throw Error(ErrorCode::kParse,
                what + " must be a list of 3 numbers (line " + std::to_string(Line(node)) + ")");
  }
  Eigen::Vector3d v;
  for (std::size_t k = 0; k < 3; ++k) {
    v[static_cast<Eigen::Index>(k)] = ReadNumber(node[k], what + "[" + std::to_string(k) + "]");
  }
  return v;
}

PlaneRegion ParseRegion(const YAML::Node& node, std::size_t i) {
  if (!node.IsMap()) {
    throw Error(ErrorCode::kParse,
                Where(i, "") + " must be a map (line " + std::to_string(Line(node)) + ")");
  }
  PlaneRegion r;
  const YAML::Node name = node["name"];
  if (name) {
    if (!name.IsScalar()) {
      throw Error(
          ErrorCode::kParse,
          Where(i, "") + ".name must be a string (line " + std::to_string(Line(name)) + ")");
    }
    r.name = name.Scalar();
    if (r.name.empty()) throw Error(ErrorCode::kInvalidInput, Where(i, "") + ": empty name");
  } else {
    r.name = "r" + std::to_string(i + 1);
  }
  const std::string at = Where(i, r.name);
  static const std::set<std::string> kKeys = {"name", "center", "axes", "half_size", "min", "max"};
  for (const auto& kv : node) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
    if (!kKeys.count(key)) {
      throw Error(ErrorCode::kParse,
                  at + ": unknown key '" + key + "' (line " + std::to_string(Line(kv.first)) +
                      "; expected name, center, axes, half_size or name, min, max)");
    }
  }
  const bool oriented = node["center"] || node["axes"] || node["half_size"];
  const bool aligned = node["min"] || node["max"];
  if (oriented == aligned) {
    throw Error(ErrorCode::kParse,
                at + ": give either center, axes and half_size, or min and max (line " +
                    std::to_string(Line(node)) + ")");
  }
  if (aligned) {
    if (!node["min"] || !node["max"]) {
      throw Error(ErrorCode::kParse, at + ": needs both min and max");
    }
    const Eigen::Vector3d lo = ReadVector(node["min"], at + ".min");
    const Eigen::Vector3d hi = ReadVector(node["max"], at + ".max");
    for (int k = 0; k < 3; ++k) {
      if (!(hi[k] > lo[k])) {
        throw Error(
            ErrorCode::kInvalidInput,
            at + ": max[" + std::to_string(k) + "] must exceed min[" + std::to_string(k) + "]");
      }
    }
    const Eigen::Vector3d half = 0.5 * (hi - lo);
    int k = 0;  // the thinnest axis is the normal
    for (int j = 1; j < 3; ++j) {
      if (half[j] < half[k]) k = j;
    }
    const int a = (k + 1) % 3, b = (k + 2) % 3;  // cyclic: (u, v, n) right-handed
    r.center = 0.5 * (lo + hi);
    r.axes = Eigen::Matrix3d::Zero();
    r.axes(a, 0) = 1.0;
    r.axes(b, 1) = 1.0;
    r.axes(k, 2) = 1.0;
    r.half_size = Eigen::Vector3d(half[a], half[b], half[k]);
    return r;
  }
  for (const char* key : {"center", "axes", "half_size"}) {
    if (!node[key]) throw Error(ErrorCode::kParse, at + ": missing '" + key + "'");
  }
  r.center = ReadVector(node["center"], at + ".center");
  const YAML::Node axes = node["axes"];
  if (!axes.IsSequence() || axes.size() != 3) {
    throw Error(ErrorCode::kParse,
                at + ".axes must be a list of 3 vectors [u, v, n] (line " +
                    std::to_string(Line(axes)) + ")");
  }
  for (std::size_t k = 0; k < 3; ++k) {
    r.axes.col(static_cast<Eigen::Index>(k)) =
        ReadVector(axes[k], at + ".axes[" + std::to_string(k) + "]");
  }
  r.half_size = ReadVector(node["half_size"], at + ".half_size");
  const double ortho =
      (r.axes.transpose() * r.axes - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(ortho <= 1e-3)) {
    throw Error(ErrorCode::kInvalidInput,
                at + ": axes must be orthonormal (|A^T A - I| = " + std::to_string(ortho) + ")");
  }
  if (ortho > 1e-12) {
    // Re-orthonormalise (hand-written values have few digits), keeping the handedness; axes
    // written by WriteRegions are kept bit for bit.
    const double hand = r.axes.determinant() < 0.0 ? -1.0 : 1.0;
    const Eigen::Vector3d u = r.axes.col(0).normalized();
    Eigen::Vector3d n = r.axes.col(2);
    n = (n - n.dot(u) * u).normalized();
    r.axes.col(0) = u;
    r.axes.col(1) = hand * n.cross(u);
    r.axes.col(2) = n;
  }
  for (int k = 0; k < 3; ++k) {
    if (!(r.half_size[k] > 0.0)) {
      throw Error(ErrorCode::kInvalidInput,
                  at + ": half_size[" + std::to_string(k) + "] must be > 0");
    }
  }
  return r;
}

/// Shortest round-trip digits, always with a '.' or exponent so YAML 1.1 readers see a float.
std::string Real(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  std::string s(buf, res.ptr);
  if (s.find('.') != std::string::npos) return s;
  const std::size_t e = s.find('e');
  return e == std::string::npos ? s + ".0" : s.insert(e, ".0");
}

std::string List(const Eigen::Vector3d& v) {
  return "[" + Real(v.x()) + ", " + Real(v.y()) + ", " + Real(v.z()) + "]";
}

std::string Quoted(const std::string& s) {
  YAML::Emitter e;
  e << YAML::DoubleQuoted << s;
  return e.c_str();
}

void CheckRegions(const std::vector<PlaneRegion>& regions) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const PlaneRegion& r = regions[i];
    const std::string at = Where(i, r.name);
    if (r.name.empty()) throw Error(ErrorCode::kInvalidInput, at + ": empty name");
    if (!names.insert(r.name).second) {
      throw Error(ErrorCode::kInvalidInput, at + ": duplicate name '" + r.name + "'");
    }
    if (!r.center.allFinite() || !r.axes.allFinite() || !r.half_size.allFinite()) {
      throw Error(ErrorCode::kInvalidInput, at + ": non-finite value");
    }
    if (!((r.axes.transpose() * r.axes - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <=
          1e-3)) {
      throw Error(ErrorCode::kInvalidInput, at + ": axes must be orthonormal");
    }
    if (!(r.half_size.minCoeff() > 0.0)) {
      throw Error(ErrorCode::kInvalidInput, at + ": half_size must be > 0");
    }
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------

bool PlaneRegion::Contains(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = axes.transpose() * (p - center);
  return std::abs(d.x()) <= half_size.x() && std::abs(d.y()) <= half_size.y() &&
         std::abs(d.z()) <= half_size.z();
}

void Validate(const EvaluationConfig& c) {
  Problems p("evaluation configuration");
  p.Check(Finite(c.voxel_size_m) && c.voxel_size_m > 0.0, "evaluation.voxel_size_m must be > 0");
  p.Check(c.min_voxel_points >= 3, "evaluation.min_voxel_points must be >= 3");
  p.Check(Finite(c.max_voxel_thickness_m) && c.max_voxel_thickness_m > 0.0,
          "evaluation.max_voxel_thickness_m must be > 0");
  p.Check(Finite(c.merge_angle_deg) && c.merge_angle_deg > 0.0 && c.merge_angle_deg <= 90.0,
          "evaluation.merge_angle_deg must be in (0, 90]");
  p.Check(Finite(c.merge_offset_m) && c.merge_offset_m >= 0.0,
          "evaluation.merge_offset_m must be >= 0");
  p.Check(c.min_region_points >= 3, "evaluation.min_region_points must be >= 3");
  p.Check(Finite(c.min_region_area_m2) && c.min_region_area_m2 >= 0.0,
          "evaluation.min_region_area_m2 must be >= 0");
  p.Check(c.max_regions >= 1, "evaluation.max_regions must be >= 1");
  p.Check(Finite(c.box_half_thickness_m) && c.box_half_thickness_m > 0.0,
          "evaluation.box_half_thickness_m must be > 0");
  p.Check(c.max_region_points >= kMinEvaluatedPoints,
          "evaluation.max_region_points must be >= " + std::to_string(kMinEvaluatedPoints));
  p.Check(Finite(c.max_encoder_gap_s) && c.max_encoder_gap_s > 0.0,
          "evaluation.max_encoder_gap_s must be > 0");
  p.ThrowIfAny();
}

std::vector<PlaneRegion> FindPlaneRegions(const std::vector<Eigen::Vector3d>& p_base,
                                          const EvaluationConfig& config) {
  Validate(config);
  if (p_base.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw Error(ErrorCode::kInvalidInput, "FindPlaneRegions: more than 2^32 - 1 points");
  }
  // The voxel grid packs 21 bits per axis: keep coordinates well inside.
  const double limit = 1.0e6 * config.voxel_size_m;
  for (std::size_t i = 0; i < p_base.size(); ++i) {
    if (!p_base[i].allFinite()) {
      throw Error(ErrorCode::kInvalidInput,
                  "FindPlaneRegions: point " + std::to_string(i) + " is not finite");
    }
    if (p_base[i].cwiseAbs().maxCoeff() >= limit) {
      throw Error(
          ErrorCode::kInvalidInput,
          "FindPlaneRegions: point " + std::to_string(i) + " is outside the voxel grid's range");
    }
  }
  if (p_base.empty()) return {};
  const VoxelGrid grid(p_base, {}, config.voxel_size_m);
  const std::size_t nv = grid.num_voxels();
  std::vector<VoxelPlane> planes(nv);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 64), [&](const auto& r) {
    for (std::size_t v = r.begin(); v != r.end(); ++v)
      planes[v] = FitVoxel(grid, v, p_base, config);
  });

  // Merge 26-neighbouring candidates with similar planes.
  const double cos_merge = std::cos(config.merge_angle_deg * kDegToRad);
  UnionFind uf(nv);
  for (std::size_t a = 0; a < nv; ++a) {
    if (!planes[a].valid) continue;
    const Eigen::Vector3i& ca = grid.coord(a);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const std::int64_t found = grid.Find(ca + Eigen::Vector3i(dx, dy, dz));
          if (found < 0) continue;
          const auto b = static_cast<std::size_t>(found);
          if (b <= a || !planes[b].valid) continue;
          const VoxelPlane& pa = planes[a];
          const VoxelPlane& pb = planes[b];
          if (std::abs(pa.normal.dot(pb.normal)) < cos_merge) continue;
          const Eigen::Vector3d d = pb.centroid - pa.centroid;
          if (std::abs(pa.normal.dot(d)) > config.merge_offset_m) continue;
          if (std::abs(pb.normal.dot(d)) > config.merge_offset_m) continue;
          uf.Unite(a, b);
        }
      }
    }
  }
  // Group the voxels by root (roots and members in voxel order: deterministic).
  std::vector<std::int64_t> group_of(nv, -1);
  std::vector<std::vector<std::size_t>> groups;  // voxels
  std::vector<std::size_t> group_root;
  std::vector<std::int64_t> voxel_group(nv, -1);
  for (std::size_t v = 0; v < nv; ++v) {
    if (!planes[v].valid) continue;
    const std::size_t root = uf.Find(v);
    if (group_of[root] < 0) {
      group_of[root] = static_cast<std::int64_t>(groups.size());
      groups.emplace_back();
      group_root.push_back(root);
    }
    groups[static_cast<std::size_t>(group_of[root])].push_back(v);
    voxel_group[v] = group_of[root];
  }
  std::vector<std::optional<Candidate>> made(groups.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, groups.size(), 1), [&](const auto& r) {
    for (std::size_t g = r.begin(); g != r.end(); ++g) {
      std::vector<std::uint32_t> inliers;
      std::vector<std::size_t> next;  // 26-neighbours of the group's voxels, not in the group
      for (std::size_t v : groups[g]) {
        inliers.insert(inliers.end(), planes[v].inliers.begin(), planes[v].inliers.end());
        const Eigen::Vector3i& c = grid.coord(v);
        for (int dx = -1; dx <= 1; ++dx) {
          for (int dy = -1; dy <= 1; ++dy) {
            for (int dz = -1; dz <= 1; ++dz) {
              const std::int64_t w = grid.Find(c + Eigen::Vector3i(dx, dy, dz));
              if (w >= 0 &&
                  voxel_group[static_cast<std::size_t>(w)] != static_cast<std::int64_t>(g)) {
                next.push_back(static_cast<std::size_t>(w));
              }
            }
          }
        }
      }
      if (inliers.size() < 3) continue;
      std::sort(next.begin(), next.end());
      next.erase(std::unique(next.begin(), next.end()), next.end());
      std::vector<std::uint32_t> fringe;
      for (std::size_t w : next) fringe.insert(fringe.end(), grid.begin(w), grid.end(w));
      made[g] = MakeRegion(p_base, std::move(inliers), fringe, config);
      if (made[g]) made[g]->first_voxel = group_root[g];
    }
  });
  std::vector<Candidate> kept;
  for (auto& m : made) {
    if (m) kept.push_back(std::move(*m));
  }
  std::sort(kept.begin(), kept.end(), [](const Candidate& a, const Candidate& b) {
    if (a.points != b.points) return a.points > b.points;
    return a.first_voxel < b.first_voxel;
  });
  if (kept.size() > static_cast<std::size_t>(config.max_regions)) {
    kept.resize(static_cast<std::size_t>(config.max_regions));
  }
  std::vector<PlaneRegion> out;
  out.reserve(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    out.push_back(std::move(kept[i].region));
    out.back().name = "r" + std::to_string(i + 1);
  }
  return out;
}

namespace detail {

std::vector<PlaneRegion> ParseRegions(const std::string& text, const std::string& path) {
  try {
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw Error(ErrorCode::kParse,
                  "malformed YAML (line " + std::to_string(e.mark.line + 1) + "): " + e.msg);
    }
    if (!root.IsMap() || !root["regions"]) {
      throw Error(ErrorCode::kParse, "expected a map with the key 'regions'");
    }
    const YAML::Node list = root["regions"];
    if (!list.IsSequence()) {
      throw Error(ErrorCode::kParse,
                  "'regions' must be a list (line " + std::to_string(Line(list)) + ")");
    }
    std::vector<PlaneRegion> regions;
    regions.reserve(list.size());
    for (std::size_t i = 0; i < list.size(); ++i) regions.push_back(ParseRegion(list[i], i));
    CheckRegions(regions);
    return regions;
  } catch (const Error& e) {
    throw Error(e.code(), path + ": " + e.what());
  } catch (const YAML::Exception& e) {
    throw Error(ErrorCode::kParse, path + ": " + e.what());
  }
}

}  // namespace detail

std::vector<PlaneRegion> ReadRegions(const std::string& path) {
  return detail::ParseRegions(ReadWholeFile(path), path);
}

void WriteRegions(const std::string& path, const std::vector<PlaneRegion>& regions) {
  try {
    CheckRegions(regions);
  } catch (const Error& e) {
    throw Error(e.code(), path + ": " + e.what());
  }
  std::string text =
      "# limo-calib plane regions: oriented boxes in the base frame B [m]; axes are the unit\n"
      "# vectors u, v (in-plane) and n (normal), half_size the half extents along them.\n";
  text += regions.empty() ? "regions: []\n" : "regions:\n";
  for (const PlaneRegion& r : regions) {
    text += "  - name: " + Quoted(r.name) + "\n";
    text += "    center: " + List(r.center) + "\n";
    text += "    axes: [" + List(r.axes.col(0)) + ", " + List(r.axes.col(1)) + ", " +
            List(r.axes.col(2)) + "]\n";
    text += "    half_size: " + List(r.half_size) + "\n";
  }
  WriteFileAtomic(path, text);
}

RegionSelection SelectRegionPoints(const Scan& scan,
                                   const MotorTrajectory& motor,
                                   const Rig& reference,
                                   const std::vector<PlaneRegion>& regions,
                                   const EvaluationConfig& config) {
  Validate(config);
  if (scan.times.size() != scan.points.size()) {
    throw Error(ErrorCode::kInvalidInput,
                "SelectRegionPoints: scan has " + std::to_string(scan.points.size()) +
                    " points but " + std::to_string(scan.times.size()) + " times");
  }
  if (scan.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw Error(ErrorCode::kInvalidInput, "SelectRegionPoints: more than 2^32 - 1 points");
  }
  std::vector<std::uint32_t> kept;
  const Scan base = AssembleScan(scan, motor, reference, config.max_encoder_gap_s, nullptr, &kept);
  RegionSelection sel;
  sel.regions = regions;
  sel.members.resize(regions.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, regions.size(), 1), [&](const auto& r) {
    for (std::size_t g = r.begin(); g != r.end(); ++g) {
      std::vector<std::uint32_t>& m = sel.members[g];
      for (std::size_t j = 0; j < base.points.size(); ++j) {
        if (regions[g].Contains(base.points[j])) m.push_back(kept[j]);
      }
      if (m.size() < kMinEvaluatedPoints) {
        m.clear();
        continue;
      }
      if (m.size() > config.max_region_points) {
        // Seeded partial Fisher-Yates, one stream per region; kept in increasing index order.
        std::mt19937_64 rng(config.seed * 0x9E3779B97F4A7C15ull + g + 1);
        for (std::size_t i = 0; i < config.max_region_points; ++i) {
          const std::size_t range = m.size() - i;
          std::swap(m[i], m[i + static_cast<std::size_t>(rng() % range)]);
        }
        m.resize(config.max_region_points);
        std::sort(m.begin(), m.end());
      }
    }
  });
  return sel;
}

std::vector<RigEvaluation> EvaluateRigs(const Scan& scan,
                                        const MotorTrajectory& motor,
                                        const RegionSelection& selection,
                                        const std::vector<std::pair<std::string, Rig>>& rigs,
                                        const Rig* truth,
                                        const EvaluationConfig& config) {
  Validate(config);
  if (scan.times.size() != scan.points.size()) {
    throw Error(ErrorCode::kInvalidInput,
                "EvaluateRigs: scan has " + std::to_string(scan.points.size()) + " points but " +
                    std::to_string(scan.times.size()) + " times");
  }
  const std::size_t nr = selection.regions.size();
  if (selection.members.size() != nr) {
    throw Error(ErrorCode::kInvalidInput,
                "EvaluateRigs: the selection has " + std::to_string(nr) + " regions but " +
                    std::to_string(selection.members.size()) + " member lists");
  }
  std::size_t total = 0;
  for (std::size_t g = 0; g < nr; ++g) {
    for (std::uint32_t i : selection.members[g]) {
      if (i >= scan.size()) {
        throw Error(ErrorCode::kInvalidInput,
                    "EvaluateRigs: region '" + selection.regions[g].name + "' has point index " +
                        std::to_string(i) + " beyond the scan's " + std::to_string(scan.size()) +
                        " points");
      }
    }
    total += selection.members[g].size();
  }
  if (total == 0) {
    throw Error(ErrorCode::kInvalidInput, "EvaluateRigs: no region has points to evaluate");
  }

  struct Cell {
    RegionError error;
    std::vector<float> distances;
  };
  const std::size_t nrig = rigs.size();
  std::vector<Cell> cells(nrig * nr);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells.size(), 1), [&](const auto& range) {
    for (std::size_t c = range.begin(); c != range.end(); ++c) {
      const Rig& rig = rigs[c / nr].second;
      const std::size_t g = c % nr;
      const PlaneRegion& region = selection.regions[g];
      Cell& cell = cells[c];
      cell.error.name = region.name;
      cell.error.normal = region.axes.col(2);
      const Eigen::Isometry3d T = rig.extrinsic.Transform();
      std::vector<Eigen::Vector3d> pts;
      pts.reserve(selection.members[g].size());
      std::size_t hint = 0;
      for (std::uint32_t i : selection.members[g]) {
        double theta = 0.0, omega = 0.0;
        if (!motor.Interpolate(scan.times[i] + rig.motor.time_offset_s,
                               config.max_encoder_gap_s,
                               &theta,
                               &omega,
                               &hint)) {
          continue;
        }
        pts.push_back(RotZ(theta) * (T * scan.points[i]));  // eq. 1
      }
      if (pts.size() < kMinEvaluatedPoints) continue;
      const Moments m = ComputeMoments(pts.size(), [&](std::size_t i) { return pts[i]; });
      const Spectrum3 s = Decompose(m.cov);
      Eigen::Vector3d n = s.vectors.col(0).normalized();
      if (n.dot(region.axes.col(2)) < 0.0) n = -n;
      cell.error.points = pts.size();
      cell.error.mse_m2 = s.values[0];
      cell.error.rms_m = std::sqrt(s.values[0]);
      cell.error.normal = n;
      cell.distances.resize(pts.size());
      for (std::size_t i = 0; i < pts.size(); ++i) {
        cell.distances[i] = static_cast<float>(n.dot(pts[i] - m.mean));
      }
    }
  });

  std::vector<RigEvaluation> out(nrig);
  for (std::size_t k = 0; k < nrig; ++k) {
    RigEvaluation& e = out[k];
    e.label = rigs[k].first;
    e.rig = rigs[k].second;
    double weighted = 0.0, sum = 0.0;
    std::size_t points = 0, used = 0;
    for (std::size_t g = 0; g < nr; ++g) {
      Cell& cell = cells[k * nr + g];
      const RegionError& r = cell.error;
      if (r.points > 0) {
        weighted += r.mse_m2 * static_cast<double>(r.points);
        points += r.points;
        sum += r.mse_m2;
        ++used;
      }
      e.distances.insert(e.distances.end(), cell.distances.begin(), cell.distances.end());
      e.regions.push_back(std::move(cell.error));
    }
    if (used == 0) {
      throw Error(ErrorCode::kInvalidInput,
                  "EvaluateRigs: rig '" + e.label +
                      "' has no region point with a motor angle (time offset outside the "
                      "encoder span?)");
    }
    e.mean_mse_m2 = weighted / static_cast<double>(points);
    e.mean_region_mse_m2 = sum / static_cast<double>(used);
    if (truth) e.truth_error = CompareWithTruth(e.rig, *truth);
  }
  return out;
}

TruthError CompareWithTruth(const Rig& rig, const Rig& truth) {
  const Extrinsic& r = rig.extrinsic;
  const Extrinsic& t = truth.extrinsic;
  const Eigen::Matrix3d G = RotZ(r.yaw_rad - t.yaw_rad);
  Extrinsic g = Extrinsic::FromRotation(G * t.Rotation(), G * t.translation);
  g.translation.z() = r.translation.z();
  TruthError e;
  e.roll_deg = WrapPi(r.roll_rad - g.roll_rad) * kRadToDeg;
  e.pitch_deg = WrapPi(r.pitch_rad - g.pitch_rad) * kRadToDeg;
  e.x_mm = (r.translation.x() - g.translation.x()) * 1e3;
  e.y_mm = (r.translation.y() - g.translation.y()) * 1e3;
  e.time_offset_ms = (rig.motor.time_offset_s - truth.motor.time_offset_s) * 1e3;
  return e;
}

}  // namespace limo
