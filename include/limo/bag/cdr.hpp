// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief OMG CDR (XCDR1), the serialisation of ROS 2 messages, on bytes: a bounds-checked
/// reader and a writer. No DDS or ROS 2 library is used.
///
/// A message starts with a 4-byte encapsulation header: byte 0 is 0, byte 1 the kind (0x00
/// CDR big-endian, 0x01 CDR little-endian; the parameter-list and XCDR2 kinds are rejected),
/// bytes 2-3 options (ignored). Every primitive is aligned to its size (8-byte types to 8),
/// counted from the byte after the header. A string is a uint32 length that counts a closing
/// NUL, the bytes, then the NUL; a sequence `T[]` is a uint32 count and the elements; a fixed
/// array `T[N]` has no count; a struct has no tail padding.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace limo::bag {

/// Bounds-checked reader of one CDR message: any read past the end, a kind other than plain
/// CDR, a string without its NUL throws limo::Error(kParse). Big-endian messages are
/// byte-swapped on read.
class CdrReader {
 public:
  /// `data` is the whole message, encapsulation header included.
  CdrReader(const std::uint8_t* data, std::size_t size);

  bool big_endian() const { return swap_; }
  /// True when multi-byte values in the message need a byte swap on this (little-endian) host.
  bool swapped() const { return swap_; }

  std::uint8_t U8();
  bool Bool() { return U8() != 0; }
  std::uint16_t U16();
  std::uint32_t U32();
  std::uint64_t U64();
  std::int32_t I32() { return static_cast<std::int32_t>(U32()); }
  float F32();
  double F64();
  /// A string (the NUL is checked and dropped). A length of 0, which no conforming writer
  /// produces, is read as "".
  std::string String();
  /// A uint32 sequence count, checked against the bytes left (each element >= min_bytes).
  std::uint32_t Count(std::size_t min_element_bytes);
  /// Returns a pointer to the next n bytes and skips them (no alignment).
  const std::uint8_t* Take(std::size_t n);
  /// Skips the padding up to a multiple of n (1, 2, 4 or 8) from the start of the body.
  void Align(std::size_t n);
  /// Offset from the byte after the encapsulation header.
  std::size_t offset() const { return pos_; }
  std::size_t remaining() const { return size_ - pos_; }

 private:
  void Need(std::size_t n) const;
  const std::uint8_t* data_;  ///< the body, after the encapsulation header
  std::size_t size_;          ///< bytes of the body
  std::size_t pos_ = 0;
  bool swap_ = false;
};

/// Writer of little-endian CDR (header 00 01 00 00), padding with zeros: the inverse of
/// CdrReader, for the messages limo writes itself.
class CdrWriter {
 public:
  CdrWriter() : bytes_{0x00, 0x01, 0x00, 0x00} {}
  void U8(std::uint8_t v) { bytes_.push_back(v); }
  void Bool(bool v) { bytes_.push_back(v ? 1 : 0); }
  void U16(std::uint16_t v) { Aligned(&v, 2); }
  void U32(std::uint32_t v) { Aligned(&v, 4); }
  void U64(std::uint64_t v) { Aligned(&v, 8); }
  void I32(std::int32_t v) { Aligned(&v, 4); }
  void F32(float v) { Aligned(&v, 4); }
  void F64(double v) { Aligned(&v, 8); }
  /// Length (with the NUL), bytes, NUL.
  void String(const std::string& s) {
    U32(static_cast<std::uint32_t>(s.size() + 1));
    Put(s.data(), s.size());
    bytes_.push_back(0);
  }
  /// Zero padding up to a multiple of n from the start of the body.
  void Align(std::size_t n) {
    const std::size_t body = bytes_.size() - 4;
    if (body % n) bytes_.resize(bytes_.size() + n - body % n, 0);
  }
  /// Raw bytes, not aligned.
  void Put(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    bytes_.insert(bytes_.end(), b, b + n);
  }
  /// Offset from the byte after the encapsulation header.
  std::size_t offset() const { return bytes_.size() - 4; }
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  void Aligned(const void* p, std::size_t n) {
    Align(n);
    Put(p, n);  // x86-64 and aarch64 are little-endian
  }
  std::vector<std::uint8_t> bytes_;
};

/// The name of an encapsulation kind (byte 1 of the header), e.g. "CDR_LE", "PL_CDR_LE",
/// "CDR2_LE (XCDR2)"; "unknown" for others.
const char* CdrKindName(std::uint8_t kind);

}  // namespace limo::bag
