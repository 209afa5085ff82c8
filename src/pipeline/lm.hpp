// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// The Levenberg-Marquardt pieces shared by the solvers that replace Ceres (SolveReduced in
// solve_reduced.cpp, SolvePairs in solve_pairs.cpp): Ceres' trust-region LM constants and
// damping, fixed-block parallel loops, the calibration tangent's rows, the step with the
// time-offset bound, the retraction of the calibration and one LM iteration with its loop (gain
// ratio, Nielsen's damping update).

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "limo/core/format.hpp"
#include "limo/pipeline/solve.hpp"
#include "pipeline/residuals.hpp"

namespace limo::detail::lm {

// Levenberg-Marquardt constants, as Ceres' defaults for the trust-region LM strategy.
constexpr double kInitialLambda = 1e-4;        // 1 / initial_trust_region_radius
constexpr double kMinLambda = 1e-16;           // 1 / max_trust_region_radius
constexpr double kMaxLambda = 1e32;            // 1 / min_trust_region_radius
constexpr double kMinDiagonal = 1e-6;          // min_lm_diagonal
constexpr double kMaxDiagonal = 1e32;          // max_lm_diagonal
constexpr double kMinRelativeDecrease = 1e-3;  // min_relative_decrease (gain ratio to accept)
constexpr double kStepTolerance = 1e-10;       // |h| <= tol (|x| + tol): converged
constexpr double kRoundingDecrease = 1e-15;    // predicted decrease <= this x F: converged

template <int K>
using VecK = Eigen::Matrix<double, K, 1>;
template <int K>
using MatK = Eigen::Matrix<double, K, K>;

// The Gauss-Newton sums of every block (B: a primitive's) at one estimate, and their totals H
// and g over the calibration tangent and the cost, added in block order.
template <class B, int K>
struct Linearization {
  explicit Linearization(std::size_t n) : blocks(n) {}
  std::vector<B> blocks;
  MatK<K> H;
  VecK<K> g;
  double cost = 0.0;
};

// n^T dB/dx_c: the PointJacobian columns (phi_x, phi_y, t_x, t_y[, dt]); phi_z and t_z are the
// gauges outside the tangent space.
template <int K>
VecK<K> CalibrationRow(const Eigen::Vector3d& n, const PointJacobian& J) {
  VecK<K> a;
  a(0) = n.dot(J.col(0));
  a(1) = n.dot(J.col(1));
  a(2) = n.dot(J.col(3));
  a(3) = n.dot(J.col(4));
  if constexpr (K == 5) a(4) = n.dot(J.col(6));
  return a;
}

// Runs body(begin, end) over [0, n) in fixed blocks of `grain` indices, one task each, inside
// `arena`. With every index computed into its own slot and the slots summed in index order, the
// result does not depend on the number of threads.
template <class F>
void ForEachBlock(tbb::task_arena* arena, std::size_t n, std::size_t grain, const F& body) {
  arena->execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, n, grain),
        [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); },
        tbb::simple_partitioner());
  });
}

// H + lambda diag(H), the diagonal clamped to [kMinDiagonal, kMaxDiagonal] (Ceres' LM damping).
template <class M>
M Damped(const M& H, double lambda) {
  M A = H;
  A.diagonal() += lambda * H.diagonal().cwiseMax(kMinDiagonal).cwiseMin(kMaxDiagonal);
  return A;
}

// Solves S h = rhs for the calibration step from the time offset dt. A time offset step leaving
// [lo, hi] is held at the bound and the other four parameters re-solved with it fixed (the
// constrained minimiser of the damped model along the bound).
template <int K>
bool SolveBounded(
    const MatK<K>& S, const VecK<K>& rhs, double dt, double lo, double hi, VecK<K>* h) {
  const Eigen::LDLT<MatK<K>> ldlt(S);
  if (ldlt.info() != Eigen::Success) return false;
  *h = ldlt.solve(rhs);
  if constexpr (K == 5) {
    const double wanted = dt + (*h)(4);
    const double held = std::clamp(wanted, lo, hi);
    if (held != wanted) {
      const double h_dt = held - dt;
      const Eigen::LDLT<Eigen::Matrix4d> ldlt4(S.template topLeftCorner<4, 4>());
      h->template head<4>() =
          ldlt4.solve(rhs.template head<4>() - S.template topRightCorner<4, 1>() * h_dt);
      (*h)(4) = h_dt;
    }
  }
  return h->allFinite();
}

// How far the step h moves the calibration in its 1-sigma: max_i |h_i| / sqrt(sigma2 (S^-1)_ii),
// S the (damped) information the step was solved with; infinite when S is singular.
template <int K>
double StepInSigmas(const MatK<K>& S, const VecK<K>& h, double sigma2) {
  const Eigen::LDLT<MatK<K>> ldlt(S);
  if (ldlt.info() != Eigen::Success || !(sigma2 > 0.0)) return HUGE_VAL;
  const MatK<K> inv = ldlt.solve(MatK<K>::Identity());
  double worst = 0.0;
  for (int i = 0; i < K; ++i) {
    const double sd = std::sqrt(sigma2 * inv(i, i));
    if (!(sd > 0.0) || !std::isfinite(sd)) return HUGE_VAL;
    worst = std::max(worst, std::abs(h(i)) / sd);
  }
  return worst;
}

