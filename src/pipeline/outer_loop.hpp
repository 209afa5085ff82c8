// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Private to the pipeline: the outer loop of the paper (Sec. IV, stage 9) that the orchestrator
// (calibrate.cpp) runs: one pass re-assembles, re-extracts and re-solves (level.cpp), a level
// repeats passes until they converge (level.cpp), the first level runs from several starts
// (starts.cpp).

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "limo/core/config.hpp"
#include "limo/core/result.hpp"
#include "limo/pipeline/motor.hpp"
#include "limo/pipeline/preprocess.hpp"
#include "limo/pipeline/solve.hpp"

namespace limo::detail {

/// Wall time since construction.
class Clock {
 public:
  Clock() : start_(std::chrono::steady_clock::now()) {}
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

/// Wall time per stage, summed over passes, in first-use order.
class Timings {
 public:
  void Add(const std::string& name, double s) {
    if (!index_.count(name)) {
      index_[name] = list_.size();
      list_.push_back({name, 0.0});
    }
    list_[index_[name]].seconds += s;
  }
  const std::vector<StageTiming>& list() const { return list_; }

 private:
  std::map<std::string, std::size_t> index_;
  std::vector<StageTiming> list_;
};

/// A 64-bit mix of two values: the seeds of the passes' random choices.
inline std::uint64_t Mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t h = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull + (a << 6) + (a >> 2));
  h ^= h >> 31;
  return h * 0xBF58476D1CE4E5B9ull;
}

/// The solver's state of a rig, and the extrinsic of a state.
inline SolveState StateOf(const Rig& rig) {
  SolveState s;
  s.q_motor_lidar = Eigen::Quaterniond(rig.extrinsic.Rotation());
  s.t_motor_lidar = rig.extrinsic.translation;
  s.time_offset_s = rig.motor.time_offset_s;
  return s;
}
inline Extrinsic ExtrinsicOf(const SolveState& s) {
  return Extrinsic::FromRotation(s.q_motor_lidar.toRotationMatrix(), s.t_motor_lidar);
}

/// One recording as the passes see it: its motor trajectory, its prepared points (their motor
/// angles follow the time offset) and its base-frame buffer, reused by every pass (re-faulting
/// tens of MB per pass costs more than the maths).
struct RecordingWork {
  const MotorTrajectory* motor = nullptr;
  PreparedScan* prepared = nullptr;  ///< the points the passes use: *full, or &sample
  PreparedScan* full = nullptr;      ///< every prepared point of the recording
  PreparedScan sample;               ///< a coarse level's sub-sample of them (UseSample)
  std::vector<Eigen::Vector3d> p_base;
  /// Weight of its residuals in the joint solve: the pooled noise variance over its own, from
  /// the last pass (1 for a single recording, and at the start of every start).
  double weight = 1.0;
  /// Its scene cannot constrain x and y (SolveProblem::hold_translation), from the last pass.
  bool hold_translation = false;
};

/// What a joint solve learnt about its recordings from the passes so far (RecordingWork's
/// weight and hold_translation), kept with a run so that a chosen start goes on with its own.
struct JointTuning {
  std::vector<double> weight;
  std::vector<bool> hold_translation;
};

/// What every pass of a run works on: the recordings (one for a single scan), the stage
/// timings and the progress sink.
struct Workspace {
  std::vector<RecordingWork> recordings;
  Timings timings;
  LogCallback log;
  /// The motor angles of every recording looked up again at time offset `dt`.
  void UpdateMotorAngles(double dt);
  /// The passes use each recording's sub-sample of `fraction` of its points, the one a level of
  /// seed `level_seed` draws (LevelConfig::sample_fraction), copied once: a coarse level's
  /// assembly and motor-angle look-ups then touch only those points. UseFull: every point
  /// again, with its motor angles looked up at time offset `dt` (when they were not).
  void UseSample(double fraction, std::uint64_t level_seed);
  void UseFull(double dt);
  /// Every recording's weight and translation hold; Reset: as before any pass.
  JointTuning Tuning() const;
  void SetTuning(const JointTuning& t);
  void ResetTuning();
};

/// What the outer passes of one level need besides the state.
struct LevelContext {
  const CalibrationConfig* config;
  bool estimate_dt;
  double dt0, margin, yaw0;
};

/// What one recording's primitives were in a pass (its share of the PassReport's counts).
struct RecordingCounts {
  std::size_t planes = 0, selected = 0, residuals = 0;
};

/// The passes of one level (or of every level, once the finer ones are appended).
struct LevelRun {
  std::vector<PassReport> passes;
  SolveReport last_solve;
  Uncertainty last_uncertainty;              ///< of last_solve at `state`
  std::vector<RecordingCounts> last_counts;  ///< per recording, of the last pass
  JointTuning tuning;                        ///< for the next pass
  SolveState state;
  bool converged = false;
  double prepared_offset_s = 0.0;  ///< the time offset the prepared angles were looked up with
};

/// Ends a level early when it returns true for a pass's estimate.
using StopRule = std::function<bool(const Extrinsic&)>;

/// Stage 9 at level `li`: re-assemble, re-extract and re-solve from `state` until a pass
/// converges (OuterLoopConfig), the level's pass limit, or `stop`. `diagnostics` is filled by the
/// level's first pass when set. Throws kDegenerate / kNotConverged when a solve is unusable.
LevelRun RunLevel(std::size_t li,
                  const LevelConfig& level,
                  SolveState state,
                  const LevelContext& lc,
                  Workspace* ws,
                  Diagnostics* diagnostics = nullptr,
                  const StopRule& stop = {});

/// The initial guess and StartsConfig::count - 1 guesses displaced from it.
std::vector<SolveState> StartStates(const SolveState& initial, const StartsConfig& c);

/// Two ends agree when roll, pitch, x and y (those `compared`) are within the tolerances.
bool Agree(const Extrinsic& a,
           const Extrinsic& b,
           const StartsConfig& c,
           const std::array<bool, 4>& compared = {true, true, true, true});

/// Groups the starts' ends: the start agreeing with the most others wins; in a tie the initial
/// guess, else the lower cost per residual; chosen = -1 when every start failed.
StartsReport GroupStarts(const std::vector<SolveState>& begins,
                         const std::vector<LevelRun>& runs,
                         const std::vector<bool>& ok,
                         const StartsConfig& c);

}  // namespace limo::detail
