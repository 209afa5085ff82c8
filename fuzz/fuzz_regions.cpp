// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Region YAML (ReadRegions on text). Input: the file.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "eval/internal.hpp"
#include "fuzz_util.hpp"
#include "limo/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const std::vector<limo::PlaneRegion> regions =
        limo::detail::ParseRegions(std::string(limo::fuzz::AsText(data, size)), "fuzz.yaml");
    for (const limo::PlaneRegion& r : regions) {
      LIMO_FUZZ_CHECK(!r.name.empty());
      LIMO_FUZZ_CHECK(r.center.allFinite() && r.axes.allFinite() && r.half_size.allFinite());
      LIMO_FUZZ_CHECK(r.half_size.minCoeff() > 0.0);
      LIMO_FUZZ_CHECK(r.Contains(r.center));
    }
  } catch (const limo::Error& e) {
    limo::fuzz::Rejected(e);
  }
  return 0;
}