// The calibration of E (members q, R = q as a matrix, t, dt) from the state, and back.
template <class E>
void FromState(const SolveState& state, E* x) {
  x->q = state.q_motor_lidar.normalized();
  x->R = x->q.toRotationMatrix();
  x->t = state.t_motor_lidar;
  x->dt = state.time_offset_s;
}
template <class E>
void ToState(const E& x, SolveState* state) {
  state->q_motor_lidar = x.q.normalized();
  state->t_motor_lidar = x.t;
  state->time_offset_s = x.dt;
}

// The calibration of x (+) h: R <- Exp([h0, h1, 0]) R (MotorRollPitchManifold::Plus), t_xy += h,
// dt += h clamped to [lo, hi]. E has the members q, R (q as a matrix), t and dt.
template <int K, class E>
void PlusCalibration(const E& x, const VecK<K>& h, double lo, double hi, E* out) {
  out->q = (ExpQuaternion(Eigen::Vector3d(h(0), h(1), 0.0)) * x.q).normalized();
  out->R = out->q.normalized().toRotationMatrix();
  out->t = x.t + Eigen::Vector3d(h(2), h(3), 0.0);
  out->dt = x.dt;
  if constexpr (K == 5) out->dt = std::clamp(x.dt + h(4), lo, hi);
}

// One LM iteration from *x. L holds the linearisations `lin` at x and `trial` at the candidate
// (each with its `cost`), `step` (with `norm`, `model_decrease`, the decrease of the undamped
// Gauss-Newton model, and `sigmas`, StepInSigmas), `candidate`, `lambda`, `nu`,
// `function_tolerance` and `step_sigma_tolerance` (SolverConfig), and provides
//   bool Solve(const X& x)       the damped step at lin into `step` (false: singular),
//   double XNorm(const X& x)     |x| as Ceres measures it (the step tolerance's scale),
//   void Propose(const X& x)     candidate = x (+) step, and trial linearised at it.
// Returns the reason to stop, or nullptr to go on.
template <class L, class X>
const char* Iterate(L* lm, X* x) {
  if (lm->Solve(*x)) {
    const auto& step = lm->step;
    if (step.norm <= kStepTolerance * (lm->XNorm(*x) + kStepTolerance))
      return "step below tolerance";
    if (step.model_decrease <= kRoundingDecrease * lm->lin.cost)
      return "model decrease at rounding level";
    // Only an undamped-enough step (none rejected since the last accepted) says how far the
    // minimum is.
    if (lm->step_sigma_tolerance > 0.0 && lm->nu == 2.0 && step.sigmas <= lm->step_sigma_tolerance)
      return "step below its tolerance in sigmas";
    lm->Propose(*x);
    const double decrease = lm->lin.cost - lm->trial.cost;
    const double gain = decrease / step.model_decrease;
    const bool finite = std::isfinite(lm->trial.cost);
    // As Ceres' function tolerance, |dF| <= tol F ends the solve (here a decrease is kept).
    const bool small = finite && std::abs(decrease) <= lm->function_tolerance * lm->lin.cost;
    if (finite && (gain >= kMinRelativeDecrease || (small && decrease > 0.0))) {
      std::swap(*x, lm->candidate);
      std::swap(lm->lin, lm->trial);
      const double shrink = std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * gain - 1.0, 3));
      lm->lambda = std::max(kMinLambda, lm->lambda * shrink);
      lm->nu = 2.0;
      return small ? "function tolerance reached" : nullptr;
    }
    if (small) return "function tolerance reached";
  }
  lm->lambda *= lm->nu;  // rejected (or singular): more damping
  lm->nu *= 2.0;
  return lm->lambda > kMaxLambda ? "damping exceeded its bound" : nullptr;
}

// Iterates from *x, with lm->lin already linearised at it, until Iterate stops or
// `max_iterations`; fills the report's cost_before, cost_after, iterations, iteration_costs,
// usable and message (prefixed by `name`). False (report not usable) when the start's cost is
// not finite.
template <class L, class X>
bool Run(L* lm, X* x, int max_iterations, const char* name, SolveReport* report) {
  report->cost_before = lm->lin.cost;
  if (!std::isfinite(lm->lin.cost)) {
    report->message = Format("%s: the cost at the start is not finite", name);
    return false;
  }
  const char* why = nullptr;
  int iterations = 0;
  report->iteration_costs.push_back(lm->lin.cost);
  while (!why && iterations < max_iterations) {
    ++iterations;
    why = Iterate(lm, x);
    report->iteration_costs.push_back(lm->lin.cost);
  }
  report->cost_after = lm->lin.cost;
  report->iterations = iterations;
  report->usable = true;
  report->message = Format("%s: %s after %d iterations, cost %.6g",
                           name,
                           why ? why : "maximum number of iterations reached",
                           iterations,
                           lm->lin.cost);
  return true;
}

}  // namespace limo::detail::lm
