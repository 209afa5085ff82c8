// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The calibrated `motor -> lidar` transform in the forms robots load: a URDF joint, a
/// xacro macro, tf2_ros static_transform_publisher lines (ROS 1 and ROS 2) and JSON.

#include <string>
#include <utility>
#include <vector>

#include "limo/core/types.hpp"

namespace limo {

/// @brief The form ExportTransform writes.
enum class ExportFormat {
  kUrdf,      ///< a `<joint type="fixed">` with `<origin xyz rpy>`
  kXacro,     ///< the joint inside `<xacro:macro name="limo_lidar_mount">`, in a `<robot>`
  kStaticTf,  ///< `rosrun tf2_ros static_transform_publisher ...` and the ROS 2 flag form
  kJson,      ///< parent, child, translation, rpy, quaternion_xyzw, matrix[, verdict, stddev]
};

/// @brief The names ExportFormat's values go by on the command line: "urdf", "xacro",
/// "static-tf", "json".
const char* ToString(ExportFormat f);
/// @brief Parses the names ToString gives. @return false if unknown.
bool FromString(const std::string& s, ExportFormat* f);

/// @brief Names, and what a result file adds.
struct ExportOptions {
  std::string parent = "motor";                 ///< parent link / frame
  std::string child = "lidar";                  ///< child link / frame
  std::string joint_name = "limo_lidar_joint";  ///< URDF / xacro joint name
  /// The result's overall verdict (ToString(Verdict)); empty: not a result (a rig file).
  std::string verdict;
  /// The result's 1-sigma per estimated parameter, named as in the result file (roll_deg,
  /// pitch_deg, x_m, y_m[, time_offset_s]); NaN is written as JSON null.
  std::vector<std::pair<std::string, double>> stddev;
};

/// @brief T_motor_lidar of `rig` (R = Rz(yaw) Ry(pitch) Rx(roll), t = (x, y, z); radians and
/// metres) as text in `format`. The angles are the rig's own roll, pitch and yaw, written with
/// enough digits to read back as the same doubles, so the transform round-trips exactly: URDF's
/// rpy (fixed axes X, then Y, then Z) and tf2's setRPY are limo's convention. Every form but
/// JSON says in a comment that yaw and z are the rig's held values (gauge freedoms), not
/// calibrated; JSON says it in a "note". Frame and joint names may hold letters, digits and
/// `_ . / -` (they go into XML, xacro and shell lines unquoted), not start with `-` and not
/// hold `--`.
/// @return the text, ending in a newline. Throws limo::Error(kInvalidInput) for a bad name.
std::string ExportTransform(const Rig& rig, ExportFormat format, const ExportOptions& options);

/// @brief Reads a rig file or a calibration result (ReadRig's rules) and exports its extrinsic;
/// for a result, its verdict and stddev go into `options` first (JSON shows them, the comments
/// of the other forms the verdict). Throws limo::Error (kIo, kParse, kInvalidInput).
std::string ExportFile(const std::string& path, ExportFormat format, ExportOptions options);

}  // namespace limo
