// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The point-to-plane solve without Ceres (SolveReduced, limo/solve.hpp).
//
// Cost: exactly the one detail::PointToPlaneResidual gives the Ceres path. For every selected
// primitive p with unit normal n_p and member points j,
//   b_j = TransformPoint(obs_j; R, t, dt - dt_ref),  c_p = mean_j b_j,  e_j = n_p . (b_j - c_p),
//   F = sum_p sum_j 1/2 w_p rho(e_j^2),  rho(s) = s (s <= h^2), 2 h sqrt(s) - h^2 (otherwise),
// with w_p the planarity weight. As in PointToPlaneResidual every point is one "sqrt-loss" row
//   r_j = sqrt(w_p) sign(e_j) sqrt(rho(e_j^2)),   dr_j/de_j = sqrt(w_p) * s_j,
// s_j = 1 inside the Huber core and h / sqrt(rho) outside, so F = 1/2 sum r_j^2 and the
// Gauss-Newton model J^T J is the one Ceres builds.
//
// Unknowns: the calibration tangent x_c = (phi_x, phi_y, t_x, t_y[, dt]) (k = 4 or 5; roll/pitch
// as a left perturbation R <- Exp([phi_x, phi_y, 0]) R, see MotorRollPitchManifold) and, per
// primitive, a step (a, b) of its normal in the tangent plane spanned by an orthonormal {u, v}
// perpendicular to n_p (retraction n <- normalize(n + a u + b v)). The rows of point j are
//   d r_j / d x_c = sqrt(w_p) s_j (n_p^T dB_j/dx_c - mean_i n_p^T dB_i/dx_c)   (c_p moves),
//   d r_j / d(a, b) = sqrt(w_p) s_j (u . (b_j - c_p), v . (b_j - c_p)).
// J^T J is an arrow matrix: a 2x2 block H_nn,p per normal, its 2xk coupling H_nc,p and the dense
// k x k H_cc. Every LM step (damping D = lambda diag(H), diagonal clamped as in Ceres) eliminates
// the normals by their Schur complements,
//   S = H_cc + D_c - sum_p H_nc,p^T A_p^-1 H_nc,p,       A_p = H_nn,p + D_n,p,
//   S h_c = -g_c + sum_p H_nc,p^T A_p^-1 g_n,p,           h_n,p = -A_p^-1 (g_n,p + H_nc,p h_c),
// the same linear algebra as Ceres' DENSE_SCHUR, but the rows of each primitive are reduced to
// its blocks as they are computed: no Jacobian is stored and nothing is allocated per iteration.
//
// Determinism: every primitive's blocks are computed serially by one task into its own slot and
// summed in primitive order, so the result does not depend on the number of threads.

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "limo/core/format.hpp"
#include "limo/core/units.hpp"
#include "limo/pipeline/solve.hpp"
#include "pipeline/lm.hpp"
#include "pipeline/residuals.hpp"

