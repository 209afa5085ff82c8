// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Calibration config YAML (ParseConfig over the defaults; a parsed config is dumped and parsed
// again, which must give the same dump). Input: the file.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_util.hpp"
#include "limo/core/error.hpp"
#include "limo/io/config_yaml.hpp"
#include "limo/io/rig_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string dump;
  try {
    const limo::CalibrationConfig config =
        limo::ParseConfig(std::string(limo::fuzz::AsText(data, size)), {}, "fuzz.yaml");
    dump = limo::DumpConfig(config);
  } catch (const limo::Error& e) {
    limo::fuzz::Rejected(e);
    return 0;
  }
  // A valid config must survive its own dump.
  const limo::CalibrationConfig again = limo::ParseConfig(dump, {}, "dump");
  LIMO_FUZZ_CHECK(limo::DumpConfig(again) == dump);
  return 0;
}
