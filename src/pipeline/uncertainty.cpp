// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/pipeline/uncertainty.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "limo/core/units.hpp"
#include "pipeline/residuals.hpp"

namespace limo {

namespace {

// Reported parameters as a function of a tangent step: (roll, pitch, x, y[, dt]) after the
// step and the gauge fix.
Eigen::VectorXd Reported(const SolveState& s0, const Eigen::VectorXd& d, double yaw, bool dt) {
  SolveState s = s0;
  s.q_motor_lidar = detail::ExpQuaternion(Eigen::Vector3d(d(0), d(1), 0.0)) * s.q_motor_lidar;
  s.t_motor_lidar.x() += d(2);
  s.t_motor_lidar.y() += d(3);
  FixYawGauge(yaw, &s);
  const Extrinsic e = Extrinsic::FromRotation(s.q_motor_lidar.toRotationMatrix(), s.t_motor_lidar);
  Eigen::VectorXd out(dt ? 5 : 4);
  out << e.roll_rad, e.pitch_rad, e.translation.x(), e.translation.y();
  if (dt) out(4) = s.time_offset_s + d(4);
  return out;
}

// Fewer clusters than this per parameter make the sandwich's meat too noisy to use: the
// independent covariance is reported instead (and the motor-angle bins are left out when they
// are fewer).
constexpr std::size_t kMinClustersPerParameter = 10;

// Dense group ids of keys, in the order the keys first appear (the columns' order is fixed, so
// the groups' is): ids[c] for column c, and the number of groups.
struct Groups {
  std::vector<Eigen::Index> ids;
  Eigen::Index count = 0;
};

// Groups of integer keys in [0, range): a table, no sorting.
template <class KeyOf>
Groups GroupDense(std::size_t n, std::size_t range, KeyOf key_of) {
  Groups g;
  g.ids.resize(n);
  std::vector<Eigen::Index> id(range, -1);
  for (std::size_t c = 0; c < n; ++c) {
    Eigen::Index& k = id[key_of(c)];
    if (k < 0) k = g.count++;
    g.ids[c] = k;
  }
  return g;
}

// Groups of arbitrary ordered keys.
template <class Key>
Groups GroupKeys(const std::vector<Key>& keys) {
  std::vector<std::pair<Key, std::size_t>> keyed(keys.size());
  for (std::size_t c = 0; c < keys.size(); ++c) keyed[c] = {keys[c], c};
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::size_t> first(keys.size());  // per column: the first column of its key
  for (std::size_t i = 0; i < keyed.size(); ++i)
    first[keyed[i].second] = i > 0 && keyed[i].first == keyed[i - 1].first
                                 ? first[keyed[i - 1].second]
                                 : keyed[i].second;
  return GroupDense(keys.size(), keys.size(), [&](std::size_t c) { return first[c]; });
}

// Sums the columns of `m` by group (columns in order within each group).
Eigen::MatrixXd GroupSums(const Eigen::MatrixXd& m, const Groups& g) {
  Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(m.rows(), g.count);
  for (Eigen::Index c = 0; c < m.cols(); ++c)
    sums.col(g.ids[static_cast<std::size_t>(c)]) += m.col(c);
  return sums;
}

// sum_g s_g s_g^T over the columns, times the small-sample factor G / (G - 1).
Eigen::MatrixXd Meat(const Eigen::MatrixXd& sums) {
  const double g = static_cast<double>(sums.cols());
  return sums * sums.transpose() * (g > 1.0 ? g / (g - 1.0) : 1.0);
}

// The cluster jackknife: (G - 1) / G sum_c d_c d_c^T with d_c = (H - H_c)^-1 s_c, the change of
// the estimate when cluster c is left out (to first order). Unlike H^-1 M H^-1 it grows with a
// cluster's leverage: a parameter that few primitives constrain gets the larger 1-sigma it has.
// A cluster holding nearly all of some direction's information counts as holding 90 % of it.
template <int N>
Eigen::MatrixXd Jackknife(const Eigen::MatrixXd& H_dyn,
                          const Eigen::MatrixXd& scores,
                          const Eigen::MatrixXd& infos) {
  using Mat = Eigen::Matrix<double, N, N>;
  using Vec = Eigen::Matrix<double, N, 1>;
  const Mat H = H_dyn;
  Mat V = Mat::Zero();
  for (Eigen::Index c = 0; c < scores.cols(); ++c) {
    const Eigen::Map<const Mat> H_c(infos.col(c).data());
    Eigen::LLT<Mat> llt(H - H_c);
    if (llt.info() != Eigen::Success) llt.compute(H - 0.9 * H_c);
    if (llt.info() != Eigen::Success) llt.compute(H);  // no leverage: the sandwich's term
    const Vec d = llt.solve(Vec(scores.col(c)));
    V.noalias() += d * d.transpose();
  }
  const double g = static_cast<double>(scores.cols());
  return Eigen::MatrixXd(V * (g > 1.0 ? (g - 1.0) / g : 1.0));
}

Eigen::MatrixXd Jackknife(const Eigen::MatrixXd& H,
                          const Eigen::MatrixXd& scores,
                          const Eigen::MatrixXd& infos) {
  return H.rows() == 5 ? Jackknife<5>(H, scores, infos) : Jackknife<4>(H, scores, infos);
}

// The cluster-robust covariance of the tangent parameters. Clusters of primitives: by part and
// cube of cluster_size_m (each primitive alone at 0), their jackknife (or, without the
// primitives' information, the sandwich H^-1 M H^-1). With the scores' motor-angle bins,
// two-way (Cameron, Gelbach and Miller 2011): plus H^-1 (M_bins - M_(cluster, bin)) H^-1, the
// negative eigenvalues of the sum clipped to 0. False when there are too few clusters.
bool RobustCovariance(const SolveReport& r,
                      const Eigen::MatrixXd& H,
                      const Eigen::MatrixXd& H_inv,
                      const ObservabilityConfig& c,
                      Eigen::MatrixXd* cov,
                      std::size_t* clusters,
                      std::size_t* bins) {
  const Eigen::Index n = H.rows();
  const Eigen::Index primitives = r.scores.cols();
  const std::size_t min_groups = kMinClustersPerParameter * static_cast<std::size_t>(n);
  if (r.scores.rows() != n || static_cast<std::size_t>(primitives) < min_groups) return false;
  // Clusters: each primitive alone, or the primitives of one part in one cube.
  Groups cluster;
  const bool spatial = c.cluster_size_m > 0.0 &&
                       r.score_centroids.size() == static_cast<std::size_t>(primitives) &&
                       r.score_parts.size() == static_cast<std::size_t>(primitives);
  if (spatial) {
    std::vector<std::array<std::int64_t, 4>> key(static_cast<std::size_t>(primitives));
    for (std::size_t i = 0; i < key.size(); ++i) {
      const Eigen::Vector3d cell = (r.score_centroids[i] / c.cluster_size_m).array().floor();
      key[i] = {static_cast<std::int64_t>(r.score_parts[i]),
                static_cast<std::int64_t>(cell.x()),
                static_cast<std::int64_t>(cell.y()),
                static_cast<std::int64_t>(cell.z())};
    }
    cluster = GroupKeys(key);
  } else {
    cluster.count = primitives;
    cluster.ids.resize(static_cast<std::size_t>(primitives));
    for (Eigen::Index p = 0; p < primitives; ++p) cluster.ids[static_cast<std::size_t>(p)] = p;
  }
  const Eigen::MatrixXd sums = spatial ? GroupSums(r.scores, cluster) : r.scores;
  *clusters = static_cast<std::size_t>(sums.cols());
  if (*clusters < min_groups) return false;
  const bool leverage =
      r.score_information.rows() == n * n && r.score_information.cols() == primitives;
  *cov = leverage
             ? Jackknife(
                   H, sums, spatial ? GroupSums(r.score_information, cluster) : r.score_information)
             : Eigen::MatrixXd(H_inv * Meat(sums) * H_inv);
  *bins = 0;
  const auto entries = static_cast<std::size_t>(r.bin_scores.cols());
  if (r.bin_scores.rows() != n || entries == 0 || r.bin_index.size() != entries ||
      r.bin_primitive.size() != entries)
    return true;
  // Motor-angle bins, and the cells (cluster, bin) the two-way estimate subtracts.
  const auto [lo, hi] = std::minmax_element(r.bin_index.begin(), r.bin_index.end());
  const auto bin_range = static_cast<std::size_t>(*hi - *lo) + 1;
  const auto bin_of = [&, lo = *lo](std::size_t e) {
    return static_cast<std::size_t>(r.bin_index[e] - lo);
  };
  const Eigen::MatrixXd by_bin = GroupSums(r.bin_scores, GroupDense(entries, bin_range, bin_of));
  if (static_cast<std::size_t>(by_bin.cols()) < min_groups) return true;  // clusters only
  // Without spatial clusters every column is its own cell (one per primitive and bin).
  const auto cell_of = [&](std::size_t e) {
    return static_cast<std::size_t>(cluster.ids[r.bin_primitive[e]]) * bin_range + bin_of(e);
  };
  const Eigen::MatrixXd by_cell =
      spatial
          ? GroupSums(
                r.bin_scores,
                GroupDense(entries, static_cast<std::size_t>(cluster.count) * bin_range, cell_of))
          : r.bin_scores;
  const Eigen::MatrixXd two_way = *cov + H_inv * (Meat(by_bin) - Meat(by_cell)) * H_inv;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (two_way + two_way.transpose()));
  *cov = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).asDiagonal() *
         eig.eigenvectors().transpose();
  *bins = static_cast<std::size_t>(by_bin.cols());
  return true;
}

}  // namespace

