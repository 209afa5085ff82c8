// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/core/result.hpp"

#include <algorithm>
#include <cmath>

#include "limo/core/units.hpp"

namespace limo {

int Uncertainty::Find(Parameter p) const {
  for (std::size_t i = 0; i < parameters.size(); ++i)
    if (parameters[i] == p) return static_cast<int>(i);
  return -1;
}

NormalHistogram HistogramOfNormals(const std::vector<Eigen::Vector3f>& normals, double bin_deg) {
  NormalHistogram h;
  h.bin_deg = bin_deg > 0.0 ? bin_deg : 10.0;
  h.theta_bins = std::max(1, static_cast<int>(std::ceil(90.0 / h.bin_deg - 1e-9)));
  h.phi_bins = std::max(1, static_cast<int>(std::ceil(360.0 / h.bin_deg - 1e-9)));
  h.counts.assign(static_cast<std::size_t>(h.theta_bins * h.phi_bins), 0);
  for (const Eigen::Vector3f& raw : normals) {
    if (!raw.allFinite() || raw.squaredNorm() == 0.0f) continue;
    Eigen::Vector3d n = raw.cast<double>().normalized();
    if (n.z() < 0.0) n = -n;  // n and -n are one orientation
    const double theta = std::acos(std::clamp(n.z(), -1.0, 1.0)) * kRadToDeg;
    const double phi = std::atan2(n.y() + 0.0, n.x() + 0.0) * kRadToDeg;  // + 0.0: no -0 (phi -180)
    const int t = std::clamp(static_cast<int>(theta / h.bin_deg), 0, h.theta_bins - 1);
    const int p = std::clamp(static_cast<int>((phi + 180.0) / h.bin_deg), 0, h.phi_bins - 1);
    ++h.counts[static_cast<std::size_t>(t * h.phi_bins + p)];
    ++h.total;
  }
  return h;
}

}  // namespace limo
