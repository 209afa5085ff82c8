// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The point-pair solve without Ceres (SolvePairs, limo/solve.hpp).
//
// Cost: exactly the one the Ceres path builds from detail::PointPairResidual blocks, each with a
// ScaledLoss(HuberLoss(h), w_p) (solve.cpp, AddPairResiduals). For every pair k = (m, n) of
// primitive p with its fixed normal n_p (as fitted, not re-normalised),
//   r_k = n_p . (TransformPoint(obs_m; R, t, ddt) - TransformPoint(obs_n; R, t, ddt)),
//   F = sum_k 1/2 w_p rho(r_k^2),  rho(s) = s (s <= h^2), 2 h sqrt(s) - h^2 (otherwise),
// ddt = dt - dt_ref, w_p = (planarity_weights ? planarity : 1) * part weight.
//
// Gauss-Newton model: Ceres' Corrector with Huber (rho'' <= 0 everywhere) scales residual and
// Jacobian row by sqrt(rho'), rho' = w_p inside the core and w_p h / |r| outside, so with the
// tangent row a_k = d r_k / d x_c over x_c = (phi_x, phi_y, t_x, t_y[, dt]) (k = 4 or 5; a part
// that holds the translation has no x/y columns),
//   J^T J = sum_k rho'_k a_k a_k^T,   g = J^T r = sum_k rho'_k r_k a_k.
// No normals are estimated, so the system is k x k: Levenberg-Marquardt as SolveReduced (lm.hpp),
// the time offset's bound held by clamping and re-solving the other four.
//
// Layout and determinism: the pairs are grouped by primitive (the Ceres path's clusters: one per
// plane with pairs, in the order the planes first appear in each part's pairs, part after
// part); every primitive's sums are computed serially by one task into its own slot (fixed
// blocks of kGrain primitives) and added in primitive order, so the result does not depend on
// the number of threads. The per-primitive slots are the scores and their information.

#include <tbb/task_arena.h>

#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "limo/pipeline/solve.hpp"
#include "pipeline/lm.hpp"
#include "pipeline/residuals.hpp"

