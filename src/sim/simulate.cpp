// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Simulate(): a Livox Mid-360 on a spinning motor in a seeded scene. Motor truth, encoder stream,
// mount truth and vibration, noise, and the firing loop (parallel over blocks of firings).

#include "limo/sim/simulate.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "limo/core/data_files.hpp"
#include "limo/core/enum_names.hpp"
#include "limo/core/error.hpp"
#include "limo/core/problems.hpp"
#include "limo/core/units.hpp"
#include "sim/internal.hpp"

namespace limo {
namespace {

constexpr std::pair<const char*, SceneKind> kSceneNames[] = {
    {"room", SceneKind::kRoom},
    {"trees", SceneKind::kTrees},
    {"pipes", SceneKind::kPipes},
    {"real", SceneKind::kReal},
    {"floor", SceneKind::kFloor},
    {"corridor", SceneKind::kCorridor},
};

constexpr std::uint64_t kFiringsPerBlock = 4096;   ///< firings per deterministic work unit
constexpr double kInitialReturnRatio = 1.0;        ///< first batch: as if every firing returned
constexpr double kBatchSafety = 1.05;              ///< over-provisioning of each batch
constexpr std::uint64_t kGiveUpFirings = 2000000;  ///< fire at least this many before giving up
constexpr double kMinReturnRatio = 1e-3;           ///< below this, the scene is empty
constexpr double kMinReportedRangeM = 1e-3;        ///< [m] noisy ranges are clamped to this

constexpr double kEncoderMarginS = 0.2;      ///< [s] encoder coverage beyond the scan
constexpr double kMaxJitterFraction = 0.25;  ///< jitter cap, as a fraction of the period
constexpr int kVibrationTones = 3;           ///< sinusoids per vibrating degree of freedom
constexpr double kVibrationMinHz = 20.0, kVibrationMaxHz = 80.0;
constexpr double kMaxAngleOffsetDeg = 45.0;  ///< sanity bound of max_angle_offset_deg

constexpr float kMaxIntensity = 255.0f;
constexpr double kDiffuseShare = 0.75;  ///< share of intensity that follows cos(incidence)
constexpr float kOutlierIntensity = 5.0f;
constexpr int kMaxPeople = 100;
constexpr double kMinRoomSideM = 6.0;    ///< [m] room length/width: sensor clearance, a doorway
constexpr double kMinRoomHeightM = 2.5;  ///< [m] room height: a doorway
constexpr double kMinRoughCos = 0.25;    ///< |cos(incidence)| floor of the roughness' range change

// ---------------------------------------------------------------------------------------------
// Config validation.
// ---------------------------------------------------------------------------------------------

bool NonNegative(double v) { return std::isfinite(v) && v >= 0.0; }
bool Positive(double v) { return std::isfinite(v) && v > 0.0; }

void ValidateSensor(const SimulationConfig& c, Problems* p) {
  p->Check(c.num_points >= 1, "num_points must be >= 1");
  p->Check(Positive(c.point_rate_hz), "point_rate_hz must be > 0");
  p->Check(std::isfinite(c.replay_azimuth_step_deg), "replay_azimuth_step_deg must be finite");
  p->Check(NonNegative(c.range_noise_m), "range_noise_m must be >= 0");
  p->Check(NonNegative(c.angular_noise_deg), "angular_noise_deg must be >= 0");
  p->Check(NonNegative(c.outlier_fraction) && c.outlier_fraction <= 1.0,
           "outlier_fraction must be in [0, 1]");
  p->Check(NonNegative(c.min_range_m), "min_range_m must be >= 0");
  p->Check(std::isfinite(c.max_range_m) && c.max_range_m > c.min_range_m,
           "max_range_m must exceed min_range_m");
  p->Check(std::isfinite(c.start_time_s), "start_time_s must be finite");
  p->Check(NonNegative(c.dust_fraction) && NonNegative(c.multipath_fraction) &&
               c.dust_fraction + c.multipath_fraction <= 1.0,
           "dust_fraction and multipath_fraction must be >= 0 with a sum <= 1");
  p->Check(c.people >= 0 && c.people <= kMaxPeople, "people must be in [0, 100]");
  p->Check(NonNegative(c.surface_roughness_m), "surface_roughness_m must be >= 0");
  p->Check(Positive(c.surface_roughness_length_m), "surface_roughness_length_m must be > 0");
  if (c.scene == SceneKind::kRoom) {
    const auto range_ok = [](double lo, double hi, double least) {
      return std::isfinite(lo) && std::isfinite(hi) && lo >= least && hi >= lo;
    };
    p->Check(range_ok(c.room_length_min_m, c.room_length_max_m, kMinRoomSideM),
             "room_length_min_m/max_m must satisfy 6 <= min <= max");
    p->Check(range_ok(c.room_width_min_m, c.room_width_max_m, kMinRoomSideM),
             "room_width_min_m/max_m must satisfy 6 <= min <= max");
    p->Check(range_ok(c.room_height_min_m, c.room_height_max_m, kMinRoomHeightM),
             "room_height_min_m/max_m must satisfy 2.5 <= min <= max");
    p->Check(NonNegative(c.room_sensor_offset_fraction) && c.room_sensor_offset_fraction <= 1.0,
             "room_sensor_offset_fraction must be in [0, 1]");
  }
  if (c.scene == SceneKind::kReal) {
    p->Check(!c.real_scan_path.empty(), "scene 'real' needs real_scan_path");
    p->Check(NonNegative(c.real_min_range_m), "real_min_range_m must be >= 0");
    p->Check(Positive(c.real_voxel_m), "real_voxel_m must be > 0");
    p->Check(Positive(c.real_surfel_radius_factor), "real_surfel_radius_factor must be > 0");
  }
}

void ValidateMotor(const SimulationConfig& c, Problems* p) {
  p->Check(std::isfinite(c.motor_speed_rad_s), "motor_speed_rad_s must be finite");
  p->Check(NonNegative(c.speed_ripple) && c.speed_ripple < 1.0, "speed_ripple must be in [0, 1)");
  p->Check(NonNegative(c.speed_ripple_hz) && (c.speed_ripple == 0.0 || c.speed_ripple_hz > 0.0),
           "speed_ripple_hz must be >= 0 (> 0 with a ripple)");
  p->Check(Positive(c.encoder_rate_hz), "encoder_rate_hz must be > 0");
  p->Check(NonNegative(c.encoder_jitter_s), "encoder_jitter_s must be >= 0");
  p->Check(c.encoder_counts_per_rev >= 0, "encoder_counts_per_rev must be >= 0 (0: none)");
  p->Check(std::isfinite(c.encoder_time_offset_s), "encoder_time_offset_s must be finite");
  p->Check(c.motor.sign == 1 || c.motor.sign == -1, "motor.sign must be +1 or -1");
  p->Check(std::isfinite(c.motor.offset_rad), "motor.offset_rad must be finite");
  p->Check(c.motor.counts_per_rev >= 0, "motor.counts_per_rev must be >= 0");
  p->Check(c.motor.units != AngleUnits::kCounts || c.motor.counts_per_rev > 0 ||
               c.encoder_counts_per_rev > 0,
           "motor.units = counts needs motor.counts_per_rev or encoder_counts_per_rev > 0");
}

void ValidateMount(const SimulationConfig& c, Problems* p) {
  const Extrinsic& n = c.nominal;
  p->Check(std::isfinite(n.roll_rad) && std::isfinite(n.pitch_rad) && std::isfinite(n.yaw_rad) &&
               n.translation.allFinite(),
           "nominal extrinsic must be finite");
  p->Check(NonNegative(c.max_angle_offset_deg) && c.max_angle_offset_deg <= kMaxAngleOffsetDeg,
           "max_angle_offset_deg must be in [0, 45]");
  p->Check(NonNegative(c.max_translation_offset_m), "max_translation_offset_m must be >= 0");
  p->Check(NonNegative(c.min_angle_offset_deg) && c.min_angle_offset_deg <= c.max_angle_offset_deg,
           "min_angle_offset_deg must be in [0, max_angle_offset_deg]");
  p->Check(NonNegative(c.min_translation_offset_m) &&
               c.min_translation_offset_m <= c.max_translation_offset_m,
           "min_translation_offset_m must be in [0, max_translation_offset_m]");
  p->Check(NonNegative(c.vibration_deg), "vibration_deg must be >= 0");
  p->Check(NonNegative(c.vibration_m), "vibration_m must be >= 0");
}

void Validate(const SimulationConfig& c) {
  Problems p("simulation configuration");
  ValidateSensor(c, &p);
  ValidateMotor(c, &p);
  ValidateMount(c, &p);
  p.ThrowIfAny();
}

// ---------------------------------------------------------------------------------------------
// Motor truth, encoder, mount truth and vibration.
// ---------------------------------------------------------------------------------------------

/// @brief True motor angle: theta0 + integral of w (1 + a sin(2 pi f s + phase)) ds.
class MotorTruth {
 public:
  explicit MotorTruth(const SimulationConfig& c)
      : speed_(c.motor_speed_rad_s), ripple_(c.speed_ripple) {
    detail::Rng rng(detail::DeriveSeed(c.seed, detail::Stream::kMotor));
    theta0_ = rng.Uniform(0.0, kTwoPi);
    phase_ = rng.Uniform(0.0, kTwoPi);
    omega_ = kTwoPi * c.speed_ripple_hz;
  }
  /// @brief [rad] true angle at time s [s] after the first firing.
  double Theta(double s) const {
    double theta = theta0_ + speed_ * s;
    if (ripple_ > 0.0 && omega_ > 0.0)
      theta += speed_ * ripple_ / omega_ * (std::cos(phase_) - std::cos(omega_ * s + phase_));
    return theta;
  }

