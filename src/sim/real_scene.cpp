// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// A ray-castable surfel scene fitted to a real scan: voxel-downsample the scan, fit a local plane
// (PCA) per voxel from the points of the voxel and its neighbours, and turn each into a disc.

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <unordered_map>

#include "limo/core/error.hpp"
#include "limo/io/point_cloud.hpp"
#include "sim/internal.hpp"

namespace limo::detail {
namespace {

constexpr std::size_t kMinScanPoints = 100;   ///< fewer usable points: not a scene
constexpr std::size_t kMinPlanePoints = 5;    ///< points needed for a PCA plane
constexpr double kMaxCoordinateM = 1.0e5;     ///< [m] points farther out are dropped
constexpr double kPlanarRatio = 0.3;          ///< sigma_min / sigma_mid below this: planar
constexpr double kLinearRatio = 0.2;          ///< sigma_mid / sigma_max below this: linear
constexpr double kClutterRadiusScale = 0.5;   ///< non-planar voxels become smaller discs
constexpr double kFloorNormalZ = 0.97;        ///< |n_z| of a horizontal surfel, at least
constexpr double kFloorMinDepthM = 0.2;       ///< [m] floor surfels lie this far below the origin
constexpr double kFloorBinM = 0.1;            ///< [m] height histogram bin of the floor search
constexpr std::size_t kMinFloorSurfels = 30;  ///< fewer horizontal surfels: no floor fill
constexpr double kMaxFloorRadiusM = 60.0;     ///< [m] floor fill disc radius, at most
constexpr double kFloorReachQuantile = 0.9;   ///< floor disc radius: this quantile of floor surfels
constexpr int kKeyBits = 21;
constexpr std::int64_t kKeyOffset = std::int64_t{1} << (kKeyBits - 1);
constexpr std::int64_t kKeyMask = (std::int64_t{1} << kKeyBits) - 1;

/// @brief Packs a voxel coordinate into one 64-bit key.
std::int64_t PackKey(const Eigen::Vector3i& c) {
  return ((c.x() + kKeyOffset) & kKeyMask) | (((c.y() + kKeyOffset) & kKeyMask) << kKeyBits) |
         (((c.z() + kKeyOffset) & kKeyMask) << (2 * kKeyBits));
}

/// @brief Points grouped by voxel: sorted point order, and each voxel's [begin, end) run.
class VoxelIndex {
 public:
  VoxelIndex(const std::vector<Eigen::Vector3d>& pts, double voxel) : pts_(pts), voxel_(voxel) {
    std::vector<std::int64_t> keys(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) keys[i] = PackKey(Cell(pts[i]));
    order_.resize(pts.size());
    std::iota(order_.begin(), order_.end(), std::size_t{0});
    std::stable_sort(order_.begin(), order_.end(), [&](std::size_t a, std::size_t b) {
      return keys[a] < keys[b];
    });
    for (std::size_t i = 0; i < order_.size();) {
      std::size_t j = i;
      while (j < order_.size() && keys[order_[j]] == keys[order_[i]]) ++j;
      cells_.push_back(Cell(pts[order_[i]]));
      runs_.emplace_back(i, j);
      lookup_.emplace(keys[order_[i]], runs_.size() - 1);
      i = j;
    }
  }
  std::size_t size() const { return runs_.size(); }
  Eigen::Vector3i Cell(const Eigen::Vector3d& p) const {
    return (p / voxel_).array().floor().cast<int>();
  }
  /// @brief Appends the points of voxel v (or its neighbours within `reach` cells) to out.
  void Gather(std::size_t v, int reach, std::vector<Eigen::Vector3d>* out) const {
    out->clear();
    for (int dz = -reach; dz <= reach; ++dz)
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx) {
          const auto it = lookup_.find(PackKey(cells_[v] + Eigen::Vector3i(dx, dy, dz)));
          if (it == lookup_.end()) continue;
          const auto [b, e] = runs_[it->second];
          for (std::size_t k = b; k < e; ++k) out->push_back(pts_[order_[k]]);
        }
  }

 private:
  const std::vector<Eigen::Vector3d>& pts_;
  double voxel_;
  std::vector<std::size_t> order_;
  std::vector<Eigen::Vector3i> cells_;
  std::vector<std::pair<std::size_t, std::size_t>> runs_;
  std::unordered_map<std::int64_t, std::size_t> lookup_;
};

/// @brief Mean and PCA of a point set (eigenvalues ascending).
struct Pca {
  Eigen::Vector3d mean;
  Eigen::Vector3d eigenvalues;
  Eigen::Matrix3d eigenvectors;
};

Pca ComputePca(const std::vector<Eigen::Vector3d>& pts) {
  Pca pca;
  pca.mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) pca.mean += p;
  pca.mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - pca.mean) * (p - pca.mean).transpose();
  cov /= static_cast<double>(pts.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  pca.eigenvalues = es.eigenvalues().cwiseMax(0.0);
  pca.eigenvectors = es.eigenvectors();
  return pca;
}

bool IsLinear(const Pca& pca) {
  return pca.eigenvalues[1] < kLinearRatio * kLinearRatio * pca.eigenvalues[2];
}

