// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "report/png.hpp"

#include <zlib.h>

#include <cstdlib>
#include <limits>

#include "limo/core/error.hpp"

namespace limo::detail {
namespace {

void PutU32(std::string* out, std::uint32_t v) {
  out->push_back(static_cast<char>((v >> 24) & 0xFF));
  out->push_back(static_cast<char>((v >> 16) & 0xFF));
  out->push_back(static_cast<char>((v >> 8) & 0xFF));
  out->push_back(static_cast<char>(v & 0xFF));
}

/// Length, type, data, CRC-32 over type and data.
void PutChunk(std::string* out, const char type[5], const std::string& data) {
  PutU32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out->size();
  out->append(type, 4);
  out->append(data);
  const uLong crc = crc32(0L,
                          reinterpret_cast<const Bytef*>(out->data() + start),
                          static_cast<uInt>(out->size() - start));
  PutU32(out, static_cast<std::uint32_t>(crc));
}

void CheckSize(int width, int height, std::size_t bytes_per_pixel, std::size_t have) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    throw Error(ErrorCode::kInvalidInput,
                "PNG: bad image size " + std::to_string(width) + "x" + std::to_string(height));
  }
  const std::size_t need =
      static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * bytes_per_pixel;
  if (have != need) {
    throw Error(ErrorCode::kInvalidInput,
                "PNG: " + std::to_string(have) + " bytes for a " + std::to_string(width) + "x" +
                    std::to_string(height) + " image (need " + std::to_string(need) + ")");
  }
}

std::string Deflate(const std::string& raw) {
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::string out(size, '\0');
  const int rc = compress2(reinterpret_cast<Bytef*>(out.data()),
                           &size,
                           reinterpret_cast<const Bytef*>(raw.data()),
                           static_cast<uLong>(raw.size()),
                           6);
  if (rc != Z_OK)
    throw Error(ErrorCode::kIo, "PNG: zlib compress failed (" + std::to_string(rc) + ")");
  out.resize(size);
  return out;
}

std::string Ihdr(int width, int height, std::uint8_t colour_type) {
  std::string d;
  PutU32(&d, static_cast<std::uint32_t>(width));
  PutU32(&d, static_cast<std::uint32_t>(height));
  d.push_back(8);  // bit depth
  d.push_back(static_cast<char>(colour_type));
  d.push_back(0);  // deflate
  d.push_back(0);  // adaptive filtering
  d.push_back(0);  // no interlace
  return d;
}

std::string Assemble(const std::string& ihdr,
                     const std::string& plte,
                     const std::string& trns,
                     const std::string& idat) {
  std::string png("\x89PNG\r\n\x1a\n", 8);
  PutChunk(&png, "IHDR", ihdr);
  if (!plte.empty()) PutChunk(&png, "PLTE", plte);
  if (!trns.empty()) PutChunk(&png, "tRNS", trns);
  PutChunk(&png, "IDAT", idat);
  PutChunk(&png, "IEND", std::string());
  return png;
}

int Paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  if (pb <= pc) return b;
  return c;
}

}  // namespace

std::string EncodePngRgba(int width, int height, const std::vector<std::uint8_t>& rgba) {
  CheckSize(width, height, 4, rgba.size());
  const std::size_t stride = static_cast<std::size_t>(width) * 4;
  std::string raw;
  raw.reserve((stride + 1) * static_cast<std::size_t>(height));
  std::string best, trial(stride, '\0');
  for (int row = 0; row < height; ++row) {
    const std::uint8_t* cur = rgba.data() + static_cast<std::size_t>(row) * stride;
    const std::uint8_t* prev = row > 0 ? cur - stride : nullptr;
    long best_score = std::numeric_limits<long>::max();
    int best_filter = 0;
    for (int filter = 0; filter <= 4; ++filter) {
      long score = 0;
      for (std::size_t i = 0; i < stride; ++i) {
        const int x = cur[i];
        const int a = i >= 4 ? cur[i - 4] : 0;
        const int b = prev ? prev[i] : 0;
        const int c = (prev && i >= 4) ? prev[i - 4] : 0;
        int pred = 0;
        switch (filter) {
          case 1:
            pred = a;
            break;
          case 2:
            pred = b;
            break;
          case 3:
            pred = (a + b) / 2;
            break;
          case 4:
            pred = Paeth(a, b, c);
            break;
          default:
            break;
        }
        const auto v = static_cast<std::uint8_t>((x - pred) & 0xFF);
        trial[i] = static_cast<char>(v);
        score += v < 128 ? v : 256 - v;
      }
      if (score < best_score) {
        best_score = score;
        best_filter = filter;
        best = trial;
      }
    }
    raw.push_back(static_cast<char>(best_filter));
    raw.append(best);
  }
  return Assemble(Ihdr(width, height, 6), std::string(), std::string(), Deflate(raw));
}

std::string EncodePngIndexed(int width,
                             int height,
                             const std::vector<std::uint8_t>& indices,
                             const std::vector<PaletteEntry>& palette) {
  CheckSize(width, height, 1, indices.size());
  if (palette.empty() || palette.size() > 256) {
    throw Error(ErrorCode::kInvalidInput,
                "PNG: palette of " + std::to_string(palette.size()) + " entries (1..256)");
  }
  for (const std::uint8_t i : indices) {
    if (i >= palette.size()) {
      throw Error(ErrorCode::kInvalidInput,
                  "PNG: palette index " + std::to_string(i) + " outside the palette of " +
                      std::to_string(palette.size()));
    }
  }
  std::string plte, trns;
  std::size_t last_translucent = 0;
  bool any_translucent = false;
  for (std::size_t i = 0; i < palette.size(); ++i) {
    for (int c = 0; c < 3; ++c) plte.push_back(static_cast<char>(palette[i][c]));
    if (palette[i][3] != 255) {
      any_translucent = true;
      last_translucent = i;
    }
  }
  if (any_translucent) {
    for (std::size_t i = 0; i <= last_translucent; ++i)
      trns.push_back(static_cast<char>(palette[i][3]));
  }
  // Filter type 0 on every row (recommended for palette images).
  const std::size_t stride = static_cast<std::size_t>(width);
  std::string raw;
  raw.reserve((stride + 1) * static_cast<std::size_t>(height));
  for (int row = 0; row < height; ++row) {
    raw.push_back('\0');
    raw.append(
        reinterpret_cast<const char*>(indices.data()) + static_cast<std::size_t>(row) * stride,
        stride);
  }
  return Assemble(Ihdr(width, height, 3), plte, trns, Deflate(raw));
}

std::string Base64(const std::string& bytes) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const std::uint32_t v = (static_cast<std::uint8_t>(bytes[i]) << 16) |
                            (static_cast<std::uint8_t>(bytes[i + 1]) << 8) |
                            static_cast<std::uint8_t>(bytes[i + 2]);
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(kAlphabet[(v >> 6) & 63]);
    out.push_back(kAlphabet[v & 63]);
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    std::uint32_t v = static_cast<std::uint32_t>(static_cast<std::uint8_t>(bytes[i])) << 16;
    if (rest == 2) v |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(bytes[i + 1])) << 8;
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(rest == 2 ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

std::string PngDataUri(const std::string& png) { return "data:image/png;base64," + Base64(png); }

}  // namespace limo::detail