 private:
  double speed_, ripple_, theta0_ = 0.0, phase_ = 0.0, omega_ = 0.0;
};

/// @brief The rig's motor model as recorded (counts_per_rev defaulted, time offset = truth).
MotorModel EffectiveMotor(const SimulationConfig& c) {
  MotorModel m = c.motor;
  if (m.units == AngleUnits::kCounts && m.counts_per_rev == 0)
    m.counts_per_rev = c.encoder_counts_per_rev;
  m.time_offset_s = c.encoder_time_offset_s;
  return m;
}

/// @brief Raw encoder value of a true angle: the inverse of sign/offset/units, quantised to
/// `quant` counts per turn (0: none) and wrapped into [0, 1 turn) if `wraps`.
double RawAngle(double theta, const MotorModel& m, std::int64_t quant, bool wraps) {
  const double turns = m.sign * (theta - m.offset_rad) / kTwoPi;
  double per_turn = kTwoPi;
  if (m.units == AngleUnits::kDeg) per_turn = 360.0;
  if (m.units == AngleUnits::kCounts) per_turn = static_cast<double>(m.counts_per_rev);
  if (quant > 0) {
    const double q = static_cast<double>(quant);
    double counts = std::round(turns * q);
    if (wraps) counts -= std::floor(counts / q) * q;
    return counts * (per_turn / q);
  }
  double t = turns;
  if (wraps) {
    t -= std::floor(t);
    if (t >= 1.0) t = 0.0;
  }
  return t * per_turn;
}

/// @brief Encoder samples covering [-margin, s_last + margin] of true time, stamped at true time
/// + encoder_time_offset_s (absolute seconds).
EncoderSamples MakeEncoder(const SimulationConfig& c,
                           const MotorModel& motor,
                           const MotorTruth& truth,
                           double s_last) {
  const double period = 1.0 / c.encoder_rate_hz;
  const double margin = kEncoderMarginS + std::abs(c.encoder_time_offset_s);
  const double jitter = std::min(c.encoder_jitter_s, kMaxJitterFraction * period);
  const auto k0 = static_cast<std::int64_t>(std::floor(-margin / period));
  const auto k1 = static_cast<std::int64_t>(std::ceil((s_last + margin) / period));
  EncoderSamples enc;
  enc.times.reserve(static_cast<std::size_t>(k1 - k0 + 1));
  enc.angles.reserve(enc.times.capacity());
  for (std::int64_t k = k0; k <= k1; ++k) {
    const std::uint64_t bits =
        detail::DeriveSeed(c.seed, detail::Stream::kEncoder, static_cast<std::uint64_t>(k - k0));
    const double tau =
        static_cast<double>(k) * period + jitter * (2.0 * detail::ToUnit(bits) - 1.0);
    enc.times.push_back(c.start_time_s + tau + c.encoder_time_offset_s);
    enc.angles.push_back(
        RawAngle(truth.Theta(tau), motor, c.encoder_counts_per_rev, c.encoder_wraps));
  }
  return enc;
}

/// @brief True extrinsic: roll, pitch, x, y drawn uniformly around nominal (or, with a least
/// offset, a random sign times a magnitude uniform in [min, max]); yaw and z nominal.
Extrinsic DrawTruth(const SimulationConfig& c) {
  detail::Rng rng(detail::DeriveSeed(c.seed, detail::Stream::kTruth));
  const double da = c.max_angle_offset_deg * kDegToRad, dt = c.max_translation_offset_m;
  Extrinsic e = c.nominal;
  if (c.min_angle_offset_deg > 0.0 || c.min_translation_offset_m > 0.0) {
    const double a0 = c.min_angle_offset_deg * kDegToRad, t0 = c.min_translation_offset_m;
    // One draw each, in a fixed order: sign from the first half of [0, 1), magnitude from the
    // position within the half.
    const auto signed_draw = [&rng](double lo, double hi) {
      const double v = 2.0 * rng.Uniform() - 1.0;
      return (v < 0.0 ? -1.0 : 1.0) * (lo + (hi - lo) * std::abs(v));
    };
    const double roll = signed_draw(a0, da), pitch = signed_draw(a0, da);
    const double x = signed_draw(t0, dt), y = signed_draw(t0, dt);
    e.roll_rad += roll;
    e.pitch_rad += pitch;
    e.translation.x() += x;
    e.translation.y() += y;
    return e;
  }
  e.roll_rad += rng.Uniform(-da, da);
  e.pitch_rad += rng.Uniform(-da, da);
  e.translation.x() += rng.Uniform(-dt, dt);
  e.translation.y() += rng.Uniform(-dt, dt);
  return e;
}

/// @brief Zero-mean mount vibration: per degree of freedom (roll, pitch, x, y, z) a sum of
/// seeded sinusoids at 20-80 Hz whose total RMS is the configured 1-sigma.
class Vibration {
 public:
  static constexpr int kDof = 5;
  static constexpr int kTones = kDof * kVibrationTones;
  struct Tone {
    double amplitude = 0.0, omega = 0.0, phase = 0.0;  ///< [rad or m], [rad/s], [rad]
  };

