// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// A calibration result in the nodes' words: log lines and status key / value pairs.

#include "limo/io/result_summary.hpp"

#include "limo/core/format.hpp"
#include "limo/core/units.hpp"

namespace limo {
namespace {

std::string Fixed(double v, int decimals) { return Format("%.*f", decimals, v); }

}  // namespace

std::vector<std::string> ResultSummaryLines(const CalibrationResult& r) {
  const Extrinsic& e = r.rig.extrinsic;
  const Uncertainty& u = r.uncertainty;
  const double values[] = {
      e.roll_rad * kRadToDeg, e.pitch_rad * kRadToDeg, e.translation.x(), e.translation.y()};
  std::vector<std::string> lines;
  std::string line = "calibrated:";
  for (std::size_t k = 0; k < 4 && k < u.parameters.size(); ++k) {
    line += " " + std::string(ToString(u.parameters[k])) + " " + Fixed(values[k], k < 2 ? 4 : 5) +
            " +- " + Fixed(u.stddev[k], k < 2 ? 4 : 5) + " (" + ToString(u.verdict[k]) + ")";
  }
  lines.push_back(line);
  lines.push_back("  yaw " + Fixed(e.yaw_rad * kRadToDeg, 4) + " deg and z " +
                  Fixed(e.translation.z(), 4) + " m held (gauge); time offset " +
                  Fixed(r.rig.motor.time_offset_s, 5) + " s (" + r.time_offset_note + ")");
  lines.push_back("  verdict " + std::string(ToString(r.verdict)) + ", " +
                  std::to_string(r.used_points) + " of " + std::to_string(r.input_points) +
                  " points, " + std::to_string(r.residuals) + " residuals, starts agreed " +
                  std::to_string(r.starts.agreed) + "/" + std::to_string(r.starts.total) + ", " +
                  Fixed(r.runtime_s, 3) + " s");
  for (const std::string& h : r.hints) lines.push_back("  hint: " + h);
  for (const std::string& w : r.warnings) lines.push_back("  warning: " + w);
  return lines;
}

std::vector<std::pair<std::string, std::string>> ResultStatusValues(const CalibrationResult& r) {
  const Extrinsic& e = r.rig.extrinsic;
  std::vector<std::pair<std::string, std::string>> kv = {
      {"roll_deg", Fixed(e.roll_rad * kRadToDeg, 6)},
      {"pitch_deg", Fixed(e.pitch_rad * kRadToDeg, 6)},
      {"yaw_deg", Fixed(e.yaw_rad * kRadToDeg, 6)},
      {"x_m", Fixed(e.translation.x(), 6)},
      {"y_m", Fixed(e.translation.y(), 6)},
      {"z_m", Fixed(e.translation.z(), 6)},
      {"time_offset_s", Fixed(r.rig.motor.time_offset_s, 6)},
  };
  for (std::size_t k = 0; k < r.uncertainty.parameters.size(); ++k) {
    const std::string name = ToString(r.uncertainty.parameters[k]);
    kv.emplace_back("sigma_" + name, Fixed(r.uncertainty.stddev[k], 6));
    kv.emplace_back("verdict_" + name, ToString(r.uncertainty.verdict[k]));
  }
  kv.emplace_back("verdict", ToString(r.verdict));
  kv.emplace_back("runtime_s", Fixed(r.runtime_s, 3));
  for (const std::string& h : r.hints) kv.emplace_back("hint", h);
  return kv;
}

std::string RigSummaryLine(const Rig& rig) {
  const Extrinsic& e = rig.extrinsic;
  return Format("roll %.4f pitch %.4f yaw %.4f deg, x %.5f y %.5f z %.5f m, time offset %.5f s",
                RadToDeg(e.roll_rad),
                RadToDeg(e.pitch_rad),
                RadToDeg(e.yaw_rad),
                e.translation.x(),
                e.translation.y(),
                e.translation.z(),
                rig.motor.time_offset_s);
}

}  // namespace limo
