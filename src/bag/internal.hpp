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
}  // namespace limo