  explicit Vibration(const SimulationConfig& c) {
    detail::Rng rng(detail::DeriveSeed(c.seed, detail::Stream::kVibration));
    const double sigma[kDof] = {c.vibration_deg * kDegToRad,
                                c.vibration_deg * kDegToRad,
                                c.vibration_m,
                                c.vibration_m,
                                c.vibration_m};
    const double per_tone = std::sqrt(2.0 / kVibrationTones);  // RMS of A sin = A / sqrt(2)
    for (int k = 0; k < kTones; ++k) {
      tones_[k].amplitude = sigma[k / kVibrationTones] * per_tone;
      tones_[k].omega = kTwoPi * rng.Uniform(kVibrationMinHz, kVibrationMaxHz);
      tones_[k].phase = rng.Uniform(0.0, kTwoPi);
    }
    active_ = c.vibration_deg > 0.0 || c.vibration_m > 0.0;
  }
  bool active() const { return active_; }
  const Tone& tone(int k) const { return tones_[k]; }

 private:
  Tone tones_[kTones];
  bool active_ = false;
};

/// @brief Evaluates the vibration on an evenly spaced time grid s0 + k * dt by rotating one
/// phasor per tone (exact start per block, so results do not depend on the thread count).
class VibrationClock {
 public:
  VibrationClock(const Vibration& v, double s0, double dt) {
    for (int k = 0; k < Vibration::kTones; ++k) {
      const Vibration::Tone& t = v.tone(k);
      amplitude_[k] = t.amplitude;
      re_[k] = std::cos(t.omega * s0 + t.phase), im_[k] = std::sin(t.omega * s0 + t.phase);
      step_re_[k] = std::cos(t.omega * dt), step_im_[k] = std::sin(t.omega * dt);
    }
  }
  /// @brief The vibrating extrinsic at the current grid time.
  Extrinsic Perturb(const Extrinsic& e) const {
    double off[Vibration::kDof] = {0.0, 0.0, 0.0, 0.0, 0.0};
    for (int k = 0; k < Vibration::kTones; ++k) off[k / kVibrationTones] += amplitude_[k] * im_[k];
    Extrinsic v = e;
    v.roll_rad += off[0];
    v.pitch_rad += off[1];
    v.translation += Eigen::Vector3d(off[2], off[3], off[4]);
    return v;
  }
  /// @brief Moves to the next grid time.
  void Advance() {
    for (int k = 0; k < Vibration::kTones; ++k) {
      const double re = re_[k] * step_re_[k] - im_[k] * step_im_[k];
      im_[k] = re_[k] * step_im_[k] + im_[k] * step_re_[k];
      re_[k] = re;
    }
  }