namespace limo {

namespace {

using detail::Observe;
using detail::PointJacobian;
using detail::PointObservation;

constexpr std::size_t kGrain = 8;  // primitives per parallel task (fixed blocks)

// The shared LM pieces (lm.hpp).
using detail::lm::CalibrationRow;
using detail::lm::Damped;
using detail::lm::ForEachBlock;
using detail::lm::FromState;
using detail::lm::kInitialLambda;
using detail::lm::MatK;
using detail::lm::PlusCalibration;
using detail::lm::Run;
using detail::lm::SolveBounded;
using detail::lm::StepInSigmas;
using detail::lm::ToState;
using detail::lm::VecK;

// The x-independent data: the members of every primitive, one contiguous run each.
struct Members {
  std::vector<PointObservation> obs;
  std::vector<std::size_t> offsets{0};   // primitive i owns obs[offsets[i], offsets[i + 1])
  std::vector<double> weights;           // w_p
  std::vector<Eigen::Vector3d> normals;  // the starting normals (unit)
  std::vector<double> dt_ref;            // per primitive: the offset its angles were looked up with
  std::vector<char> hold;                // per primitive: its part holds the translation
  Eigen::Vector3d t_hold = Eigen::Vector3d::Zero();  // the translation such parts see
  std::vector<std::size_t> part_end{};  // part k owns primitives [part_end[k-1], part_end[k])
  // Motor-angle bins of the scores (SolverConfig::score_bin_deg > 0): primitive i's bins are the
  // entries [bin_offsets[i], bin_offsets[i + 1]) (in the order its members first enter them), each
  // of bin bin_of[e]; member k adds to its primitive's entry bin_offsets[i] + bin_slot[k].
  std::vector<std::uint32_t> bin_slot;
  std::vector<std::size_t> bin_offsets{0};
  std::vector<std::int64_t> bin_of;
  std::size_t max_points = 0;
  std::size_t size() const { return weights.size(); }
};

// The estimate: calibration and one unit normal per primitive.
struct Estimate {
  Eigen::Quaterniond q;
  Eigen::Matrix3d R;  // q as a matrix, as PointToPlaneResidual unpacks it
  Eigen::Vector3d t;
  double dt = 0.0;
  std::vector<Eigen::Vector3d> normals;
};

// Gauss-Newton blocks of one primitive at the estimate (undamped).
template <int K>
struct Block {
  Eigen::Matrix2d H_nn;
  Eigen::Matrix<double, 2, K> H_nc;
  MatK<K> H_cc;
  Eigen::Vector2d g_n;
  VecK<K> g_c;
  Eigen::Vector3d u, v;      // the tangent basis of the normal the rows were taken in
  Eigen::Vector3d centroid;  // c_p, base frame
  double cost = 0.0;         // 1/2 sum_j r_j^2
};

// One primitive's score over its points in one motor-angle bin: J_c^T r, J_n^T r.
template <int K>
struct BinSum {
  VecK<K> g_c = VecK<K>::Zero();
  Eigen::Vector2d g_n = Eigen::Vector2d::Zero();
};

// All blocks plus their fixed-order sums, and the primitives' scores per motor-angle bin.
template <int K>
struct Linearization : detail::lm::Linearization<Block<K>, K> {
  Linearization(std::size_t n, std::size_t bin_entries)
      : detail::lm::Linearization<Block<K>, K>(n), bins(bin_entries) {}
  std::vector<BinSum<K>> bins;  // per Members bin entry: its points' share of the score
};

// Per-thread rows of the primitive being linearised (sized once for the largest).
template <int K>
struct Scratch {
  explicit Scratch(std::size_t n) : b(n), a(n) {}
  std::vector<Eigen::Vector3d> b;  // base-frame points
  std::vector<VecK<K>> a;          // n^T dB/dx_c
};

struct Context {
  double huber_m = 0.0;
  double dt_lo = 0.0, dt_hi = 0.0;
};

// The primitives with at least one member, part after part, each in the order of its selected.
Members GatherMembers(const std::vector<SolveProblem>& parts, double bin_rad) {
  Members m;
  std::vector<std::uint32_t> first;  // per primitive: its first member in its neighbourhoods
  std::vector<std::size_t> part_of;  // per primitive: its part
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const SolveProblem& sp = parts[k];
    if (sp.scan && sp.planes && sp.neighborhoods && sp.selected) {
      const Neighborhoods& nb = *sp.neighborhoods;
      for (const std::uint32_t p : *sp.selected) {
        const Plane& plane = (*sp.planes)[p];
        const std::size_t count = nb.count(plane.neighborhood);
        if (count == 0) continue;
        first.push_back(nb.offsets[plane.neighborhood]);
        part_of.push_back(k);
        m.offsets.push_back(m.offsets.back() + count);
        m.weights.push_back((sp.planarity_weights ? plane.planarity : 1.0) * sp.weight);
        m.normals.push_back(plane.normal.normalized());
        m.dt_ref.push_back(sp.scan->time_offset_s);
        m.hold.push_back(sp.hold_translation ? 1 : 0);
        m.max_points = std::max(m.max_points, count);
      }
    }
    m.part_end.push_back(m.size());
  }
  m.obs.resize(m.offsets.back());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m.size(), 16), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const SolveProblem& sp = parts[part_of[i]];
      for (std::size_t k = m.offsets[i]; k < m.offsets[i + 1]; ++k)
        m.obs[k] = Observe(*sp.scan, sp.neighborhoods->index[first[i] + (k - m.offsets[i])]);
    }
  });
  if (bin_rad > 0.0) {
    m.bin_slot.resize(m.obs.size());
    std::vector<std::int64_t> bins;  // of the primitive at hand
    for (std::size_t i = 0; i < m.size(); ++i) {
      bins.clear();
      for (std::size_t k = m.offsets[i]; k < m.offsets[i + 1]; ++k) {
        const auto bin = static_cast<std::int64_t>(std::floor(m.obs[k].theta / bin_rad));
        auto it = std::find(bins.begin(), bins.end(), bin);
        if (it == bins.end()) it = bins.insert(bins.end(), bin);
        m.bin_slot[k] = static_cast<std::uint32_t>(it - bins.begin());
      }
      m.bin_of.insert(m.bin_of.end(), bins.begin(), bins.end());
      m.bin_offsets.push_back(m.bin_of.size());
    }
  }
  return m;
}

