// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Validation of parameter structs: every problem is collected, then all are reported in
/// one limo::Error(kInvalidConfig), so a user fixes a config file in one round.

#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "limo/core/error.hpp"

namespace limo {

/// @brief Collects failed checks of one config (`what` names it in the message).
class Problems {
 public:
  explicit Problems(std::string what) : what_(std::move(what)) {}
  void Check(bool ok, const std::string& problem) {
    if (!ok) list_.push_back(problem);
  }
  /// Throws Error(kInvalidConfig) listing every failed check, if any.
  void ThrowIfAny() const {
    if (list_.empty()) return;
    std::ostringstream os;
    os << "invalid " << what_ << ":";
    for (const auto& p : list_) os << "\n  - " << p;
    throw Error(ErrorCode::kInvalidConfig, os.str());
  }

 private:
  std::string what_;
  std::vector<std::string> list_;
};

}  // namespace limo
