// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/pipeline/homogenize.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "limo/core/units.hpp"

namespace limo {

namespace {

int NumThetaBins(double bin_deg) { return static_cast<int>(std::ceil(180.0 / bin_deg - 1e-9)); }
int NumPhiBins(double bin_deg) { return static_cast<int>(std::ceil(360.0 / bin_deg - 1e-9)); }

}  // namespace

int NumNormalBins(double bin_deg) { return NumThetaBins(bin_deg) * NumPhiBins(bin_deg); }

int NormalBin(const Eigen::Vector3d& normal, double bin_deg) {
  Eigen::Vector3d n = normal.normalized();
  // One bin for n and -n: canonical hemisphere z > 0, then y > 0, then x > 0 on the seams.
  const bool flip = n.z() < 0.0 || (n.z() == 0.0 && (n.y() < 0.0 || (n.y() == 0.0 && n.x() < 0.0)));
  if (flip) n = -n;
  const double theta = std::acos(std::clamp(n.z(), -1.0, 1.0));  // [0, pi/2] after the flip
  const double phi = std::atan2(n.y(), n.x());                   // [-pi, pi]
  const double w = DegToRad(bin_deg);
  const int nt = NumThetaBins(bin_deg), np = NumPhiBins(bin_deg);
  const int tb = std::min(nt - 1, static_cast<int>(theta / w));
  const int pb = std::min(np - 1, static_cast<int>((phi + kPi) / w));
  return tb * np + pb;
}

std::vector<std::uint32_t> Homogenize(const std::vector<Plane>& planes,
                                      const HomogenizeConfig& config,
                                      std::uint64_t seed,
                                      HomogenizeStats* stats) {
  HomogenizeStats s;
  s.input = planes.size();
  std::vector<std::uint32_t> selected;
  if (!config.enabled || planes.empty()) {
    selected.resize(planes.size());
    for (std::size_t i = 0; i < planes.size(); ++i) selected[i] = static_cast<std::uint32_t>(i);
    s.selected = selected.size();
    if (stats) *stats = s;
    return selected;
  }
  std::vector<std::vector<std::uint32_t>> bins(
      static_cast<std::size_t>(NumNormalBins(config.bin_deg)));
  for (std::size_t i = 0; i < planes.size(); ++i)
    bins[static_cast<std::size_t>(NormalBin(planes[i].normal, config.bin_deg))].push_back(
        static_cast<std::uint32_t>(i));
  for (const auto& b : bins) s.occupied_bins += b.empty() ? 0 : 1;
  s.cap = (planes.size() + s.occupied_bins - 1) / s.occupied_bins;  // ceil of the mean
  std::mt19937_64 rng(seed);
  for (auto& b : bins) {
    if (b.size() > s.cap) {
      // Partial Fisher-Yates with our own draws: std::shuffle's result is library-specific.
      for (std::size_t i = 0; i < s.cap; ++i) {
        const std::size_t j = i + static_cast<std::size_t>(rng() % (b.size() - i));
        std::swap(b[i], b[j]);
      }
      b.resize(s.cap);
    }
    selected.insert(selected.end(), b.begin(), b.end());
  }
  std::sort(selected.begin(), selected.end());
  s.selected = selected.size();
  if (stats) *stats = s;
  return selected;
}

}  // namespace limo
