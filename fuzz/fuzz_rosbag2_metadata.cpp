// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Fuzz target: rosbag2 metadata.yaml (ParseRosbag2Metadata) on arbitrary text. A parse either
// throws limo::Error or gives metadata that writes and parses back to the same counts.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_util.hpp"
#include "limo/bag/rosbag2.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(limo::fuzz::AsText(data, size));
  limo::bag::Rosbag2Metadata m;
  try {
    m = limo::bag::ParseRosbag2Metadata(text, "metadata.yaml");
  } catch (const limo::Error& e) {
    limo::fuzz::Rejected(e);
    return 0;
  }
  LIMO_FUZZ_CHECK(m.version >= 4 && m.version <= 9);
  // What parsed writes; what it writes parses back to the same structure (a qos text that is
  // not a YAML list may be refused by the writer of version 9).
  std::string again;
  try {
    again = limo::bag::WriteRosbag2Metadata(m);
  } catch (const limo::Error& e) {
    limo::fuzz::Rejected(e);
    return 0;
  }
  const limo::bag::Rosbag2Metadata back = limo::bag::ParseRosbag2Metadata(again, "again");
  LIMO_FUZZ_CHECK(back.version == m.version);
  LIMO_FUZZ_CHECK(back.storage_identifier == m.storage_identifier);
  LIMO_FUZZ_CHECK(back.relative_file_paths == m.relative_file_paths);
  LIMO_FUZZ_CHECK(back.topics.size() == m.topics.size());
  LIMO_FUZZ_CHECK(back.message_count == m.message_count);
  for (std::size_t i = 0; i < m.topics.size(); ++i) {
    LIMO_FUZZ_CHECK(back.topics[i].name == m.topics[i].name);
    LIMO_FUZZ_CHECK(back.topics[i].type == m.topics[i].type);
    LIMO_FUZZ_CHECK(back.topics[i].message_count == m.topics[i].message_count);
  }
  return 0;
}