// An orthonormal basis {u, v} of the plane perpendicular to the unit vector n.
std::pair<Eigen::Vector3d, Eigen::Vector3d> TangentBasis(const Eigen::Vector3d& n) {
  Eigen::Index axis = 0;
  n.cwiseAbs().minCoeff(&axis);
  const Eigen::Vector3d u = n.cross(Eigen::Vector3d::Unit(axis)).normalized();
  return {u, n.cross(u)};
}

// The robust rows of one primitive (see the file comment), reduced to its blocks.
template <int K>
void LinearizePrimitive(const PointObservation* obs,
                        std::size_t count,
                        double weight,
                        const Eigen::Vector3d& n,
                        double dt_ref,
                        const Eigen::Vector3d* t_hold,
                        const Estimate& x,
                        const Context& ctx,
                        Scratch<K>* s,
                        Block<K>* out,
                        const std::uint32_t* bin_slot,
                        BinSum<K>* bins,
                        std::size_t bin_count) {
  std::fill(bins, bins + bin_count, BinSum<K>{});
  // Pass 1: base-frame points and calibration rows, and their means (the centroid moves).
  const double ddt = x.dt - dt_ref;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  VecK<K> a_mean = VecK<K>::Zero();
  PointJacobian J;
  const Eigen::Vector3d& t = t_hold ? *t_hold : x.t;
  for (std::size_t j = 0; j < count; ++j) {
    s->b[j] = detail::TransformPoint(obs[j], x.R, t, ddt, &J);
    s->a[j] = CalibrationRow<K>(n, J);
    if (t_hold) s->a[j].template segment<2>(2).setZero();  // x and y held: no column
    c += s->b[j];
    a_mean += s->a[j];
  }
  c /= static_cast<double>(count);
  a_mean /= static_cast<double>(count);
  // Pass 2: residual r_j and rows sqrt(w) s_j (a_j - a_mean) and sqrt(w) s_j (u.d_j, v.d_j).
  const auto [u, v] = TangentBasis(n);
  const double sw = std::sqrt(weight), h = ctx.huber_m;
  Eigen::Matrix2d H_nn = Eigen::Matrix2d::Zero();
  Eigen::Matrix<double, 2, K> H_nc = Eigen::Matrix<double, 2, K>::Zero();
  MatK<K> H_cc = MatK<K>::Zero();
  Eigen::Vector2d g_n = Eigen::Vector2d::Zero();
  VecK<K> g_c = VecK<K>::Zero();
  double sum_sq = 0.0;
  for (std::size_t j = 0; j < count; ++j) {
    const Eigen::Vector3d d = s->b[j] - c;
    const double e = n.dot(d);
    double value = e, scale = 1.0;  // sqrt-loss Huber, as PointToPlaneResidual
    if (std::abs(e) > h) {
      const double rho = 2.0 * h * std::abs(e) - h * h;
      value = std::copysign(std::sqrt(rho), e);
      scale = h / std::sqrt(rho);
    }
    const double r = sw * value, f = sw * scale;
    const Eigen::Vector2d jn(f * u.dot(d), f * v.dot(d));
    const VecK<K> jc = f * (s->a[j] - a_mean);
    H_nn.noalias() += jn * jn.transpose();
    H_nc.noalias() += jn * jc.transpose();
    H_cc.noalias() += jc * jc.transpose();
    g_n += r * jn;
    g_c += r * jc;
    sum_sq += r * r;
    if (bin_slot) {  // this point's share of its motor-angle bin's score
      BinSum<K>& b = bins[bin_slot[j]];
      b.g_c += r * jc;
      b.g_n += r * jn;
    }
  }
  *out = Block<K>{H_nn, H_nc, H_cc, g_n, g_c, u, v, c, 0.5 * sum_sq};
}