namespace limo {

namespace {

using detail::PointObservation;
namespace lm = detail::lm;
template <int K>
using VecK = lm::VecK<K>;
template <int K>
using MatK = lm::MatK<K>;

constexpr std::size_t kGrain = 16;  // primitives per parallel task (fixed blocks)

// The x-independent data: the pairs grouped by primitive, one contiguous run each.
struct PairSet {
  std::vector<PointObservation> m, n;    // the pair's two points
  std::vector<std::size_t> offsets{0};   // primitive i owns pairs [offsets[i], offsets[i + 1])
  std::vector<Eigen::Vector3d> normals;  // n_p as the Ceres path uses it
  std::vector<double> weights;           // w_p
  std::vector<double> dt_ref;            // the offset its part's angles were looked up with
  std::vector<char> hold;                // its part holds the translation
  std::vector<Eigen::Vector3d> centroids;
  std::vector<std::uint32_t> part;                   // the part of each primitive
  std::vector<std::size_t> part_end;                 // part k: primitives [end[k-1], end[k])
  Eigen::Vector3d t_hold = Eigen::Vector3d::Zero();  // the translation such parts see
  std::size_t size() const { return weights.size(); }
};

PairSet GatherPairs(const std::vector<SolveProblem>& parts) {
  PairSet s;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const SolveProblem& sp = parts[k];
    if (sp.scan && sp.planes && sp.pairs && !sp.pairs->empty()) {
      // Primitives in the order their planes first appear; then the pairs, stably by primitive.
      constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
      std::vector<std::uint32_t> local(sp.planes->size(), kNone);
      std::vector<std::uint32_t> planes;  // the primitives' planes, in order
      std::vector<std::size_t> count;
      for (const PointPair& pair : *sp.pairs) {
        std::uint32_t& c = local[pair.plane];
        if (c == kNone) {
          c = static_cast<std::uint32_t>(planes.size());
          planes.push_back(pair.plane);
          count.push_back(0);
        }
        ++count[c];
      }
      const std::size_t first = s.size();
      for (std::size_t c = 0; c < planes.size(); ++c) {
        const Plane& plane = (*sp.planes)[planes[c]];
        s.offsets.push_back(s.offsets.back() + count[c]);
        s.normals.push_back(plane.normal);
        s.weights.push_back((sp.planarity_weights ? plane.planarity : 1.0) * sp.weight);
        s.dt_ref.push_back(sp.scan->time_offset_s);
        s.hold.push_back(sp.hold_translation ? 1 : 0);
        s.centroids.push_back(plane.centroid);
        s.part.push_back(static_cast<std::uint32_t>(k));
      }
      s.m.resize(s.offsets.back());
      s.n.resize(s.offsets.back());
      std::vector<std::size_t> next(s.offsets.begin() + static_cast<std::ptrdiff_t>(first),
                                    s.offsets.end() - 1);
      for (const PointPair& pair : *sp.pairs) {
        const std::size_t i = next[local[pair.plane]]++;
        s.m[i] = detail::Observe(*sp.scan, pair.m);
        s.n[i] = detail::Observe(*sp.scan, pair.n);
      }
    }
    s.part_end.push_back(s.size());
  }
  return s;
}

// The estimate: the calibration only (the normals are fixed).
struct Estimate {
  Eigen::Quaterniond q;
  Eigen::Matrix3d R;  // q as a matrix, as PointPairResidual unpacks it
  Eigen::Vector3d t;
  double dt = 0.0;
};

// The Gauss-Newton sums of one primitive's pairs at the estimate.
template <int K>
struct Block {
  MatK<K> H;            // sum rho' a a^T
  VecK<K> g;            // sum rho' r a (the primitive's score)
  double cost = 0.0;    // sum 1/2 w rho(r^2)
  double sum_sq = 0.0;  // sum rho' r^2: the squared corrected residuals
};

template <int K>
using Linearization = detail::lm::Linearization<Block<K>, K>;

// The robust rows of primitive p's pairs, summed (see the file comment).
template <int K>
void LinearizePrimitive(
    const PairSet& s, std::size_t p, const Estimate& x, double huber, Block<K>* out) {
  const Eigen::Vector3d& normal = s.normals[p];
  const Eigen::Vector3d& t = s.hold[p] ? s.t_hold : x.t;
  const double ddt = x.dt - s.dt_ref[p], w = s.weights[p], b = huber * huber;
  MatK<K> H = MatK<K>::Zero();
  VecK<K> g = VecK<K>::Zero();
  double cost = 0.0, sum_sq = 0.0;
  detail::PointJacobian Jm, Jn;
  for (std::size_t k = s.offsets[p]; k < s.offsets[p + 1]; ++k) {
    const Eigen::Vector3d bm = detail::TransformPoint(s.m[k], x.R, t, ddt, &Jm);
    const Eigen::Vector3d bn = detail::TransformPoint(s.n[k], x.R, t, ddt, &Jn);
    const double r = normal.dot(bm - bn);
    VecK<K> a = lm::CalibrationRow<K>(normal, Jm) - lm::CalibrationRow<K>(normal, Jn);
    if (s.hold[p]) a.template segment<2>(2).setZero();  // x and y held: no column
    // ScaledLoss(HuberLoss) as Ceres evaluates it: rho and rho' of s = r^2.
    const double sq = r * r;
    double rho = sq, d1 = 1.0;
    if (sq > b) {
      const double abs_r = std::sqrt(sq);
      rho = 2.0 * huber * abs_r - b;
      d1 = std::max(std::numeric_limits<double>::min(), huber / abs_r);
    }
    rho *= w;
    d1 *= w;
    cost += 0.5 * rho;
    H.noalias() += d1 * a * a.transpose();
    g += (d1 * r) * a;
    sum_sq += d1 * sq;
  }
  *out = Block<K>{H, g, cost, sum_sq};
}

// Linearises every primitive in parallel (fixed blocks of primitives, one slot each) and sums
// them in primitive order.
template <int K>
class Linearizer {
 public:
  Linearizer(const PairSet& s, double huber, int threads)
      : s_(s), huber_(huber), arena_(threads > 0 ? threads : tbb::task_arena::automatic) {}

  void operator()(const Estimate& x, Linearization<K>* lin) {
    lm::ForEachBlock(&arena_, s_.size(), kGrain, [&](std::size_t first, std::size_t last) {
      for (std::size_t p = first; p != last; ++p)
        LinearizePrimitive<K>(s_, p, x, huber_, &lin->blocks[p]);
    });
    lin->H.setZero();
    lin->g.setZero();
    lin->cost = 0.0;
    for (const Block<K>& b : lin->blocks) {
      lin->H += b.H;
      lin->g += b.g;
      lin->cost += b.cost;
    }
  }

