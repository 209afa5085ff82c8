// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Tests of the live assembly (tests/test_live.cpp, ros/test/test_live.cpp,
// ros2/test/test_node.cpp): the points of an assembled cloud (x y z intensity float32, time
// float32, ring uint16: bag::AssembleFrame's layout) against the expected ones -- x y z within
// float rounding of a metres-scale coordinate (the live encoder history unwraps from a later
// sample than a whole bag's), intensity, time and ring exact.

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace limo::test {

inline void ExpectSamePoints(const std::uint8_t* expected,
                             const std::uint8_t* actual,
                             std::size_t width,
                             std::size_t point_step,
                             std::size_t frame) {
  for (std::size_t i = 0; i < width; ++i) {
    const std::uint8_t* pe = expected + i * point_step;
    const std::uint8_t* pa = actual + i * point_step;
    for (int c = 0; c < 3; ++c) {
      float ve = 0, va = 0;
      std::memcpy(&ve, pe + 4 * c, 4);
      std::memcpy(&va, pa + 4 * c, 4);
      ASSERT_NEAR(va, ve, 1e-5f + 1e-6f * std::fabs(ve)) << "frame " << frame << " point " << i;
    }
    ASSERT_EQ(std::memcmp(pe + 12, pa + 12, point_step - 12), 0)
        << "frame " << frame << " point " << i;
  }
}

}  // namespace limo::test