// Linearises every primitive in parallel (fixed blocks of primitives, one slot each) and sums
// the calibration blocks and costs in primitive order.
template <int K>
class Linearizer {
 public:
  Linearizer(const Members& m, const Context& ctx, int threads)
      : m_(m),
        ctx_(ctx),
        arena_(threads > 0 ? threads : tbb::task_arena::automatic),
        scratch_([n = m.max_points] { return Scratch<K>(n); }) {}

  // Every primitive's blocks (and, with Members' bins, its score per motor-angle bin).
  void operator()(const Estimate& x, Linearization<K>* lin) {
    Run(x, lin);
    Sum(lin);
  }

 private:
  void Run(const Estimate& x, Linearization<K>* lin) {
    const bool binned = !m_.bin_slot.empty();
    ForEachBlock(&arena_, m_.size(), kGrain, [&](std::size_t first, std::size_t last) {
      Scratch<K>& s = scratch_.local();
      for (std::size_t p = first; p != last; ++p) {
        const std::size_t begin = m_.offsets[p];
        LinearizePrimitive<K>(m_.obs.data() + begin,
                              m_.offsets[p + 1] - begin,
                              m_.weights[p],
                              x.normals[p],
                              m_.dt_ref[p],
                              m_.hold[p] ? &m_.t_hold : nullptr,
                              x,
                              ctx_,
                              &s,
                              &lin->blocks[p],
                              binned ? m_.bin_slot.data() + begin : nullptr,
                              lin->bins.data() + m_.bin_offsets[binned ? p : 0],
                              binned ? m_.bin_offsets[p + 1] - m_.bin_offsets[p] : 0);
      }
    });
  }

  void Sum(Linearization<K>* lin) const {
    lin->H.setZero();
    lin->g.setZero();
    lin->cost = 0.0;
    for (const Block<K>& b : lin->blocks) {
      lin->H += b.H_cc;
      lin->g += b.g_c;
      lin->cost += b.cost;
    }
  }

  const Members& m_;
  const Context ctx_;
  tbb::task_arena arena_;
  tbb::enumerable_thread_specific<Scratch<K>> scratch_;
};

// One LM step in tangent coordinates, with the buffers it is computed in.
template <int K>
struct Step {
  explicit Step(std::size_t n) : A_inv(n), h_n(n) {}
  std::vector<Eigen::Matrix2d> A_inv;  // (H_nn + D_n)^-1 per primitive
  std::vector<Eigen::Vector2d> h_n;
  VecK<K> h_c;
  double model_decrease = 0.0;  // L(0) - L(h) of the undamped Gauss-Newton model
  double norm = 0.0;
  double sigmas = 0.0;  // lm::StepInSigmas (with sigma2 > 0)
};

