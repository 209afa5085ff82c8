// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Why the neighbour search runs on the voxel grid: the kernels' k nearest neighbours found by
// limo's exact voxel-grid search versus a nanoflann kd-tree built over the same cloud in every
// pass (the usual alternative). Same kernels, same k, same cloud (a simulated room, 500k points,
// mapped with the true rig).
//   build/bin/limo_bench_knn --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <nanoflann.hpp>

#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/kernels.hpp"
#include "limo/pipeline/neighbors.hpp"
#include "limo/pipeline/preprocess.hpp"
#include "limo/sim/simulate.hpp"

namespace {

struct Cloud {
  std::vector<Eigen::Vector3d> points;
};

const Cloud& RoomCloud() {
  static const Cloud cloud = [] {
    limo::SimulationConfig sc;
    sc.seed = 1;
    const limo::Simulation sim = limo::Simulate(sc);
    const limo::MotorTrajectory motor(sim.encoder, sim.truth.motor);
    const limo::PreparedScan prepared = limo::Preprocess(
        sim.scan, motor, 0.0, 0.05, limo::PreprocessConfig{}, sim.initial.extrinsic, nullptr);
    Cloud c;
    limo::AssembleBase(
        prepared, sim.truth.extrinsic.Rotation(), sim.truth.extrinsic.translation, &c.points);
    return c;
  }();
  return cloud;
}

// nanoflann 1.4.3 dataset adaptor over float copies of the points.
struct FloatCloud {
  std::vector<Eigen::Vector3f> pts;
  std::size_t kdtree_get_point_count() const { return pts.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][static_cast<int>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, FloatCloud>,
                                                   FloatCloud,
                                                   3,
                                                   std::uint32_t>;

void BM_VoxelGridKnn(benchmark::State& state) {
  const Cloud& cloud = RoomCloud();
  const double voxel = static_cast<double>(state.range(0)) / 100.0;
  limo::NeighborConfig nc;
  std::size_t found = 0;
  for (auto _ : state) {
    const limo::VoxelGrid grid(cloud.points, {}, voxel);
    const auto kernels = limo::SelectKernels(grid, cloud.points, limo::KernelConfig{});
    const limo::Neighborhoods nb = limo::FindNeighborhoods(
        grid, kernels, limo::NeighborhoodMode::kAdaptiveKnn, nc, cloud.points.size());
    found = nb.index.size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["neighbours"] = static_cast<double>(found);
}

void BM_KdTreeKnn(benchmark::State& state) {
  const Cloud& cloud = RoomCloud();
  const double voxel = static_cast<double>(state.range(0)) / 100.0;
  std::size_t found = 0;
  for (auto _ : state) {
    // Kernels come from the same voxel grid; the kd-tree replaces only the neighbour search.
    const limo::VoxelGrid grid(cloud.points, {}, voxel);
    const auto kernels = limo::SelectKernels(grid, cloud.points, limo::KernelConfig{});
    FloatCloud fc;
    fc.pts.reserve(cloud.points.size());
    for (const auto& p : cloud.points) fc.pts.push_back(p.cast<float>());
    KdTree tree(3, fc, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree.buildIndex();
    std::vector<std::size_t> counts(kernels.size());
    // Queries in parallel, like limo's search; the kd-tree build is sequential in nanoflann 1.4.3.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, kernels.size(), 16), [&](const auto& r) {
      std::vector<std::uint32_t> idx(50);
      std::vector<float> dist(50);
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const Eigen::Vector3f q = kernels[i].center.cast<float>();
        counts[i] = tree.knnSearch(q.data(), 50, idx.data(), dist.data());
      }
    });
    found = 0;
    for (std::size_t c : counts) found += c;
    benchmark::DoNotOptimize(found);
  }
  state.counters["neighbours"] = static_cast<double>(found);
}

BENCHMARK(BM_VoxelGridKnn)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_KdTreeKnn)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
