// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief printf-style formatting into a std::string: the one formatting helper of the project
/// (messages, hints, warnings, report cells), checked by the compiler like printf.

#include <string>

namespace limo {

/// @brief The printf formatting of `fmt` and its arguments, of any length.
std::string Format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace limo