// Eliminates every normal: S = A_cc - sum H_nc^T A^-1 H_nc, rhs = -g_c + sum H_nc^T A^-1 g_n.
template <int K>
bool ReduceNormals(
    const Linearization<K>& lin, double lambda, Step<K>* step, MatK<K>* S, VecK<K>* rhs) {
  *S = Damped(lin.H, lambda);
  *rhs = -lin.g;
  for (std::size_t p = 0; p < lin.blocks.size(); ++p) {
    const Block<K>& b = lin.blocks[p];
    const Eigen::Matrix2d A = Damped(b.H_nn, lambda);
    const double det = A.determinant();
    if (!(det > 0.0) || !std::isfinite(det)) return false;
    step->A_inv[p] = A.inverse();
    const Eigen::Matrix<double, K, 2> W = b.H_nc.transpose() * step->A_inv[p];
    S->noalias() -= W * b.H_nc;
    rhs->noalias() += W * b.g_n;
  }
  return true;
}

// h_n,p = -A_p^-1 (g_n,p + H_nc,p h_c), and the model decrease -(g^T h + 1/2 h^T H h).
template <int K>
void BackSubstitute(const Linearization<K>& lin, Step<K>* step) {
  const VecK<K>& hc = step->h_c;
  double gh = lin.g.dot(hc);
  double hHh = hc.dot(lin.H * hc);
  double sq = hc.squaredNorm();
  for (std::size_t p = 0; p < lin.blocks.size(); ++p) {
    const Block<K>& b = lin.blocks[p];
    const Eigen::Vector2d coupling = b.H_nc * hc;
    const Eigen::Vector2d hn = -(step->A_inv[p] * (b.g_n + coupling));
    step->h_n[p] = hn;
    gh += b.g_n.dot(hn);
    hHh += hn.dot(b.H_nn * hn) + 2.0 * hn.dot(coupling);
    sq += hn.squaredNorm();
  }
  step->model_decrease = -(gh + 0.5 * hHh);
  step->norm = std::sqrt(sq);
}

template <int K>
bool ComputeStep(const Linearization<K>& lin,
                 double lambda,
                 const Estimate& x,
                 const Context& ctx,
                 double sigma2,
                 Step<K>* step) {
  MatK<K> S;
  VecK<K> rhs;
  if (!ReduceNormals(lin, lambda, step, &S, &rhs)) return false;
  if (!SolveBounded<K>(S, rhs, x.dt, ctx.dt_lo, ctx.dt_hi, &step->h_c)) return false;
  step->sigmas = sigma2 > 0.0 ? StepInSigmas<K>(S, step->h_c, sigma2) : HUGE_VAL;
  BackSubstitute(lin, step);
  return std::isfinite(step->model_decrease) && std::isfinite(step->norm);
}

// x (+) h: R <- Exp([h0, h1, 0]) R (MotorRollPitchManifold::Plus), t_xy += h, dt += h clamped,
// n <- normalize(n + a u + b v) in the basis the rows were taken in.
template <int K>
void ApplyStep(const Estimate& x,
               const Linearization<K>& lin,
               const Step<K>& step,
               const Context& ctx,
               Estimate* out) {
  PlusCalibration<K>(x, step.h_c, ctx.dt_lo, ctx.dt_hi, out);
  for (std::size_t p = 0; p < x.normals.size(); ++p) {
    const Block<K>& b = lin.blocks[p];
    out->normals[p] = (x.normals[p] + step.h_n[p](0) * b.u + step.h_n[p](1) * b.v).normalized();
  }
}

// Ambient norm of x as Ceres measures it (unit quaternion, t, dt, unit normals).
template <int K>
double Norm(const Estimate& x) {
  const double dt2 = K == 5 ? x.dt * x.dt : 0.0;
  return std::sqrt(1.0 + x.t.squaredNorm() + dt2 + static_cast<double>(x.normals.size()));
}

