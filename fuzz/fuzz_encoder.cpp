// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Encoder CSV reader (ReadEncoderCsv on bytes). Input: the file.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "fuzz_util.hpp"
#include "io/internal.hpp"
#include "limo/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const limo::EncoderSamples s =
        limo::detail::ParseEncoderCsv("fuzz.csv", limo::fuzz::AsText(data, size));
    LIMO_FUZZ_CHECK(s.times.size() == s.angles.size());
    LIMO_FUZZ_CHECK(s.times.size() >= 2);
    for (std::size_t i = 0; i < s.times.size(); ++i) {
      LIMO_FUZZ_CHECK(std::isfinite(s.times[i]) && std::isfinite(s.angles[i]));
      if (i > 0) LIMO_FUZZ_CHECK(s.times[i] > s.times[i - 1]);
    }
  } catch (const limo::Error& e) {
    limo::fuzz::Rejected(e);
  }
  return 0;
}
