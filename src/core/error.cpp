// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/core/error.hpp"

#include "limo/core/enum_names.hpp"

namespace limo {
namespace {

constexpr std::pair<const char*, ErrorCode> kErrorCodeNames[] = {
    {"invalid configuration", ErrorCode::kInvalidConfig},
    {"i/o error", ErrorCode::kIo},
    {"malformed file", ErrorCode::kParse},
    {"invalid input data", ErrorCode::kInvalidInput},
    {"degenerate scene", ErrorCode::kDegenerate},
    {"not converged", ErrorCode::kNotConverged},
};

}  // namespace

const char* ToString(ErrorCode code) { return detail::NameOf(kErrorCodeNames, code, "error"); }

}  // namespace limo