// Schur-reduced Gauss-Newton information of x_c (as solve.cpp's Information() computes from the
// Ceres Jacobian) and sigma^2 = 2 F / (rows - cols), cols = k + 2 primitives.
// Per part the same over its own primitives (the parts' information matrices sum to H).
template <int K>
void Information(const Linearization<K>& lin, const Members& m, SolveReport* report) {
  const auto reduced = [&](const Block<K>& b) -> MatK<K> {
    return b.H_nn.determinant() > 1e-300 ? MatK<K>(b.H_nc.transpose() * b.H_nn.inverse() * b.H_nc)
                                         : MatK<K>::Zero();
  };
  MatK<K> H = lin.H;
  for (const Block<K>& b : lin.blocks)
    if (b.H_nn.determinant() > 1e-300)
      H.noalias() -= b.H_nc.transpose() * b.H_nn.inverse() * b.H_nc;
  report->information = H;
  const std::size_t rows = m.obs.size();
  const double dof = static_cast<double>(rows) - static_cast<double>(K + 2 * lin.blocks.size());
  report->sigma2 = dof > 0 ? 2.0 * lin.cost / dof : 0.0;
  std::size_t begin = 0;
  for (const std::size_t end : m.part_end) {
    MatK<K> H_part = MatK<K>::Zero();
    double cost = 0.0;
    for (std::size_t p = begin; p < end; ++p) {
      H_part += lin.blocks[p].H_cc - reduced(lin.blocks[p]);
      cost += lin.blocks[p].cost;
    }
    const std::size_t part_rows = m.offsets[end] - m.offsets[begin];
    const double part_dof =
        static_cast<double>(part_rows) - static_cast<double>(K + 2 * (end - begin));
    report->part_information.push_back(H_part);
    report->part_sigma2.push_back(part_dof > 0 ? 2.0 * cost / part_dof : 0.0);
    report->part_residuals.push_back(part_rows);
    begin = end;
  }
  // Scores: g_c,p - H_nc,p^T H_nn,p^-1 g_n,p (the gradient with the normal profiled out).
  report->scores.resize(K, static_cast<Eigen::Index>(lin.blocks.size()));
  report->score_information.resize(K * K, static_cast<Eigen::Index>(lin.blocks.size()));
  report->score_centroids.reserve(lin.blocks.size());
  report->score_parts.reserve(lin.blocks.size());
  std::uint32_t part = 0;
  for (std::size_t p = 0; p < lin.blocks.size(); ++p) {
    const Block<K>& b = lin.blocks[p];
    while (part + 1 < m.part_end.size() && p >= m.part_end[part]) ++part;
    VecK<K> score = b.g_c;
    if (b.H_nn.determinant() > 1e-300) score -= b.H_nc.transpose() * (b.H_nn.inverse() * b.g_n);
    report->scores.col(static_cast<Eigen::Index>(p)) = score;
    const MatK<K> H_p = b.H_cc - reduced(b);
    report->score_information.col(static_cast<Eigen::Index>(p)) =
        Eigen::Map<const VecK<K * K>>(H_p.data());
    report->score_centroids.push_back(b.centroid);
    report->score_parts.push_back(part);
  }
  // The same per motor-angle bin of each primitive (its bins' scores sum to its score).
  if (m.bin_slot.empty()) return;
  const std::size_t entries = m.bin_of.size();
  report->bin_scores.resize(K, static_cast<Eigen::Index>(entries));
  report->bin_index = m.bin_of;
  report->bin_primitive.reserve(entries);
  for (std::size_t p = 0; p < lin.blocks.size(); ++p) {
    const Block<K>& b = lin.blocks[p];
    const bool profile = b.H_nn.determinant() > 1e-300;
    const Eigen::Matrix<double, K, 2> W =
        profile ? Eigen::Matrix<double, K, 2>(b.H_nc.transpose() * b.H_nn.inverse())
                : Eigen::Matrix<double, K, 2>::Zero();
    for (std::size_t e = m.bin_offsets[p]; e < m.bin_offsets[p + 1]; ++e) {
      report->bin_scores.col(static_cast<Eigen::Index>(e)) = lin.bins[e].g_c - W * lin.bins[e].g_n;
      report->bin_primitive.push_back(static_cast<std::uint32_t>(p));
    }
  }
}

