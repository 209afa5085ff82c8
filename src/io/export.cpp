// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// `limo export`: the rig's T_motor_lidar as a URDF joint, a xacro macro, tf2_ros
// static_transform_publisher lines and JSON. The angles are written as they are (no conversion),
// each with the fewest digits that read back as the same double, so a tool composing them with
// its own convention gets limo's transform back exactly.

#include "limo/io/export.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "io/yaml.hpp"
#include "limo/core/error.hpp"
#include "limo/core/parameters.hpp"
#include "limo/core/result.hpp"
#include "limo/io/result_yaml.hpp"
#include "limo/io/rig_yaml.hpp"

namespace limo {
namespace {

constexpr const char* kConvention =
    "rpy: fixed axes X, then Y, then Z (radians), R = Rz(yaw) Ry(pitch) Rx(roll): URDF's, tf2's "
    "and limo's convention";
constexpr const char* kGaugeNote =
    "yaw and z are the rig's held values (gauge freedoms the scan cannot fix), not calibrated";

/// The shortest of %.15g, %.16g, %.17g that reads back as exactly `v` ("-0" stays "-0").
std::string Number(double v) {
  if (!std::isfinite(v)) return "nan";  // never for a rig ReadRig accepted
  char buf[40];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string JsonNumber(double v) { return std::isfinite(v) ? Number(v) : "null"; }

/// A JSON string: quotes, backslashes and control bytes escaped.
std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

/// Names go into XML attributes and comments, xacro defaults and shell lines unquoted: keep them
/// to ROS's characters, with no "--" (which ends no XML comment but is not allowed in one) and no
/// leading '-' (a flag to static_transform_publisher).
void CheckName(const std::string& what, const std::string& name) {
  bool ok = !name.empty() && name[0] != '-' && name.find("--") == std::string::npos;
  for (const char c : name) {
    ok = ok && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                c == '_' || c == '.' || c == '/' || c == '-');
  }
  if (!ok)
    throw Error(ErrorCode::kInvalidInput,
                "the " + what + " name '" + name +
                    "' may only hold letters, digits and _ . / - (not empty, not starting with - "
                    "and without --)");
}

struct Values {
  std::string x, y, z, roll, pitch, yaw;
};

Values ValuesOf(const Extrinsic& e) {
  return {Number(e.translation.x()),
          Number(e.translation.y()),
          Number(e.translation.z()),
          Number(e.roll_rad),
          Number(e.pitch_rad),
          Number(e.yaw_rad)};
}

std::string Heading(const ExportOptions& o) {
  std::string s =
      "limo-calib: " + o.parent + " -> " + o.child + " (T_" + o.parent + "_" + o.child + ")";
  if (!o.verdict.empty()) s += ", verdict " + o.verdict;
  return s;
}

std::string Joint(const Values& v,
                  const ExportOptions& o,
                  const std::string& parent,
                  const std::string& child,
                  const std::string& indent) {
  return indent + "<joint name=\"" + o.joint_name + "\" type=\"fixed\">\n" + indent +
         "  <parent link=\"" + parent + "\"/>\n" + indent + "  <child link=\"" + child + "\"/>\n" +
         indent + "  <origin xyz=\"" + v.x + " " + v.y + " " + v.z + "\" rpy=\"" + v.roll + " " +
         v.pitch + " " + v.yaw + "\"/>\n" + indent + "</joint>\n";
}

std::string Urdf(const Values& v, const ExportOptions& o) {
  return "<!-- " + Heading(o) + " -->\n<!-- " + kConvention + " -->\n<!-- " + kGaugeNote +
         " -->\n" + Joint(v, o, o.parent, o.child, "");
}

std::string Xacro(const Values& v, const ExportOptions& o) {
  return "<?xml version=\"1.0\"?>\n<!-- " + Heading(o) + " -->\n<!-- " + kConvention +
         " -->\n<!-- " + kGaugeNote +
         " -->\n<!-- use: <xacro:include filename=\"this file\"/> then <xacro:limo_lidar_mount "
         "parent=\"" +
         o.parent + "\" child=\"" + o.child +
         "\"/> -->\n<robot xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n"
         "  <xacro:macro name=\"limo_lidar_mount\" params=\"parent:=" +
         o.parent + " child:=" + o.child + "\">\n" + Joint(v, o, "${parent}", "${child}", "    ") +
         "  </xacro:macro>\n</robot>\n";
}

std::string StaticTf(const Values& v, const ExportOptions& o) {
  return "# " + Heading(o) + "\n# " + kConvention + "\n# " + kGaugeNote +
         "\n# ROS 1 (positional: x y z yaw pitch roll parent child)\n"
         "rosrun tf2_ros static_transform_publisher " +
         v.x + " " + v.y + " " + v.z + " " + v.yaw + " " + v.pitch + " " + v.roll + " " + o.parent +
         " " + o.child + "\n# ROS 2 (Humble and later)\nros2 run tf2_ros " +
         "static_transform_publisher --x " + v.x + " --y " + v.y + " --z " + v.z + " --roll " +
         v.roll + " --pitch " + v.pitch + " --yaw " + v.yaw + " --frame-id " + o.parent +
         " --child-frame-id " + o.child + "\n";
}

std::string Json(const Extrinsic& e, const ExportOptions& o) {
  // tf2's setRPY: q = qz(yaw) qy(pitch) qx(roll), from the half angles.
  const double cr = std::cos(e.roll_rad / 2), sr = std::sin(e.roll_rad / 2);
  const double cp = std::cos(e.pitch_rad / 2), sp = std::sin(e.pitch_rad / 2);
  const double cy = std::cos(e.yaw_rad / 2), sy = std::sin(e.yaw_rad / 2);
  const double q[4] = {sr * cp * cy - cr * sp * sy,
                       cr * sp * cy + sr * cp * sy,
                       cr * cp * sy - sr * sp * cy,
                       cr * cp * cy + sr * sp * sy};
  const Eigen::Matrix4d m = e.Transform().matrix();
  std::string s = "{\n  \"parent\": " + JsonString(o.parent) +
                  ",\n  \"child\": " + JsonString(o.child) + ",\n  \"translation\": [" +
                  JsonNumber(e.translation.x()) + ", " + JsonNumber(e.translation.y()) + ", " +
                  JsonNumber(e.translation.z()) + "],\n  \"rpy\": [" + JsonNumber(e.roll_rad) +
                  ", " + JsonNumber(e.pitch_rad) + ", " + JsonNumber(e.yaw_rad) +
                  "],\n  \"quaternion_xyzw\": [" + JsonNumber(q[0]) + ", " + JsonNumber(q[1]) +
                  ", " + JsonNumber(q[2]) + ", " + JsonNumber(q[3]) + "],\n  \"matrix\": [";
  for (int r = 0; r < 4; ++r) {
    s += r ? ",\n             [" : "[";
    for (int c = 0; c < 4; ++c) s += (c ? ", " : "") + JsonNumber(m(r, c));
    s += "]";
  }
  s += "],\n  \"convention\": " + JsonString(kConvention) +
       ",\n  \"note\": " + JsonString(kGaugeNote);
  if (!o.verdict.empty()) {
    s += ",\n  \"verdict\": " + JsonString(o.verdict) + ",\n  \"stddev\": {";
    for (std::size_t i = 0; i < o.stddev.size(); ++i)
      s += (i ? ", " : "") + JsonString(o.stddev[i].first) + ": " + JsonNumber(o.stddev[i].second);
    s += "}";
  }
  return s + "\n}\n";
}

}  // namespace

const char* ToString(ExportFormat f) {
  switch (f) {
    case ExportFormat::kUrdf:
      return "urdf";
    case ExportFormat::kXacro:
      return "xacro";
    case ExportFormat::kStaticTf:
      return "static-tf";
    case ExportFormat::kJson:
      return "json";
  }
  return "?";
}

bool FromString(const std::string& s, ExportFormat* f) {
  for (const ExportFormat v :
       {ExportFormat::kUrdf, ExportFormat::kXacro, ExportFormat::kStaticTf, ExportFormat::kJson}) {
    if (s == ToString(v)) {
      *f = v;
      return true;
    }
  }
  return false;
}

std::string ExportTransform(const Rig& rig, ExportFormat format, const ExportOptions& options) {
  CheckName("parent", options.parent);
  CheckName("child", options.child);
  CheckName("joint", options.joint_name);
  const Values v = ValuesOf(rig.extrinsic);
  switch (format) {
    case ExportFormat::kUrdf:
      return Urdf(v, options);
    case ExportFormat::kXacro:
      return Xacro(v, options);
    case ExportFormat::kStaticTf:
      return StaticTf(v, options);
    case ExportFormat::kJson:
      return Json(rig.extrinsic, options);
  }
  throw Error(ErrorCode::kInvalidInput, "unknown export format");
}

std::string ExportFile(const std::string& path, ExportFormat format, ExportOptions options) {
  const bool is_result = detail::WithSource(path, [&] {
    const YAML::Node root = detail::LoadYaml(detail::ReadText(path));
    return root.IsMap() && root["calibration"] && root["calibration"].IsMap();
  });
  Rig rig;
  if (is_result) {
    const CalibrationResult r = ReadResult(path);
    rig = r.rig;
    options.verdict = ToString(r.verdict);
    options.stddev.clear();
    const Uncertainty& u = r.uncertainty;
    for (std::size_t i = 0; i < u.parameters.size() && i < u.stddev.size(); ++i)
      options.stddev.emplace_back(ToString(u.parameters[i]), u.stddev[i]);
  } else {
    rig = ReadRig(path);
  }
  return ExportTransform(rig, format, options);
}

}  // namespace limo
