// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The CDR (XCDR1) reader of ROS 2 messages: the encapsulation header, aligned and
// bounds-checked primitives, strings and sequence counts, big-endian messages byte-swapped.
#include "limo/bag/cdr.hpp"

#include "limo/core/error.hpp"

namespace limo::bag {

namespace {

constexpr std::size_t kHeaderBytes = 4;

template <class T>
T LoadSwapped(const std::uint8_t* p, bool swap) {
  if (!swap) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
  }
  std::uint8_t b[sizeof(T)];
  for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = p[sizeof(T) - 1 - i];
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

std::string Hex2(std::uint8_t v) {
  static const char kDigits[] = "0123456789abcdef";
  return std::string("0x") + kDigits[v >> 4] + kDigits[v & 15];
}

}  // namespace

const char* CdrKindName(std::uint8_t kind) {
  switch (kind) {
    case 0x00:
      return "CDR_BE";
    case 0x01:
      return "CDR_LE";
    case 0x02:
      return "PL_CDR_BE (parameter list)";
    case 0x03:
      return "PL_CDR_LE (parameter list)";
    case 0x06:
      return "CDR2_BE (XCDR2)";
    case 0x07:
      return "CDR2_LE (XCDR2)";
    case 0x08:
      return "D_CDR2_BE (XCDR2 delimited)";
    case 0x09:
      return "D_CDR2_LE (XCDR2 delimited)";
    case 0x0a:
      return "PL_CDR2_BE (XCDR2 parameter list)";
    case 0x0b:
      return "PL_CDR2_LE (XCDR2 parameter list)";
    default:
      return "unknown";
  }
}

CdrReader::CdrReader(const std::uint8_t* data, std::size_t size) {
  if (size < kHeaderBytes) {
    throw Error(ErrorCode::kParse,
                "CDR message truncated: " + std::to_string(size) +
                    " bytes, shorter than its 4-byte encapsulation header");
  }
  if (data[0] != 0) {
    throw Error(ErrorCode::kParse,
                "not a CDR message: its encapsulation header starts " + Hex2(data[0]) + " " +
                    Hex2(data[1]) + " (plain CDR starts 0x00 0x00 or 0x00 0x01)");
  }
  if (data[1] > 0x01) {
    throw Error(ErrorCode::kParse,
                "CDR message has encapsulation kind " + Hex2(data[1]) + " " + CdrKindName(data[1]) +
                    "; only plain CDR (XCDR1: 0x00 CDR_BE, 0x01 CDR_LE), as ROS 2 writes it, is "
                    "supported");
  }
  swap_ = data[1] == 0x00;
  data_ = data + kHeaderBytes;
  size_ = size - kHeaderBytes;
}

void CdrReader::Need(std::size_t n) const {
  if (n > size_ - pos_) {
    throw Error(ErrorCode::kParse,
                "CDR message truncated: needs " + std::to_string(n) + " bytes at offset " +
                    std::to_string(pos_ + kHeaderBytes) + " of " +
                    std::to_string(size_ + kHeaderBytes));
  }
}

void CdrReader::Align(std::size_t n) {
  const std::size_t pad = (n - pos_ % n) % n;
  if (pad == 0) return;
  Need(pad);
  pos_ += pad;
}

const std::uint8_t* CdrReader::Take(std::size_t n) {
  Need(n);
  const std::uint8_t* p = data_ + pos_;
  pos_ += n;
  return p;
}

std::uint8_t CdrReader::U8() {
  Need(1);
  return data_[pos_++];
}

std::uint16_t CdrReader::U16() {
  Align(2);
  return LoadSwapped<std::uint16_t>(Take(2), swap_);
}

std::uint32_t CdrReader::U32() {
  Align(4);
  return LoadSwapped<std::uint32_t>(Take(4), swap_);
}

std::uint64_t CdrReader::U64() {
  Align(8);
  return LoadSwapped<std::uint64_t>(Take(8), swap_);
}

float CdrReader::F32() {
  Align(4);
  return LoadSwapped<float>(Take(4), swap_);
}

double CdrReader::F64() {
  Align(8);
  return LoadSwapped<double>(Take(8), swap_);
}

std::uint32_t CdrReader::Count(std::size_t min_element_bytes) {
  const std::uint32_t n = U32();
  const std::size_t at = pos_ - 4 + kHeaderBytes;
  if (min_element_bytes > 0 && n > remaining() / min_element_bytes) {
    throw Error(ErrorCode::kParse,
                "CDR message corrupt: a sequence at offset " + std::to_string(at) + " claims " +
                    std::to_string(n) + " elements but only " + std::to_string(remaining()) +
                    " bytes follow");
  }
  return n;
}

std::string CdrReader::String() {
  const std::size_t at = pos_;
  const std::uint32_t n = Count(1);
  if (n == 0) return std::string();  // lenient: conforming writers write 1 (the NUL alone)
  const std::uint8_t* p = Take(n);
  if (p[n - 1] != 0) {
    throw Error(ErrorCode::kParse,
                "CDR message corrupt: the string at offset " + std::to_string(at + kHeaderBytes) +
                    " (" + std::to_string(n) + " bytes) does not end with a NUL");
  }
  return std::string(reinterpret_cast<const char*>(p), n - 1);
}

}  // namespace limo::bag
