// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The base-frame PointCloud2 of one LiDAR frame, shared by `limo assemble --out-bag` and the ROS
// node limo_assemble_node.
#include "limo/bag/assemble_frame.hpp"

#include <algorithm>
#include <cstring>
#include <numeric>

#include "limo/bag/messages.hpp"
#include "limo/pipeline/assemble.hpp"

namespace limo::bag {
namespace {

template <class T>
void Put(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

/// The assembled frame as FAST-LIO's Velodyne input reads it: x y z intensity time ring.
PointCloud2 MakeBaseCloud(const Scan& base,
                          const std::vector<float>& time,
                          const std::vector<std::uint16_t>& ring,
                          const std::vector<std::uint32_t>& order,
                          double stamp_s,
                          std::uint32_t seq,
                          const std::string& frame_id) {
  constexpr std::uint32_t kStep = 22;
  using PF = PointField;
  PointCloud2 c = EmptyCloud(seq,
                             stamp_s,
                             frame_id,
                             base.size(),
                             {CloudField("x", 0, PF::kFloat32),
                              CloudField("y", 4, PF::kFloat32),
                              CloudField("z", 8, PF::kFloat32),
                              CloudField("intensity", 12, PF::kFloat32),
                              CloudField("time", 16, PF::kFloat32),
                              CloudField("ring", 20, PF::kUint16)},
                             kStep);
  std::uint8_t* d = c.data.data();
  for (const std::uint32_t i : order) {
    const Eigen::Vector3f p = base.points[i].cast<float>();
    Put(d, p.x());
    Put(d + 4, p.y());
    Put(d + 8, p.z());
    Put(d + 12, base.intensity[i]);
    Put(d + 16, time[i]);
    Put(d + 20, ring[i]);
    d += kStep;
  }
  return c;
}

}  // namespace

PointField CloudField(const char* name, std::uint32_t offset, std::uint8_t type) {
  PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  return f;
}

PointCloud2 EmptyCloud(std::uint32_t seq,
                       double stamp_s,
                       const std::string& frame_id,
                       std::size_t width,
                       std::vector<PointField> fields,
                       std::uint32_t step) {
  PointCloud2 c;
  c.seq = seq;
  SplitStamp(stamp_s, &c.sec, &c.nsec);
  c.frame_id = frame_id;
  c.height = 1;
  c.width = static_cast<std::uint32_t>(width);
  c.fields = std::move(fields);
  c.is_bigendian = false;
  c.point_step = step;
  c.row_step = step * c.width;
  c.is_dense = true;
  c.data.resize(static_cast<std::size_t>(c.row_step));
  return c;
}

bool AssembleFrame(const LidarFrame& frame,
                   const MotorTrajectory& motor,
                   const Rig& rig,
                   const AssembleBagOptions& options,
                   std::uint32_t seq,
                   PointCloud2* cloud,
                   AssembleBagReport* report,
                   FrameAssemblyScratch* scratch) {
  FrameAssemblyScratch local;
  FrameAssemblyScratch& s = scratch ? *scratch : local;
  // Range limits (0: off), keeping each point's ring.
  Scan& in_range = s.in_range;
  in_range.points.clear();
  in_range.times.clear();
  in_range.intensity.clear();
  s.ring_in.clear();
  std::size_t dropped_range = 0;
  for (std::size_t i = 0; i < frame.scan.size(); ++i) {
    const double r = frame.scan.points[i].norm();
    if ((options.min_range_m > 0.0 && r < options.min_range_m) ||
        (options.max_range_m > 0.0 && r > options.max_range_m)) {
      ++dropped_range;
      continue;
    }
    in_range.points.push_back(frame.scan.points[i]);
    in_range.times.push_back(frame.scan.times[i]);
    in_range.intensity.push_back(frame.scan.intensity.empty() ? 0.0f : frame.scan.intensity[i]);
    s.ring_in.push_back(i < frame.ring.size() ? frame.ring[i] : std::uint16_t{0});
  }
  // Eq. 1 with the motor angle interpolated per point.
  std::size_t lost = 0;
  const Scan base = AssembleScan(in_range, motor, rig, options.max_encoder_gap_s, &lost, &s.kept);
  if (report) {
    report->dropped_range += dropped_range;
    report->dropped_no_motor += lost;
  }
  if (base.size() == 0) return false;
  s.ring.clear();
  for (std::size_t k = 0; k < base.size(); ++k) s.ring.push_back(s.ring_in[s.kept[k]]);
  // Times relative to the header stamp: the earliest point, as the header holds it (ns).
  const double first = *std::min_element(base.times.begin(), base.times.end());
  std::uint32_t sec = 0, nsec = 0;
  SplitStamp(first, &sec, &nsec);
  const double stamp = ToSeconds(sec, nsec);
  s.rel_time.clear();
  for (double t : base.times) s.rel_time.push_back(static_cast<float>(t - stamp));
  // In time order: the input's when it is (Livox), else sorted stably.
  s.order.resize(base.size());
  std::iota(s.order.begin(), s.order.end(), 0u);
  if (!std::is_sorted(base.times.begin(), base.times.end())) {
    std::stable_sort(s.order.begin(), s.order.end(), [&](std::uint32_t a, std::uint32_t b) {
      return base.times[a] < base.times[b];
    });
  }
  *cloud = MakeBaseCloud(base, s.rel_time, s.ring, s.order, first, seq, options.frame_id);
  return true;
}

}  // namespace limo::bag