/// @brief A surfel for voxel v: a disc on the local plane, or a smaller sensor-facing disc if the
/// neighbourhood is not planar. Linear neighbourhoods (a single scan line) are widened once and
/// rejected if still linear; so are voxels with too few neighbours.
std::optional<Primitive> FitSurfel(const VoxelIndex& index,
                                   std::size_t v,
                                   const RealSceneOptions& o,
                                   std::vector<Eigen::Vector3d>* scratch) {
  index.Gather(v, 0, scratch);
  Eigen::Vector3d own = Eigen::Vector3d::Zero();
  for (const auto& p : *scratch) own += p;
  own /= static_cast<double>(scratch->size());
  index.Gather(v, 1, scratch);
  std::optional<Pca> pca;
  if (scratch->size() >= kMinPlanePoints) pca = ComputePca(*scratch);
  if (!pca || IsLinear(*pca)) {
    index.Gather(v, 2, scratch);
    if (scratch->size() < kMinPlanePoints) return std::nullopt;
    pca = ComputePca(*scratch);
    if (IsLinear(*pca)) return std::nullopt;
  }
  Primitive s;
  s.shape = Shape::kDisc;
  s.reflectivity = 0.5f;
  const Eigen::Vector3d& ev = pca->eigenvalues;
  const bool planar = ev[0] <= kPlanarRatio * kPlanarRatio * ev[1];
  Eigen::Vector3d n = planar ? Eigen::Vector3d(pca->eigenvectors.col(0)) : -own.normalized();
  if (n.dot(own) > 0.0) n = -n;  // face the scan origin
  s.center = planar ? Eigen::Vector3d(own - n * n.dot(own - pca->mean)) : own;
  s.half =
      Eigen::Vector3d::Constant(o.radius_factor * o.voxel_m * (planar ? 1.0 : kClutterRadiusScale));
  s.half.z() = 0.0;
  const Eigen::Vector3d ref =
      std::abs(n.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d x = ref.cross(n).normalized();
  s.axes << x, n.cross(x), n;
  return s;
}

/// @brief Scan points usable for surfels: finite, within bounds, beyond the minimum range.
std::vector<Eigen::Vector3d> UsablePoints(const Scan& scan, double min_range) {
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(scan.points.size());
  for (const auto& p : scan.points) {
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxCoordinateM) continue;
    if (p.norm() < min_range) continue;
    pts.push_back(p);
  }
  return pts;
}

/// @brief Centres of horizontal planar surfels below the origin, near the most populated height.
std::vector<Eigen::Vector3d> FloorSurfelCentres(const std::vector<Primitive>& surfels,
                                                double full_radius) {
  std::vector<Eigen::Vector3d> low;
  for (const Primitive& s : surfels)
    if (std::abs(s.axes(2, 2)) > kFloorNormalZ && s.center.z() < -kFloorMinDepthM &&
        s.half.x() >= full_radius)
      low.push_back(s.center);
  if (low.size() < kMinFloorSurfels) return {};
  std::unordered_map<long, std::size_t> bins;
  for (const auto& c : low) ++bins[std::lround(c.z() / kFloorBinM)];
  long peak = 0;
  std::size_t best = 0;
  for (const auto& [bin, n] : bins)
    if (n > best || (n == best && bin < peak)) best = n, peak = bin;
  std::vector<Eigen::Vector3d> floor;
  for (const auto& c : low)
    if (std::abs(c.z() / kFloorBinM - static_cast<double>(peak)) <= 1.5) floor.push_back(c);
  return floor;
}

/// @brief A single scan misses the ground around and below its sensor (the source LiDAR's
/// vertical field of view ends at -25..-30 deg). This fits a plane to the dominant horizontal
/// surfels below the origin and returns a disc on it, as far out as most of them reach.
std::optional<Primitive> FitFloor(const std::vector<Primitive>& surfels, double full_radius) {
  const std::vector<Eigen::Vector3d> floor = FloorSurfelCentres(surfels, full_radius);
  if (floor.size() < kMinFloorSurfels) return std::nullopt;
  const Pca pca = ComputePca(floor);
  Eigen::Vector3d n = pca.eigenvectors.col(0);
  if (n.z() < 0.0) n = -n;
  if (n.z() < kFloorNormalZ) return std::nullopt;
  std::vector<double> dist;
  for (const auto& c : floor) dist.push_back(c.head<2>().norm());
  const auto at =
      dist.begin() + static_cast<std::ptrdiff_t>(kFloorReachQuantile * (dist.size() - 1));
  std::nth_element(dist.begin(), at, dist.end());
  const double reach = *at;  // not the maximum: floor seen through doorways stays out
  Primitive disc;
  disc.shape = Shape::kDisc;
  disc.center = n * n.dot(pca.mean);  // foot of the origin on the plane
  disc.half = {std::min(reach, kMaxFloorRadiusM), 0.0, 0.0};
  disc.half.y() = disc.half.x();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(n).normalized();
  disc.axes << x, n.cross(x), n;
  disc.reflectivity = 0.3f;
  return disc;
}

}  // namespace

Scene MakeRealScene(const std::string& path, const RealSceneOptions& o) {
  PointReadOptions read;
  read.require_time = false;
  const Scan scan = ReadPointCloud(path, read);
  const std::vector<Eigen::Vector3d> pts = UsablePoints(scan, o.min_range_m);
  if (pts.size() < kMinScanPoints)
    throw Error(ErrorCode::kInvalidInput,
                "real scan '" + path + "' has only " + std::to_string(pts.size()) +
                    " usable points (beyond the minimum range)");
  const VoxelIndex index(pts, o.voxel_m);
  std::vector<std::optional<Primitive>> surfels(index.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, index.size()),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      std::vector<Eigen::Vector3d> scratch;
                      for (std::size_t v = r.begin(); v < r.end(); ++v)
                        surfels[v] = FitSurfel(index, v, o, &scratch);
                    });
  Scene scene;
  for (const auto& s : surfels)
    if (s) scene.Add(*s);
  if (scene.primitives().empty())
    throw Error(ErrorCode::kInvalidInput, "real scan '" + path + "' yields no surfels");
  if (o.fill_floor) {
    const auto floor = FitFloor(scene.primitives(), o.radius_factor * o.voxel_m);
    if (floor) scene.Add(*floor);
  }
  scene.Build();
  return scene;
}

}  // namespace limo::detail
