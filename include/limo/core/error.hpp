// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The library's single error type. The library never prints, aborts or exits: every
/// failure reaches the caller as a `limo::Error` carrying an `ErrorCode`, and the CLI maps each
/// code to its own exit status.

#include <stdexcept>
#include <string>

namespace limo {

/// @brief What kind of failure happened. Values are stable: the CLI derives exit codes from them.
enum class ErrorCode {
  kInvalidConfig = 1,  ///< A configuration value is out of range or inconsistent.
  kIo = 2,             ///< A file could not be opened, read or written.
  kParse = 3,          ///< A file is malformed, truncated or of an unsupported layout.
  kInvalidInput = 4,   ///< Data are readable but unusable (NaNs, empty, mismatched streams).
  kDegenerate = 5,     ///< The scene or motion cannot constrain the calibration.
  kNotConverged = 6,   ///< The solver failed to produce a usable solution.
};

/// @brief Short lower-case name of a code ("invalid config", "io", ...).
const char* ToString(ErrorCode code);

/// @brief Exception thrown by every library entry point on failure.
class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  /// @brief The failure class.
  ErrorCode code() const noexcept { return code_; }

 private:
  ErrorCode code_;
};

}  // namespace limo
