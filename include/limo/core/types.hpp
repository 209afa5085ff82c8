// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Plain data types shared by all stages: scans, encoder samples and the rig.
///
/// Frames: L = LiDAR, M = motor rotor (z = spin axis), B = motor base. A point measured at time t:
///   p_B = Rz(theta(t)) * (R_motor_lidar * p_L + t_motor_lidar),
///   R_motor_lidar = Rz(yaw) * Ry(pitch) * Rx(roll).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

namespace limo {

/// @brief One LiDAR scan in the LiDAR frame, with a time per point.
struct Scan {
  std::vector<Eigen::Vector3d> points;  ///< [m] point coordinates in L
  std::vector<double> times;            ///< [s] per-point time, same clock as the encoder
  std::vector<float> intensity;         ///< optional; empty or one value per point
  std::size_t size() const { return points.size(); }
};

/// @brief Raw encoder samples, angles in the rig's `motor.units` as recorded.
struct EncoderSamples {
  std::vector<double> times;   ///< [s] sample stamps, strictly increasing
  std::vector<double> angles;  ///< raw angle in `MotorModel::units` (may wrap or accumulate)
  std::size_t size() const { return times.size(); }
};

/// @brief How raw encoder values are recorded.
enum class AngleUnits { kRad, kDeg, kCounts };

/// @brief Encoder-to-motor-angle model: theta = sign * angle + offset [rad], counter-clockwise
/// about +z of the base, looked up at (point time + time_offset_s).
struct MotorModel {
  int sign = 1;                ///< +1 or -1
  double offset_rad = 0.0;     ///< [rad] added after the sign (YAML: offset_deg)
  double time_offset_s = 0.0;  ///< [s] added to LiDAR point times before the lookup
  AngleUnits units = AngleUnits::kRad;
  std::int64_t counts_per_rev = 0;  ///< encoder counts per turn, for units = counts
  /// @brief Converts one raw encoder value to radians (before sign and offset).
  double ToRadians(double raw) const;
};

/// @brief T_motor_lidar as ZYX Euler angles and a translation.
struct Extrinsic {
  double roll_rad = 0.0;                                  ///< [rad] about x (applied first)
  double pitch_rad = 0.0;                                 ///< [rad] about y
  double yaw_rad = 0.0;                                   ///< [rad] about z (gauge: held fixed)
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< [m] t_motor_lidar (z: gauge)

  /// @brief R_motor_lidar = Rz(yaw) Ry(pitch) Rx(roll).
  Eigen::Matrix3d Rotation() const;
  /// @brief The 4x4 homogeneous T_motor_lidar.
  Eigen::Isometry3d Transform() const;
  /// @brief ZYX Euler angles of a rotation matrix (pitch in [-pi/2, pi/2]).
  static Extrinsic FromRotation(const Eigen::Matrix3d& R_motor_lidar,
                                const Eigen::Vector3d& t_motor_lidar);
};

/// @brief Unit of a per-point time field.
enum class TimeUnit {
  kAuto,  ///< integer fields: nanoseconds; floating fields: seconds, or nanoseconds if > 1e12
  kSeconds,
  kMilliseconds,
  kMicroseconds,
  kNanoseconds,
};

/// @brief Whether per-point times are absolute or relative to their message's header stamp.
enum class TimeReference {
  kAuto,      ///< absolute when the value is closer to the header stamp than to zero
  kAbsolute,  ///< the value is the point's time on the clock of the header stamp
  kRelative,  ///< point time = header stamp + value
};

/// @brief Base of a Livox CustomMsg point time: base + offset_time.
enum class LivoxTimeBase {
  kHeader,    ///< header.stamp (what FAST-LIO and the published LiMo-Calib code use)
  kTimebase,  ///< the message's `timebase` field [ns] (the LiDAR's own clock)
};

/// @brief Which stamp a motor sample gets when read from a bag.
enum class StampSource {
  kAuto,     ///< header stamp for types with a header (JointState, stamped int), else receive
  kHeader,   ///< the message's header.stamp
  kReceive,  ///< the bag's receive time of the message
};

/// @brief How the LiDAR stream is recorded (rig YAML section `lidar`). Used by the bag and
/// plain-file readers; the calibration itself needs only points with times.
struct LidarStream {
  std::string topic;       ///< bag topic; empty: the only LiDAR topic of the bag
  std::string time_field;  ///< per-point time field; empty: detected
  TimeUnit time_unit = TimeUnit::kAuto;
  TimeReference time_reference = TimeReference::kAuto;  ///< PointCloud2 time fields
  LivoxTimeBase livox_time_base = LivoxTimeBase::kHeader;
};

/// @brief How the motor stream is recorded in a bag (rig YAML section `motor`, with the model).
struct MotorStream {
  std::string topic;  ///< bag topic; empty: the only motor topic of the bag
  StampSource stamp = StampSource::kAuto;
  std::string joint;  ///< JointState: the joint's name; empty: the first joint
};

/// @brief The rig file's content: extrinsic, motor model and how both streams are recorded.
struct Rig {
  Extrinsic extrinsic;
  MotorModel motor;
  MotorStream motor_stream;
  LidarStream lidar;
};

const char* ToString(TimeUnit v);
const char* ToString(TimeReference v);
const char* ToString(LivoxTimeBase v);
const char* ToString(StampSource v);
/// @brief Parse the names ToString gives ("auto", "s", "ms", "us", "ns"; "auto", "absolute",
/// "relative"; "header", "timebase"; "auto", "header", "receive"). @return false if unknown.
bool FromString(const std::string& s, TimeUnit* v);
bool FromString(const std::string& s, TimeReference* v);
bool FromString(const std::string& s, LivoxTimeBase* v);
bool FromString(const std::string& s, StampSource* v);

/// @brief Rz(angle).
inline Eigen::Matrix3d RotZ(double angle) {
  return Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

}  // namespace limo
