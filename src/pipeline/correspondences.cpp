// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/pipeline/correspondences.hpp"

#include <cmath>
#include <random>

#include "limo/core/units.hpp"
#include "limo/pipeline/motor.hpp"

namespace limo {

bool AnglesApart(double theta_a, double theta_b, double gap_rad) {
  return std::abs(WrapPi(theta_a - theta_b)) >= gap_rad;
}

namespace {

void StarPairs(const std::uint32_t* idx,
               std::size_t count,
               const PreparedScan& scan,
               double gap,
               std::uint32_t plane,
               std::vector<PointPair>* out) {
  const std::uint32_t ref = idx[0];  // nearest to the kernel
  for (std::size_t j = 1; j < count; ++j)
    if (AnglesApart(scan.theta[ref], scan.theta[idx[j]], gap)) out->push_back({ref, idx[j], plane});
}

void RandomPairs(const std::uint32_t* idx,
                 std::size_t count,
                 const PreparedScan& scan,
                 double gap,
                 int per_point,
                 std::uint32_t plane,
                 std::mt19937_64* rng,
                 std::vector<PointPair>* out) {
  std::vector<std::uint32_t> eligible;
  for (std::size_t j = 0; j < count; ++j) {
    eligible.clear();
    // Partners later in the list only, so that (a, b) and (b, a) are never both drawn.
    for (std::size_t i = j + 1; i < count; ++i)
      if (AnglesApart(scan.theta[idx[j]], scan.theta[idx[i]], gap)) eligible.push_back(idx[i]);
    for (int d = 0; d < per_point && !eligible.empty(); ++d) {
      const std::size_t pick = static_cast<std::size_t>((*rng)() % eligible.size());
      out->push_back({idx[j], eligible[pick], plane});
      eligible[pick] = eligible.back();
      eligible.pop_back();
    }
  }
}

}  // namespace

std::vector<PointPair> BuildPairs(const std::vector<Plane>& planes,
                                  const std::vector<std::uint32_t>& selected,
                                  const Neighborhoods& nb,
                                  const PreparedScan& scan,
                                  const CorrespondenceConfig& config,
                                  std::uint64_t seed) {
  const double gap = DegToRad(config.min_angle_gap_deg);
  std::mt19937_64 rng(seed);
  std::vector<PointPair> pairs;
  std::vector<PointPair> local;
  for (const std::uint32_t p : selected) {
    const std::uint32_t row = planes[p].neighborhood;
    const std::uint32_t* idx = nb.index.data() + nb.offsets[row];
    local.clear();
    if (config.pairing == PairStrategy::kStar)
      StarPairs(idx, nb.count(row), scan, gap, p, &local);
    else
      RandomPairs(idx, nb.count(row), scan, gap, config.pairs_per_point, p, &rng, &local);
    if (config.max_pairs_per_plane > 0 &&
        local.size() > static_cast<std::size_t>(config.max_pairs_per_plane))
      local.resize(static_cast<std::size_t>(config.max_pairs_per_plane));
    pairs.insert(pairs.end(), local.begin(), local.end());
  }
  return pairs;
}

std::vector<std::uint32_t> PlanesWithAngleSpread(const std::vector<Plane>& planes,
                                                 const std::vector<std::uint32_t>& selected,
                                                 const Neighborhoods& nb,
                                                 const PreparedScan& scan,
                                                 const CorrespondenceConfig& config) {
  const double gap = DegToRad(config.min_angle_gap_deg);
  std::vector<std::uint32_t> out;
  for (const std::uint32_t p : selected) {
    const std::uint32_t row = planes[p].neighborhood;
    const std::uint32_t* idx = nb.index.data() + nb.offsets[row];
    const std::size_t count = nb.count(row);
    bool spread = false;
    for (std::size_t i = 0; i < count && !spread; ++i)
      for (std::size_t j = i + 1; j < count && !spread; ++j)
        spread = AnglesApart(scan.theta[idx[i]], scan.theta[idx[j]], gap);
    if (spread) out.push_back(p);
  }
  return out;
}

}  // namespace limo
