// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Private helpers shared by the PCD, PLY and CSV readers/writers (not installed).

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "limo/core/error.hpp"
#include "limo/core/types.hpp"
#include "limo/io/encoder_csv.hpp"
#include "limo/io/files.hpp"
#include "limo/io/point_cloud.hpp"

namespace limo::detail {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the binary readers assume a little-endian host");

/// @brief Scalar types of PCD fields and PLY properties.
enum class Scalar : std::uint8_t {
  kInvalid,
  kI8,
  kU8,
  kI16,
  kU16,
  kI32,
  kU32,
  kI64,
  kU64,
  kF32,
  kF64
};

/// @brief Size in bytes (0 for kInvalid).
std::size_t ScalarSize(Scalar s);
/// @brief True for kF32 / kF64.
bool IsFloat(Scalar s);
/// @brief PCD TYPE letter + SIZE to a scalar (kInvalid if not one of F4 F8 U1..U8 I1..I8).
Scalar PcdScalar(char type, std::size_t size);

/// @brief The five per-point quantities a reader extracts.
enum Slot : int { kX = 0, kY, kZ, kIntensity, kTime, kNumSlots };

/// @brief A strided column of one scalar type inside a byte buffer.
struct Column {
  const unsigned char* base = nullptr;  ///< first element
  std::size_t stride = 0;               ///< bytes between consecutive elements
  Scalar type = Scalar::kInvalid;       ///< kInvalid: the field is absent
};
using Columns = std::array<Column, kNumSlots>;

/// @brief Name and type of one field declared by a file header.
struct FieldDecl {
  std::string name;
  Scalar type = Scalar::kInvalid;
};

/// @brief Which declared field feeds each slot (-1: absent).
struct FieldChoice {
  std::array<int, kNumSlots> field{-1, -1, -1, -1, -1};
};

/// @brief Picks x y z, intensity and the time field. Throws kInvalidInput when x/y/z are missing
/// or when a time field is required (or explicitly named) but absent, kParse when a chosen field
/// has an unsupported type.
FieldChoice ChooseFields(const std::string& path,
                         const std::vector<FieldDecl>& fields,
                         const PointReadOptions& options);

/// @brief Decodes the chosen columns of `n` points, converts times to seconds, drops zero and
/// non-finite points and fills the field/unit/drop statistics of `info` (must be non-null).
Scan AssembleScan(std::size_t n,
                  const Columns& columns,
                  const std::string& time_name,
                  const PointReadOptions& options,
                  PointReadInfo* info);

/// @brief Ascii rows: for each token of a row, the slot it feeds (-1: skipped).
struct AsciiLayout {
  std::size_t tokens_per_row = 0;
  std::vector<int> slot_of_token;
  std::array<Scalar, kNumSlots> slot_type{};  ///< declared type of each fed slot
  std::array<std::string, kNumSlots> slot_name;
  bool allow_trailing = false;  ///< tolerate non-blank lines after the last row
};

/// @brief Parsed ascii columns: one 8-byte slot per value (double, int64 or uint64).
struct AsciiColumns {
  std::array<std::vector<std::uint64_t>, kNumSlots> values;
  std::array<Scalar, kNumSlots> type{};  ///< kF64, kI64 or kU64 (kInvalid: not fed)
  /// @brief Strided views of the parsed values.
  Columns View() const;
};

/// @brief Parses `n` whitespace-separated rows of `bytes` starting at `offset`, which is on
/// line `first_line` (1-based). Blank lines are skipped. Throws kParse naming line and field.
AsciiColumns ParseAsciiRows(const std::string& path,
                            std::string_view bytes,
                            std::size_t offset,
                            std::size_t first_line,
                            std::size_t n,
                            const AsciiLayout& layout);

/// @brief One header line split into whitespace-separated tokens.
std::vector<std::string_view> SplitWords(std::string_view line);
/// @brief Strict unsigned integer parse of a whole token.
bool ParseUint(std::string_view token, std::uint64_t* value);
/// @brief Strict floating-point parse of a whole token (accepts a leading '+', nan, inf).
bool ParseDouble(std::string_view token, double* value);
/// @brief Removes leading and trailing spaces, tabs and '\r'.
std::string_view Trim(std::string_view s);
/// @brief The fields' names joined by spaces, for error messages.
std::string JoinNames(const std::vector<FieldDecl>& fields);

/// @brief At most 40 bytes of `s`, non-printable bytes as \xNN, for error messages.
std::string Printable(std::string_view s);
/// @brief Throws Error(kParse, "<path>: <what>").
[[noreturn]] void ThrowParse(const std::string& path, const std::string& what);

/// @brief Asks the kernel (Linux) to back a large, not yet touched buffer with transparent huge
/// pages: first-touch page faults dominate loading big clouds on some virtual machines.
void AdviseHugePages(const void* data, std::size_t bytes);

/// @brief Throws kInvalidInput unless intensity/times are empty or one per point.
void CheckScanForWrite(const std::string& path, const Scan& scan);
/// @brief Appends one ascii row per point: x y z [intensity] [t], shortest round-trip digits.
void AppendAsciiRows(const Scan& scan, std::string* out);
/// @brief Appends packed little-endian records: x y z f32, [intensity f32], [t f64].
void AppendBinaryRecords(const Scan& scan, std::string* out);

/// @brief PCD / PLY header for `points` points with x y z [intensity] [t].
std::string PcdHeaderText(std::size_t points, bool has_i, bool has_t, const char* data);
std::string PlyHeaderText(std::size_t points, bool has_i, bool has_t, const char* format);
/// @brief A temporary path next to `path` (same directory, unique per call).
std::string TempPathFor(const std::string& path);

/// @brief PCD reader on an in-memory file (`info` must be non-null).
Scan ReadPcd(const std::string& path,
             std::string_view bytes,
             const PointReadOptions& options,
             PointReadInfo* info);
/// @brief PLY reader on an in-memory file (`info` must be non-null).
Scan ReadPly(const std::string& path,
             std::string_view bytes,
             const PointReadOptions& options,
             PointReadInfo* info);
/// @brief Encoder CSV reader on an in-memory file (ReadEncoderCsv on a file's bytes); `path`
/// names the source in error messages.
EncoderSamples ParseEncoderCsv(const std::string& path, std::string_view text);
/// @brief Encodes a whole PCD file (format must be a kPcd* value).
std::string EncodePcd(const std::string& path, const Scan& scan, CloudFormat format);
/// @brief Encodes a whole PLY file (format must be a kPly* value).
std::string EncodePly(const std::string& path, const Scan& scan, CloudFormat format);

}  // namespace limo::detail