Uncertainty EstimateUncertainty(const SolveReport& report,
                                const SolveState& state,
                                double yaw_rad,
                                bool with_dt,
                                const ObservabilityConfig& config) {
  Uncertainty u;
  u.parameters.assign(kExtrinsicParameters.begin(), kExtrinsicParameters.end());
  if (with_dt) u.parameters.push_back(Parameter::kTimeOffset);
  const int n = static_cast<int>(u.parameters.size());
  const Eigen::MatrixXd& H = report.information;
  if (H.rows() != n || report.sigma2 <= 0.0) return u;
  // Scale-free information: which combinations are weak regardless of units.
  const Eigen::VectorXd d = H.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd Hn = d.asDiagonal() * H * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Hn);
  const Eigen::VectorXd ev = eig.eigenvalues();
  u.information_eigenvalues.assign(ev.data(), ev.data() + n);
  u.condition_number = ev(0) > 0.0 ? ev(n - 1) / ev(0) : std::numeric_limits<double>::infinity();
  // Tangent covariance, mapped by a central-difference Jacobian of the reported parameters:
  // independent sigma^2 H^-1, or the sandwich H^-1 M H^-1 over clusters of primitives.
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(H);
  const bool invertible = lu.isInvertible() && ev(0) > 1e-12;
  const Eigen::MatrixXd H_inv =
      invertible ? Eigen::MatrixXd(lu.inverse()) : Eigen::MatrixXd::Zero(n, n);
  const Eigen::MatrixXd cov_independent = report.sigma2 * H_inv;
  Eigen::MatrixXd cov_robust;
  const bool robust = invertible && config.covariance == CovarianceModel::kClusterRobust &&
                      RobustCovariance(report, H, H_inv, config, &cov_robust, &u.clusters, &u.bins);
  if (!robust) u.clusters = u.bins = 0;
  u.covariance_model =
      ToString(robust ? CovarianceModel::kClusterRobust : CovarianceModel::kIndependent);
  const double scale2 = config.sigma_scale * config.sigma_scale;
  const Eigen::MatrixXd cov_t = scale2 * (robust ? cov_robust : cov_independent);
  Eigen::MatrixXd G(n, n);
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd step = Eigen::VectorXd::Zero(n);
    step(j) = 1e-6;
    G.col(j) =
        (Reported(state, step, yaw_rad, with_dt) - Reported(state, -step, yaw_rad, with_dt)) / 2e-6;
  }
  u.covariance = G * cov_t * G.transpose();
  const Eigen::MatrixXd cov_ind = G * cov_independent * G.transpose();
  const double weak[5] = {config.weak_rotation_deg,
                          config.weak_rotation_deg,
                          config.weak_translation_m,
                          config.weak_translation_m,
                          config.weak_time_offset_s};
  const double residuals = std::max<double>(1.0, static_cast<double>(report.residuals));
  // The geometric sensitivity of a joint solve is its best recording's: a parameter one
  // recording sees well is constrained, however many residuals of another do not see it (a mean
  // over all residuals would let a large floor-only recording dilute a good one).
  const auto sensitivity = [&](int i) {
    if (report.part_information.size() < 2) return H(i, i) / residuals;
    double best = 0.0;
    for (std::size_t r = 0; r < report.part_information.size(); ++r) {
      const Eigen::MatrixXd& Hr = report.part_information[r];
      if (Hr.rows() != n || r >= report.part_residuals.size()) continue;
      const double w = r < report.part_weight.size() ? report.part_weight[r] : 1.0;
      best = std::max(
          best,
          Hr(i, i) / w / std::max<double>(1.0, static_cast<double>(report.part_residuals[r])));
    }
    return best;
  };
  for (int i = 0; i < n; ++i) {
    double sd = std::sqrt(std::max(0.0, u.covariance(i, i)));
    if (i < 2) sd *= kRadToDeg;
    double sd_ind = std::sqrt(std::max(0.0, cov_ind(i, i))) * (i < 2 ? kRadToDeg : 1.0);
    if (!invertible) sd = sd_ind = std::numeric_limits<double>::infinity();
    u.stddev.push_back(sd);
    u.stddev_independent.push_back(sd_ind);
    u.sensitivity.push_back(sensitivity(i));
    // Two views: the 1-sigma against the thresholds, and the geometry (a parameter the residuals
    // barely see is unconstrained even if noise makes its 1-sigma look small).
    int level = sd > config.unconstrained_factor * weak[i] ? 2 : sd > weak[i] ? 1 : 0;
    const double min_sens = i < 2   ? config.min_rotation_sensitivity
                            : i < 4 ? config.min_translation_sensitivity
                                    : 0.0;
    if (u.sensitivity.back() < min_sens) {
      level = 2;
    } else if (u.sensitivity.back() < 10.0 * min_sens) {
      level = std::max(level, 1);
    }
    u.verdict.push_back(level == 2   ? ParameterVerdict::kUnconstrained
                        : level == 1 ? ParameterVerdict::kWeak
                                     : ParameterVerdict::kOk);
  }
  return u;
}

}  // namespace limo
