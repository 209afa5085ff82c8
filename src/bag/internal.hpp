// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Shared by the bag layer's reading and writing files (private).

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "limo/bag/bag.hpp"
#include "limo/bag/messages.hpp"
#include "limo/bag/storage.hpp"

namespace limo {

struct BagReader::Impl {
  std::unique_ptr<bag::MessageSource> source;
  BagSummary summary;
  std::map<std::string, std::size_t> index;  ///< topic name -> index in source->topics()
  /// The stored topic named `name` (throws kInvalidInput if there is none).
  const bag::StoredTopic& Topic(const std::string& name, std::size_t* at = nullptr) const;
};

namespace detail {

std::string Where(const std::string& path, const std::string& what);

}  // namespace detail

namespace bag {

/// Converts the messages of one topic between ROS 1 serialisation and CDR, by its definition.
class Transcoder {
 public:
  virtual ~Transcoder() = default;
  /// The topic as the output declares it (type name, encoding, definition, MD5 converted).
  virtual const StoredTopic& output_topic() const = 0;
  /// Converts one message (throws kParse when it does not match the definition).
  virtual void Convert(const std::uint8_t* data,
                       std::size_t size,
                       std::vector<std::uint8_t>* out) const = 0;
};

/// A converter of `topic` to `encoding`, or null with `why` set when there can be none (no
/// definition stored, a type the converter does not know).
std::unique_ptr<Transcoder> MakeTranscoder(const StoredTopic& topic,
                                           MessageEncoding encoding,
                                           std::string* why);

}  // namespace bag
}  // namespace limo
