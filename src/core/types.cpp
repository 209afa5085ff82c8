// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/core/types.hpp"

#include "limo/core/enum_names.hpp"
#include "limo/core/units.hpp"

#include <string>
#include <utility>

#include <algorithm>
#include <cmath>

namespace limo {

double MotorModel::ToRadians(double raw) const {
  switch (units) {
    case AngleUnits::kRad:
      return raw;
    case AngleUnits::kDeg:
      return DegToRad(raw);
    case AngleUnits::kCounts:
      return raw * 2.0 * kPi / static_cast<double>(counts_per_rev);
  }
  return raw;
}

Eigen::Matrix3d Extrinsic::Rotation() const {
  return (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Isometry3d Extrinsic::Transform() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Rotation();
  T.translation() = translation;
  return T;
}

Extrinsic Extrinsic::FromRotation(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Extrinsic e;
  // R = Rz(y) Ry(p) Rx(r): R20 = -sin(p), R21 = cos(p) sin(r), R22 = cos(p) cos(r),
  // R10 = sin(y) cos(p), R00 = cos(y) cos(p).
  const double sp = std::clamp(-R(2, 0), -1.0, 1.0);
  e.pitch_rad = std::asin(sp);
  if (std::abs(sp) < 1.0 - 1e-12) {
    e.roll_rad = std::atan2(R(2, 1), R(2, 2));
    e.yaw_rad = std::atan2(R(1, 0), R(0, 0));
  } else {  // gimbal lock: put everything into yaw
    e.roll_rad = 0.0;
    e.yaw_rad = std::atan2(-R(0, 1), R(1, 1));
  }
  e.translation = t;
  return e;
}

namespace {

using detail::NameOf;
using detail::ValueOf;

const std::pair<const char*, TimeUnit> kTimeUnits[] = {{"auto", TimeUnit::kAuto},
                                                       {"s", TimeUnit::kSeconds},
                                                       {"ms", TimeUnit::kMilliseconds},
                                                       {"us", TimeUnit::kMicroseconds},
                                                       {"ns", TimeUnit::kNanoseconds}};
const std::pair<const char*, TimeReference> kTimeReferences[] = {
    {"auto", TimeReference::kAuto},
    {"absolute", TimeReference::kAbsolute},
    {"relative", TimeReference::kRelative}};
const std::pair<const char*, LivoxTimeBase> kLivoxTimeBases[] = {
    {"header", LivoxTimeBase::kHeader}, {"timebase", LivoxTimeBase::kTimebase}};
const std::pair<const char*, StampSource> kStampSources[] = {{"auto", StampSource::kAuto},
                                                             {"header", StampSource::kHeader},
                                                             {"receive", StampSource::kReceive}};

}  // namespace

const char* ToString(TimeUnit v) { return NameOf(kTimeUnits, v); }
const char* ToString(TimeReference v) { return NameOf(kTimeReferences, v); }
const char* ToString(LivoxTimeBase v) { return NameOf(kLivoxTimeBases, v); }
const char* ToString(StampSource v) { return NameOf(kStampSources, v); }
bool FromString(const std::string& s, TimeUnit* v) { return ValueOf(kTimeUnits, s, v); }
bool FromString(const std::string& s, TimeReference* v) { return ValueOf(kTimeReferences, s, v); }
bool FromString(const std::string& s, LivoxTimeBase* v) { return ValueOf(kLivoxTimeBases, s, v); }
bool FromString(const std::string& s, StampSource* v) { return ValueOf(kStampSources, s, v); }

}  // namespace limo
