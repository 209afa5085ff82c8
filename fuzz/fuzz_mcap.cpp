// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The MCAP reader of src/bag/mcap.cpp on bytes in memory (OpenMcapBytes): the whole input is the
// file. Opens it, reads every message, then a window and a topic filter, and counts; checks the
// invariants of a successful read (topic indices, time order, windows).

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "fuzz_util.hpp"
#include "limo/bag/mcap.hpp"
#include "limo/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  try {
    const auto src = limo::bag::OpenMcapBytes("fuzz", std::vector<std::uint8_t>(data, data + size));
    const std::size_t topics = src->topics().size();
    std::vector<std::int64_t> times;
    std::size_t bytes = 0;
    src->Read({}, kMin, kMax, [&](const limo::bag::StoredMessage& m) {
      LIMO_FUZZ_CHECK(m.topic < topics);
      LIMO_FUZZ_CHECK(m.size <= size);
      LIMO_FUZZ_CHECK(m.data != nullptr || m.size == 0);
      LIMO_FUZZ_CHECK(times.empty() || m.log_ns >= times.back());
      for (std::size_t i = 0; i < m.size; ++i) bytes += m.data[i];
      times.push_back(m.log_ns);
      return true;
    });
    (void)src->Count({}, kMin, kMax);  // from the statistics: may disagree with a corrupt file
    if (topics > 0 && !times.empty()) {
      const std::int64_t begin = times[times.size() / 3];
      const std::int64_t end = times[times.size() * 2 / 3];
      std::size_t n = 0;
      src->Read({topics - 1}, begin, end, [&](const limo::bag::StoredMessage& m) {
        LIMO_FUZZ_CHECK(m.topic == topics - 1);
        LIMO_FUZZ_CHECK(m.log_ns >= begin && m.log_ns <= end);
        return ++n < 1000;
      });
      (void)src->Count({topics - 1}, begin, end);
    }
    (void)src->warnings();
  } catch (const limo::Error& e) {
    limo::fuzz::Rejected(e);
  }
  return 0;
}
