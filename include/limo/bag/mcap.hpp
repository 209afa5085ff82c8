// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief MCAP files (https://mcap.dev/spec), written to the specification with no MCAP
/// library: chunked or not, chunks compressed with zstd, lz4 (LZ4 frame format) or not at all,
/// with or without the summary and indexes. Every read is bounds-checked; CRCs are checked where
/// the file has them. A file without a summary (an interrupted recording) is read by scanning
/// its records: what is complete is read and a warning says what was not.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "limo/bag/storage.hpp"

namespace limo::bag {

/// Opens an MCAP file (throws kIo, kParse).
std::unique_ptr<MessageSource> OpenMcap(const std::string& path);
/// The same reader over bytes in memory (`name` is used in messages): for the fuzzers and tests.
std::unique_ptr<MessageSource> OpenMcapBytes(const std::string& name,
                                             std::vector<std::uint8_t> bytes);
/// Writes an MCAP file at `path` (profile "ros2", `ros2msg` schemas from each topic's
/// definition, message encoding per topic "cdr" or "ros1", chunks of options.chunk_bytes
/// compressed per options.compression (default zstd), message indexes, chunk indexes,
/// statistics, summary offsets and CRCs). Written to a temporary name beside `path` and renamed
/// by Finish(). options.rosbag2_directory is ignored; options.chunk_bytes 0 writes the messages
/// unchunked (in the data section, with the summary but no chunk or message indexes).
std::unique_ptr<MessageSink> CreateMcap(const std::string& path, const SinkOptions& options = {});

/// True when `bytes` starts with the MCAP magic.
bool HasMcapMagic(const std::uint8_t* bytes, std::size_t size);

}  // namespace limo::bag