 private:
  double amplitude_[Vibration::kTones], re_[Vibration::kTones], im_[Vibration::kTones];
  double step_re_[Vibration::kTones], step_im_[Vibration::kTones];
};

// ---------------------------------------------------------------------------------------------
// Firing loop.
// ---------------------------------------------------------------------------------------------

struct Context {
  const SimulationConfig& config;
  const detail::FiringPattern& pattern;
  const detail::Scene& scene;
  const MotorTruth& motor;
  const Vibration& vibration;
  const Extrinsic& truth;
  const std::vector<detail::Walker>& walkers;  ///< people, moving with the firing time
  const detail::Roughness& roughness;          ///< surface roughness (inactive: ideal)
};

/// @brief Returns of one block of firings, times relative to the first firing.
struct Block {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> times;
  std::vector<float> intensity;
};

float Intensity(const detail::Hit& hit, const Eigen::Vector3d& dir) {
  const double cos_inc = std::abs(hit.normal.dot(dir));
  const double i =
      kMaxIntensity * hit.reflectivity * ((1.0 - kDiffuseShare) + kDiffuseShare * cos_inc);
  return static_cast<float>(std::clamp(i, 0.0, static_cast<double>(kMaxIntensity)));
}

/// @brief Simulates firings [b * kFiringsPerBlock, (b + 1) * kFiringsPerBlock) with the block's
/// own generator. The ray is cast along the (noisy) beam from the true, vibrating LiDAR pose;
/// the point is reported along the table direction (the sensor does not know its pointing
/// error), so p_L = range * d_table.
void SimulateBlock(const Context& ctx, std::uint64_t b, Block* out) {
  const SimulationConfig& c = ctx.config;
  detail::Rng rng(detail::DeriveSeed(c.seed, detail::Stream::kFiring, b));
  const double ang_sigma = c.angular_noise_deg * kDegToRad;
  const std::uint64_t first = b * kFiringsPerBlock;
  VibrationClock vibration(ctx.vibration, ctx.pattern.Time(first), 1.0 / c.point_rate_hz);
  Eigen::Matrix3d R = ctx.truth.Rotation();
  Eigen::Vector3d t = ctx.truth.translation;
  out->points.reserve(kFiringsPerBlock);
  out->times.reserve(kFiringsPerBlock);
  out->intensity.reserve(kFiringsPerBlock);
  for (std::uint64_t i = first; i < first + kFiringsPerBlock; ++i, vibration.Advance()) {
    const double s = ctx.pattern.Time(i);
    const Eigen::Vector3d d_table = ctx.pattern.Direction(i);
    Eigen::Vector3d d_cast = d_table;
    if (ang_sigma > 0.0) {
      // Drawn in a fixed order (z, y, x): not as constructor arguments, whose order C++ leaves
      // open.
      const double nz = rng.Normal(), ny = rng.Normal(), nx = rng.Normal();
      d_cast = (d_table + ang_sigma * Eigen::Vector3d(nx, ny, nz)).normalized();
    }
    if (ctx.vibration.active()) {
      const Extrinsic v = vibration.Perturb(ctx.truth);
      R = v.Rotation();
      t = v.translation;
    }
    const Eigen::Matrix3d Rz = RotZ(ctx.motor.Theta(s));
    const Eigen::Vector3d origin = Rz * t, dir = Rz * (R * d_cast);
    const std::uint64_t key = rng.Next();
    const double noise = rng.Normal(), u_outlier = rng.Uniform(), u_range = rng.Uniform();
    detail::Hit hit;
    bool found = ctx.scene.Cast(origin, dir, c.min_range_m, c.max_range_m, key, &hit);
    if (!ctx.walkers.empty()) {
      const double tmax = found ? hit.range : c.max_range_m;
      found = detail::CastWalkers(ctx.walkers, s, origin, dir, c.min_range_m, tmax, &hit) || found;
    }
    if (!found) continue;
    if (ctx.roughness.active()) {  // the surface displaced along its normal at the hit point
      const double cos_inc = std::max(std::abs(hit.normal.dot(dir)), kMinRoughCos);
      hit.range = std::max(hit.range - ctx.roughness.At(origin + hit.range * dir) / cos_inc,
                           kMinReportedRangeM);
    }
    double range = hit.range + c.range_noise_m * noise;
    float intensity = Intensity(hit, dir);
    if (u_outlier < c.outlier_fraction) {
      range = c.min_range_m + (c.max_range_m - c.min_range_m) * u_range;
      intensity = kOutlierIntensity;
    } else if (c.dust_fraction > 0.0 || c.multipath_fraction > 0.0) {
      detail::Disturb(c, key, hit.range, &range, &intensity);
    }
    out->points.push_back(std::max(range, kMinReportedRangeM) * d_table);
    out->times.push_back(s);
    out->intensity.push_back(intensity);
  }
}

/// @brief Fires batches of blocks in parallel until num_points returns exist; blocks are
/// independent (seeded by index), so the result does not depend on the thread count.
std::vector<Block> FireUntilEnough(const Context& ctx) {
  const std::size_t wanted = ctx.config.num_points;
  std::vector<Block> blocks;
  std::size_t returns = 0;
  while (returns < wanted) {
    const std::uint64_t done = blocks.size();
    const double fired = static_cast<double>(done * kFiringsPerBlock);
    const double ratio = done > 0 ? static_cast<double>(returns) / fired : kInitialReturnRatio;
    if (fired >= kGiveUpFirings && ratio < kMinReturnRatio)
      throw Error(ErrorCode::kDegenerate,
                  "simulation: the scene returns almost nothing (" + std::to_string(returns) +
                      " returns from " + std::to_string(done * kFiringsPerBlock) + " firings)");
    const double need = static_cast<double>(wanted - returns) / std::max(ratio, kMinReturnRatio);
    auto n = static_cast<std::uint64_t>(std::ceil(need * kBatchSafety / kFiringsPerBlock));
    if (done > 0) n = std::min(n, 2 * done);  // grow geometrically when the ratio is poor
    n = std::max<std::uint64_t>(n, 1);
    blocks.resize(done + n);
    tbb::parallel_for(tbb::blocked_range<std::uint64_t>(done, done + n, 1),
                      [&](const tbb::blocked_range<std::uint64_t>& r) {
                        for (std::uint64_t b = r.begin(); b < r.end(); ++b)
                          SimulateBlock(ctx, b, &blocks[b]);
                      });
    for (std::uint64_t b = done; b < done + n; ++b) returns += blocks[b].points.size();
  }
  return blocks;
}

/// @brief Concatenates blocks in firing order, truncated to `n` returns, times made absolute.
Scan Assemble(const std::vector<Block>& blocks, std::size_t n, double start_time) {
  Scan scan;
  scan.points.reserve(n);
  scan.times.reserve(n);
  scan.intensity.reserve(n);
  for (const Block& b : blocks) {
    const std::size_t take = std::min(b.points.size(), n - scan.points.size());
    scan.points.insert(scan.points.end(), b.points.begin(), b.points.begin() + take);
    scan.intensity.insert(scan.intensity.end(), b.intensity.begin(), b.intensity.begin() + take);
    for (std::size_t k = 0; k < take; ++k) scan.times.push_back(start_time + b.times[k]);
    if (scan.points.size() == n) break;
  }
  return scan;
}

}  // namespace

const char* ToString(SceneKind k) { return detail::NameOf(kSceneNames, k); }

SceneKind SceneKindFromString(const std::string& s) {
  SceneKind k{};
  if (detail::ValueOf(kSceneNames, s, &k)) return k;
  throw Error(ErrorCode::kInvalidConfig,
              "unknown scene '" + s + "' (expected one of: " + detail::NamesOf(kSceneNames) + ")");
}

Simulation Simulate(const SimulationConfig& config) {
  Validate(config);
  const std::string table = config.beam_table_path.empty()
                                ? FindDataFile("livox/mid360_first10000.csv")
                                : config.beam_table_path;
  const detail::FiringPattern pattern(
      detail::ReadBeamTable(table), config.point_rate_hz, config.replay_azimuth_step_deg);
  const detail::Scene scene = detail::BuildScene(config);
  const MotorTruth motor(config);
  const Vibration vibration(config);
  Simulation sim;
  sim.truth.extrinsic = DrawTruth(config);
  sim.truth.motor = EffectiveMotor(config);
  sim.initial.extrinsic = config.nominal;
  sim.initial.motor = sim.truth.motor;
  sim.initial.motor.time_offset_s = 0.0;
  // People walk for about the scan's duration (every firing returning).
  const std::vector<detail::Walker> walkers =
      config.people > 0
          ? detail::DrawWalkers(scene,
                                config.people,
                                static_cast<double>(config.num_points) / config.point_rate_hz,
                                config.seed)
          : std::vector<detail::Walker>{};
  const detail::Roughness roughness(
      config.surface_roughness_m, config.surface_roughness_length_m, config.seed);
  const Context ctx{
      config, pattern, scene, motor, vibration, sim.truth.extrinsic, walkers, roughness};
  sim.scan = Assemble(FireUntilEnough(ctx), config.num_points, config.start_time_s);
  const double s_last = sim.scan.times.back() - config.start_time_s;
  sim.encoder = MakeEncoder(config, sim.truth.motor, motor, s_last);
  return sim;
}

}  // namespace limo
