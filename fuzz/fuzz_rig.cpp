// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Rig YAML (ParseRig). Input: the file.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_util.hpp"
#include "limo/core/error.hpp"
#include "limo/io/rig_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const limo::Rig rig = limo::ParseRig(std::string(limo::fuzz::AsText(data, size)), "fuzz.yaml");
    const limo::Extrinsic& e = rig.extrinsic;
    LIMO_FUZZ_CHECK(std::isfinite(e.roll_rad) && std::isfinite(e.pitch_rad) &&
                    std::isfinite(e.yaw_rad) && e.translation.allFinite());
    LIMO_FUZZ_CHECK(rig.motor.sign == 1 || rig.motor.sign == -1);
  } catch (const limo::Error& e) {
    limo::fuzz::Rejected(e);
  }
  return 0;
}
