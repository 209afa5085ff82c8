// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/core/error.hpp"

namespace limo {

const char* ToString(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidConfig:
      return "invalid configuration";
    case ErrorCode::kIo:
      return "i/o error";
    case ErrorCode::kParse:
      return "malformed file";
    case ErrorCode::kInvalidInput:
      return "invalid input data";
    case ErrorCode::kDegenerate:
      return "degenerate scene";
    case ErrorCode::kNotConverged:
      return "not converged";
  }
  return "error";
}

}  // namespace limo