 private:
  const PairSet& s_;
  const double huber_;
  tbb::task_arena arena_;
};

template <int K>
struct Step {
  VecK<K> h;
  double model_decrease = 0.0;  // L(0) - L(h) of the undamped Gauss-Newton model
  double norm = 0.0;
  double sigmas = 0.0;  // lm::StepInSigmas
};

// The Levenberg-Marquardt state and the hooks of lm::Iterate.
template <int K>
struct Lm {
  Lm(const PairSet& s, const SolverConfig& sc, double lo, double hi, const Estimate& x)
      : dt_lo(lo),
        dt_hi(hi),
        function_tolerance(sc.function_tolerance),
        step_sigma_tolerance(sc.step_sigma_tolerance),
        dof(static_cast<double>(s.m.size()) - K),
        linearize(s, sc.huber_m, sc.threads),
        lin(s.size()),
        trial(s.size()),
        candidate(x) {}
  bool Solve(const Estimate& x) {
    const lm::MatK<K> S = lm::Damped(lin.H, lambda);
    if (!lm::SolveBounded<K>(S, -lin.g, x.dt, dt_lo, dt_hi, &step.h)) return false;
    step.model_decrease = -(lin.g.dot(step.h) + 0.5 * step.h.dot(lin.H * step.h));
    step.norm = step.h.norm();
    step.sigmas = step_sigma_tolerance > 0.0 && dof > 0.0
                      ? lm::StepInSigmas<K>(S, step.h, 2.0 * lin.cost / dof)
                      : HUGE_VAL;
    return std::isfinite(step.model_decrease) && std::isfinite(step.norm);
  }
  // |x| as Ceres measures it over the blocks it varies (unit quaternion, t, dt).
  double XNorm(const Estimate& x) const {
    return std::sqrt(1.0 + x.t.squaredNorm() + (K == 5 ? x.dt * x.dt : 0.0));
  }
  void Propose(const Estimate& x) {
    lm::PlusCalibration<K>(x, step.h, dt_lo, dt_hi, &candidate);
    linearize(candidate, &trial);
  }
  const double dt_lo, dt_hi;
  const double function_tolerance;
  const double step_sigma_tolerance;
  const double dof;  // rows - calibration columns: sigma^2 = 2 F / dof
  Linearizer<K> linearize;
  Linearization<K> lin, trial;  // at x and at the candidate (swapped on acceptance)
  Step<K> step;
  Estimate candidate;
  double lambda = lm::kInitialLambda, nu = 2.0;
};

// The information, variances and scores at the solution, as solve.cpp's Information() computes
// them from the Ceres Jacobian of the pair blocks (no normal blocks to eliminate):
// sigma^2 = 2 F / (rows - k), per part the squared corrected residuals over its rows - k.
template <int K>
void Information(const Linearization<K>& lin, const PairSet& s, SolveReport* report) {
  report->information = lin.H;
  const double rows = static_cast<double>(s.offsets.back());
  report->sigma2 = rows - K > 0 ? 2.0 * lin.cost / (rows - K) : 0.0;
  std::size_t begin = 0;
  for (const std::size_t end : s.part_end) {
    MatK<K> H = MatK<K>::Zero();
    double sum_sq = 0.0;
    for (std::size_t p = begin; p < end; ++p) {
      H += lin.blocks[p].H;
      sum_sq += lin.blocks[p].sum_sq;
    }
    const double part_dof = static_cast<double>(s.offsets[end] - s.offsets[begin]) - K;
    report->part_information.push_back(H);
    report->part_sigma2.push_back(part_dof > 0 ? sum_sq / part_dof : 0.0);
    begin = end;
  }
  const auto count = static_cast<Eigen::Index>(s.size());
  report->scores.resize(K, count);
  report->score_information.resize(K * K, count);
  for (Eigen::Index p = 0; p < count; ++p) {
    const Block<K>& b = lin.blocks[static_cast<std::size_t>(p)];
    report->scores.col(p) = b.g;
    report->score_information.col(p) = Eigen::Map<const VecK<K * K>>(b.H.data());
  }
  report->score_centroids = s.centroids;
  report->score_parts = s.part;
}

template <int K>
SolveReport Minimize(
    const PairSet& s, const SolverConfig& config, double lo, double hi, Estimate* x) {
  SolveReport report;
  Lm<K> solver(s, config, lo, hi, *x);
  solver.linearize(*x, &solver.lin);
  if (!lm::Run(&solver, x, config.max_iterations, "pair LM", &report)) return report;
  Information(solver.lin, s, &report);
  return report;
}

}  // namespace

SolveReport SolvePairs(const std::vector<SolveProblem>& parts,
                       const SolverConfig& config,
                       bool estimate_time_offset,
                       double time_offset_lo,
                       double time_offset_hi,
                       SolveState* state) {
  PairSet pairs = GatherPairs(parts);
  pairs.t_hold = state->t_motor_lidar;
  Estimate x;
  lm::FromState(*state, &x);
  SolveReport report;
  if (pairs.size() == 0) {
    report.message = "no point pairs (nothing to solve)";
  } else {
    report = estimate_time_offset ? Minimize<5>(pairs, config, time_offset_lo, time_offset_hi, &x)
                                  : Minimize<4>(pairs, config, time_offset_lo, time_offset_hi, &x);
  }
  report.residuals = pairs.offsets.back();
  std::size_t begin = 0;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    report.part_residuals.push_back(pairs.offsets[pairs.part_end[k]] - pairs.offsets[begin]);
    report.part_weight.push_back(parts[k].weight);
    begin = pairs.part_end[k];
  }
  if (report.usable) lm::ToState(x, state);
  return report;
}

}  // namespace limo
