// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief A minimal PNG encoder (zlib deflate, CRC-32 per chunk) and base64 data URIs, for the
/// report's raster cloud views.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace limo::detail {

/// @brief One RGBA palette entry.
using PaletteEntry = std::array<std::uint8_t, 4>;

/// @brief 8-bit RGBA image (row-major, 4 bytes per pixel, top row first) as a PNG file.
/// Rows use the adaptive filter choice (minimum sum of absolute differences).
/// @throws limo::Error(kInvalidInput) on a bad size, kIo if zlib fails.
std::string EncodePngRgba(int width, int height, const std::vector<std::uint8_t>& rgba);

/// @brief 8-bit indexed-colour image (one palette index per pixel) as a PNG file, with a tRNS
/// chunk when some palette entry is not opaque.
/// @throws limo::Error(kInvalidInput) on a bad size, palette or index, kIo if zlib fails.
std::string EncodePngIndexed(int width,
                             int height,
                             const std::vector<std::uint8_t>& indices,
                             const std::vector<PaletteEntry>& palette);

/// @brief Standard base64 (RFC 4648, with padding).
std::string Base64(const std::string& bytes);

/// @brief "data:image/png;base64,..." of a PNG file.
std::string PngDataUri(const std::string& png);

}  // namespace limo::detail
