// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// PCD reader (ascii, binary, binary_compressed). Input: one option byte (fuzz_util.hpp
// PointOptions), then the file.

#include <cstddef>
#include <cstdint>

#include "fuzz_util.hpp"
#include "io/internal.hpp"
#include "limo/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const limo::PointReadOptions options = limo::fuzz::PointOptions(data[0]);
  limo::PointReadInfo info;
  try {
    const limo::Scan scan =
        limo::detail::ReadPcd("fuzz.pcd", limo::fuzz::AsText(data + 1, size - 1), options, &info);
    limo::fuzz::CheckScan(scan, info);
  } catch (const limo::Error& e) {
    limo::fuzz::Rejected(e);
  }
  return 0;
}