// The Levenberg-Marquardt state: linearisations at x and at the candidate, the step buffers.
template <int K>
struct Lm {
  Lm(const Members& m, const Context& c, const SolverConfig& sc, const Estimate& x)
      : ctx(c),
        function_tolerance(sc.function_tolerance),
        step_sigma_tolerance(sc.step_sigma_tolerance),
        dof(static_cast<double>(m.obs.size()) - static_cast<double>(K + 2 * m.size())),
        linearize(m, c, sc.threads),
        lin(m.size(), m.bin_of.size()),
        trial(m.size(), m.bin_of.size()),
        step(m.size()),
        candidate(x) {}
  const Context ctx;
  const double function_tolerance;
  const double step_sigma_tolerance;
  const double dof;  // rows - columns (calibration and two per normal): sigma^2 = 2 F / dof
  Linearizer<K> linearize;
  Linearization<K> lin, trial;  // at x and at the candidate (swapped on acceptance)
  Step<K> step;
  Estimate candidate;
  double lambda = kInitialLambda, nu = 2.0;
  // The hooks of lm::Iterate.
  bool Solve(const Estimate& x) {
    const double sigma2 = step_sigma_tolerance > 0.0 && dof > 0.0 ? 2.0 * lin.cost / dof : 0.0;
    return ComputeStep(lin, lambda, x, ctx, sigma2, &step);
  }
  double XNorm(const Estimate& x) const { return Norm<K>(x); }
  void Propose(const Estimate& x) {
    ApplyStep(x, lin, step, ctx, &candidate);
    linearize(candidate, &trial);
  }
};

// Levenberg-Marquardt on the reduced system from *x; the report as Solve's.
template <int K>
SolveReport Minimize(const Members& m,
                     const Context& ctx,
                     const SolverConfig& config,
                     Estimate* x) {
  SolveReport report;
  report.residuals = m.obs.size();
  Lm<K> lm(m, ctx, config, *x);
  lm.linearize(*x, &lm.lin);
  if (!Run(&lm, x, config.max_iterations, "reduced LM", &report)) return report;
  Information(lm.lin, m, &report);  // lin is at *x
  return report;
}

}  // namespace

SolveReport SolveReduced(const SolveProblem& problem,
                         const SolverConfig& config,
                         bool estimate_time_offset,
                         double time_offset_lo,
                         double time_offset_hi,
                         SolveState* state) {
  return SolveReduced(std::vector<SolveProblem>{problem},
                      config,
                      estimate_time_offset,
                      time_offset_lo,
                      time_offset_hi,
                      state);
}

SolveReport SolveReduced(const std::vector<SolveProblem>& parts,
                         const SolverConfig& config,
                         bool estimate_time_offset,
                         double time_offset_lo,
                         double time_offset_hi,
                         SolveState* state) {
  Members members = GatherMembers(parts, DegToRad(config.score_bin_deg));
  members.t_hold = state->t_motor_lidar;
  if (members.size() == 0) {
    SolveReport report;
    report.message = "no primitives with points (nothing to solve)";
    return report;
  }
  const Context ctx{config.huber_m, time_offset_lo, time_offset_hi};
  Estimate x;
  FromState(*state, &x);
  x.normals = members.normals;
  SolveReport report = estimate_time_offset ? Minimize<5>(members, ctx, config, &x)
                                            : Minimize<4>(members, ctx, config, &x);
  for (const SolveProblem& sp : parts) report.part_weight.push_back(sp.weight);
  if (report.usable) ToState(x, state);
  return report;
}

}  // namespace limo
