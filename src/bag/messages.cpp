// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The message decoders and encoders on bytes, for ROS 1 serialisation and ROS 2 CDR: each
// message is written once, as a template over the reader (ByteReader or CdrReader) or the
// writer, whose Align() is a no-op in ROS 1 and whose ReadHeader/WriteHeader overloads know
// each ROS's std_msgs/Header. Also the ROS 2 type recognition and the table of the types limo
// writes (MD5s, ROS 1 definitions, ROS 2 schemas).
#include "limo/bag/messages.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <type_traits>
#include <utility>

#include "limo/bag/point_cloud2.hpp"
#include "limo/core/error.hpp"

namespace limo::bag {

// ---------------------------------------------------------------------------------------------
// Bytes.
// ---------------------------------------------------------------------------------------------

void ByteReader::Need(std::size_t n) const {
  if (n > size_ - pos_) {
    throw Error(ErrorCode::kParse,
                "message truncated: needs " + std::to_string(n) + " bytes at offset " +
                    std::to_string(pos_) + " of " + std::to_string(size_));
  }
}

namespace {

template <class T>
T Load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));  // x86-64 and aarch64 are little-endian, as ROS1 is
  return v;
}

/// Load, byte-swapped when kSwap (big-endian data).
template <bool kSwap, class T>
T LoadAs(const std::uint8_t* p) {
  if constexpr (!kSwap) {
    return Load<T>(p);
  } else {
    std::uint8_t b[sizeof(T)];
    for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = p[sizeof(T) - 1 - i];
    return Load<T>(b);
  }
}

/// True for the CDR reader and writer.
template <class T>
constexpr bool kIsCdr = std::is_same_v<T, CdrReader> || std::is_same_v<T, CdrWriter>;

/// Calls f(reader) with the reader of `encoding` over the message (one decoder for both).
template <class F>
decltype(auto) WithReader(MessageEncoding encoding,
                          const std::uint8_t* data,
                          std::size_t size,
                          F&& f) {
  if (encoding == MessageEncoding::kCdr) {
    CdrReader r(data, size);
    return f(r);
  }
  ByteReader r(data, size);
  return f(r);
}

/// Calls f(std::integral_constant<bool, swap>) so that hot loops are compiled per byte order.
template <class F>
void WithByteOrder(bool swap, F&& f) {
  if (swap) {
    f(std::true_type{});
  } else {
    f(std::false_type{});
  }
}

}  // namespace

std::uint8_t ByteReader::U8() {
  Need(1);
  return data_[pos_++];
}
std::uint16_t ByteReader::U16() { return Load<std::uint16_t>(Take(2)); }
std::uint32_t ByteReader::U32() { return Load<std::uint32_t>(Take(4)); }
std::uint64_t ByteReader::U64() { return Load<std::uint64_t>(Take(8)); }
float ByteReader::F32() { return Load<float>(Take(4)); }
double ByteReader::F64() { return Load<double>(Take(8)); }

const std::uint8_t* ByteReader::Take(std::size_t n) {
  Need(n);
  const std::uint8_t* p = data_ + pos_;
  pos_ += n;
  return p;
}

std::uint32_t ByteReader::Count(std::size_t min_element_bytes) {
  const std::size_t at = pos_;
  const std::uint32_t n = U32();
  if (min_element_bytes > 0 && n > remaining() / min_element_bytes) {
    throw Error(ErrorCode::kParse,
                "message corrupt: an array at offset " + std::to_string(at) + " claims " +
                    std::to_string(n) + " elements but only " + std::to_string(remaining()) +
                    " bytes follow");
  }
  return n;
}

std::string ByteReader::String() {
  const std::uint32_t n = Count(1);
  const std::uint8_t* p = Take(n);
  return std::string(reinterpret_cast<const char*>(p), n);
}

double ToSeconds(std::uint32_t sec, std::uint32_t nsec) {
  return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);
}

Header ReadHeader(ByteReader* r) {
  Header h;
  h.seq = r->U32();
  const std::uint32_t sec = r->U32();
  const std::uint32_t nsec = r->U32();
  h.stamp_s = ToSeconds(sec, nsec);
  h.frame_id = r->String();
  return h;
}

Header ReadHeader(CdrReader* r) {
  Header h;
  const std::int32_t sec = r->I32();
  const std::uint32_t nsec = r->U32();
  h.stamp_s = static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);
  h.frame_id = r->String();
  return h;
}

// ---------------------------------------------------------------------------------------------
// LiDAR.
// ---------------------------------------------------------------------------------------------

namespace {

constexpr std::size_t kLivoxPointBytes = 19;  // u32 offset_time, 3 x f32, 3 x u8

void AddPoint(LidarFrame* f, float x, float y, float z, double t, float intensity, int ring) {
  if (x == 0.0f && y == 0.0f && z == 0.0f) {
    ++f->dropped_zero;
    return;
  }
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !std::isfinite(t)) {
    ++f->dropped_nonfinite;
    return;
  }
  f->scan.points.emplace_back(x, y, z);
  f->scan.times.push_back(t);
  f->scan.intensity.push_back(intensity);
  f->ring.push_back(static_cast<std::uint16_t>(std::clamp(ring, 0, 65535)));
}

void Reserve(LidarFrame* f, std::size_t n) {
  f->scan.points.reserve(n);
  f->scan.times.reserve(n);
  f->scan.intensity.reserve(n);
  f->ring.reserve(n);
}

void ResetFrame(LidarFrame* f) {
  f->scan.points.clear();
  f->scan.times.clear();
  f->scan.intensity.clear();
  f->ring.clear();
  f->dropped_zero = 0;
  f->dropped_nonfinite = 0;
}

double UnitScale(TimeUnit u) {
  switch (u) {
    case TimeUnit::kMilliseconds:
      return 1e-3;
    case TimeUnit::kMicroseconds:
      return 1e-6;
    case TimeUnit::kNanoseconds:
      return 1e-9;
    case TimeUnit::kAuto:
    case TimeUnit::kSeconds:
      break;
  }
  return 1.0;
}

const char* UnitName(double scale) {
  if (scale == 1e-3) return "ms";
  if (scale == 1e-6) return "us";
  if (scale == 1e-9) return "ns";
  return "s";
}

}  // namespace

namespace {

template <class Reader>
void LivoxCustom(Reader& r, const LidarStream& lidar, LidarDecodeState* state, LidarFrame* frame) {
  // CDR aligns each point's offset_time to 4: 19 bytes and one of padding, none after the last.
  constexpr std::size_t kStride = kIsCdr<Reader> ? 20 : kLivoxPointBytes;
  const Header h = ReadHeader(&r);
  const std::uint64_t timebase_ns = r.U64();
  r.U32();    // point_num: the array's own length is authoritative
  r.Take(4);  // lidar_id, rsvd[3]
  const std::uint32_t n = r.Count(kLivoxPointBytes);
  frame->stamp_s = h.stamp_s;
  const bool use_timebase = lidar.livox_time_base == LivoxTimeBase::kTimebase;
  // Split the base into whole seconds and a remainder so that adding nanosecond offsets keeps
  // full double precision.
  const double base = use_timebase ? static_cast<double>(timebase_ns / 1000000000ULL) +
                                         1e-9 * static_cast<double>(timebase_ns % 1000000000ULL)
                                   : h.stamp_s;
  if (!state->decided) {
    state->decided = true;
    state->time = {"offset_time",
                   "uint32",
                   "ns",
                   use_timebase ? "relative to timebase" : "relative to header.stamp"};
  }
  Reserve(frame, n);
  const std::uint8_t* const points =
      r.Take(n == 0 ? 0 : (static_cast<std::size_t>(n) - 1) * kStride + kLivoxPointBytes);
  WithByteOrder(r.swapped(), [&](auto swap) {
    constexpr bool kSwap = decltype(swap)::value;
    const std::uint8_t* p = points;
    for (std::uint32_t i = 0; i < n; ++i, p += kStride) {
      const auto offset_ns = LoadAs<kSwap, std::uint32_t>(p);
      AddPoint(frame,
               LoadAs<kSwap, float>(p + 4),
               LoadAs<kSwap, float>(p + 8),
               LoadAs<kSwap, float>(p + 12),
               base + 1e-9 * static_cast<double>(offset_ns),
               static_cast<float>(p[16]),
               p[18]);
    }
  });
}

}  // namespace

void DecodeLivoxCustom(const std::uint8_t* data,
                       std::size_t size,
                       const LidarStream& lidar,
                       LidarDecodeState* state,
                       LidarFrame* frame) {
  DecodeLivoxCustom(data, size, MessageEncoding::kRos1, lidar, state, frame);
}

void DecodeLivoxCustom(const std::uint8_t* data,
                       std::size_t size,
                       MessageEncoding encoding,
                       const LidarStream& lidar,
                       LidarDecodeState* state,
                       LidarFrame* frame) {
  ResetFrame(frame);
  WithReader(encoding, data, size, [&](auto& r) { LivoxCustom(r, lidar, state, frame); });
}

namespace {

// PointField datatypes.
enum : std::uint8_t { kI8 = 1, kU8, kI16, kU16, kI32, kU32, kF32, kF64 };

int FieldBytes(std::uint8_t type) {
  switch (type) {
    case kI8:
    case kU8:
      return 1;
    case kI16:
    case kU16:
      return 2;
    case kI32:
    case kU32:
    case kF32:
      return 4;
    case kF64:
      return 8;
    default:
      return 0;
  }
}

const char* FieldTypeName(std::uint8_t type) {
  static const char* const kNames[] = {
      "?", "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  return type <= kF64 ? kNames[type] : "?";
}

struct Field {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t type = 0;
};

template <bool kSwap>
double ReadAs(const std::uint8_t* p, std::uint8_t type) {
  switch (type) {
    case kI8:
      return static_cast<std::int8_t>(*p);
    case kU8:
      return *p;
    case kI16:
      return LoadAs<kSwap, std::int16_t>(p);
    case kU16:
      return LoadAs<kSwap, std::uint16_t>(p);
    case kI32:
      return LoadAs<kSwap, std::int32_t>(p);
    case kU32:
      return LoadAs<kSwap, std::uint32_t>(p);
    case kF32:
      return LoadAs<kSwap, float>(p);
    case kF64:
      return LoadAs<kSwap, double>(p);
    default:
      return 0.0;
  }
}

/// A ring/line value as int without undefined behaviour (a float field may hold NaN or 1e30):
/// clamped to the uint16 range AddPoint keeps, NaN as 0.
int ToRing(double v) { return std::isnan(v) ? 0 : static_cast<int>(std::clamp(v, 0.0, 65535.0)); }

const Field* FindField(const std::vector<Field>& fields, const std::string& name) {
  for (const Field& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

std::string FieldList(const std::vector<Field>& fields) {
  std::string s;
  for (const Field& f : fields) s += (s.empty() ? "" : " ") + f.name;
  return s.empty() ? "none" : s;
}

// Fixes the time conversion from the first frame with points (the rig may fix unit/reference).
void DecideTime(const Field& tf,
                double first_value,
                double stamp_s,
                const LidarStream& lidar,
                LidarDecodeState* state) {
  const bool integer = tf.type != kF32 && tf.type != kF64;
  double scale = UnitScale(lidar.time_unit);
  if (lidar.time_unit == TimeUnit::kAuto)
    scale = (integer || std::abs(first_value) > 1e12) ? 1e-9 : 1.0;
  bool relative = lidar.time_reference == TimeReference::kRelative;
  if (lidar.time_reference == TimeReference::kAuto) {
    // Absolute times sit near the header stamp; relative ones near zero.
    const double v = first_value * scale;
    relative = !(std::abs(v - stamp_s) < 0.5 * std::abs(v));
  }
  state->decided = true;
  state->time_scale = scale;
  state->time_relative = relative;
  state->time = {tf.name,
                 FieldTypeName(tf.type),
                 UnitName(scale),
                 relative ? "relative to header.stamp" : "absolute"};
}

template <class Reader>
void PointCloud2Points(Reader& r,
                       const LidarStream& lidar,
                       LidarDecodeState* state,
                       LidarFrame* frame) {
  const Header h = ReadHeader(&r);
  frame->stamp_s = h.stamp_s;
  const std::uint32_t height = r.U32();
  const std::uint32_t width = r.U32();
  const std::uint32_t nfields = r.Count(13);  // name length, offset, datatype, count
  std::vector<Field> fields(nfields);
  for (Field& f : fields) {
    f.name = r.String();
    f.offset = r.U32();
    f.type = r.U8();
    r.U32();  // count
  }
  const bool big_endian = r.Bool();
  const std::uint32_t point_step = r.U32();
  const std::uint32_t row_step = r.U32();
  const std::uint32_t data_bytes = r.Count(1);
  const std::uint8_t* cloud = r.Take(data_bytes);
  r.U8();  // is_dense: the message must be complete
  // ROS 1 keeps rejecting big-endian point data as it always did (no ROS 1 writer makes it).
  if (big_endian && !kIsCdr<Reader>)
    throw Error(ErrorCode::kParse, "PointCloud2 is big-endian (not supported)");
  const auto usable = [&](const Field* f) {
    // 64-bit sum: an offset near 2^32 must not wrap around to a small one.
    return f && FieldBytes(f->type) > 0 &&
           std::uint64_t{f->offset} + static_cast<std::uint64_t>(FieldBytes(f->type)) <= point_step;
  };
  const Field* fx = FindField(fields, "x");
  const Field* fy = FindField(fields, "y");
  const Field* fz = FindField(fields, "z");
  for (const Field* f : {fx, fy, fz}) {
    if (!usable(f) || (f->type != kF32 && f->type != kF64)) {
      throw Error(ErrorCode::kParse,
                  "PointCloud2 needs float32/float64 fields x y z inside point_step (fields: " +
                      FieldList(fields) + ")");
    }
  }
  const std::uint64_t count = static_cast<std::uint64_t>(height) * width;
  if (count > 0 && (static_cast<std::uint64_t>(width) * point_step > row_step ||
                    static_cast<std::uint64_t>(row_step) * height > data_bytes)) {
    throw Error(ErrorCode::kParse,
                "PointCloud2 data too short: " + std::to_string(height) + " x " +
                    std::to_string(width) + " points of " + std::to_string(point_step) +
                    " bytes (row_step " + std::to_string(row_step) + ") in " +
                    std::to_string(data_bytes) + " bytes");
  }
  // The time field: named by the rig, or the first known name present.
  const Field* ft = nullptr;
  if (!lidar.time_field.empty()) {
    ft = FindField(fields, lidar.time_field);
    if (!ft) {
      throw Error(ErrorCode::kInvalidInput,
                  "PointCloud2 has no time field '" + lidar.time_field +
                      "' (lidar.time_field); fields: " + FieldList(fields));
    }
  } else {
    for (const char* name : {"timestamp", "t", "time", "offset_time", "time_stamp"}) {
      if ((ft = FindField(fields, name))) break;
    }
    if (!ft) {
      throw Error(ErrorCode::kInvalidInput,
                  "PointCloud2 has no per-point time field (fields: " + FieldList(fields) +
                      "); name one in the rig's lidar.time_field, or record Livox CustomMsg "
                      "(xfer_format 1) which always carries point times");
    }
  }
  if (!usable(ft))
    throw Error(ErrorCode::kParse, "PointCloud2 time field '" + ft->name + "' is malformed");
  const Field* fi = FindField(fields, "intensity");
  if (!usable(fi)) fi = FindField(fields, "reflectivity");
  if (!usable(fi)) fi = nullptr;
  const Field* fr = FindField(fields, "ring");
  if (!usable(fr)) fr = FindField(fields, "line");
  if (!usable(fr)) fr = nullptr;

  Reserve(frame, count);
  WithByteOrder(big_endian, [&](auto swap) {
    constexpr bool kSwap = decltype(swap)::value;
    // No rows for width 0: 2^32 - 1 empty rows would be a hang (and row_step 0 passes the
    // check).
    for (std::uint32_t row = 0; count > 0 && row < height; ++row) {
      const std::uint8_t* p = cloud + static_cast<std::size_t>(row) * row_step;
      for (std::uint32_t col = 0; col < width; ++col, p += point_step) {
        const double tv = ReadAs<kSwap>(p + ft->offset, ft->type);
        const auto x = static_cast<float>(ReadAs<kSwap>(p + fx->offset, fx->type));
        const auto y = static_cast<float>(ReadAs<kSwap>(p + fy->offset, fy->type));
        const auto z = static_cast<float>(ReadAs<kSwap>(p + fz->offset, fz->type));
        if (!state->decided && std::isfinite(tv) && (x != 0.0f || y != 0.0f || z != 0.0f))
          DecideTime(*ft, tv, h.stamp_s, lidar, state);
        const double t = state->time_scale * tv + (state->time_relative ? h.stamp_s : 0.0);
        AddPoint(frame,
                 x,
                 y,
                 z,
                 t,
                 fi ? static_cast<float>(ReadAs<kSwap>(p + fi->offset, fi->type)) : 0.0f,
                 fr ? ToRing(ReadAs<kSwap>(p + fr->offset, fr->type)) : 0);
      }
    }
  });
  if (!state->decided) {
    // No valid point yet: nothing was kept (every point was zero or non-finite).
    const std::size_t zero = frame->dropped_zero, nonfinite = frame->dropped_nonfinite;
    ResetFrame(frame);
    frame->dropped_zero = zero;
    frame->dropped_nonfinite = nonfinite;
  }
}

}  // namespace

void DecodePointCloud2(const std::uint8_t* data,
                       std::size_t size,
                       const LidarStream& lidar,
                       LidarDecodeState* state,
                       LidarFrame* frame) {
  DecodePointCloud2(data, size, MessageEncoding::kRos1, lidar, state, frame);
}

void DecodePointCloud2(const std::uint8_t* data,
                       std::size_t size,
                       MessageEncoding encoding,
                       const LidarStream& lidar,
                       LidarDecodeState* state,
                       LidarFrame* frame) {
  ResetFrame(frame);
  WithReader(encoding, data, size, [&](auto& r) { PointCloud2Points(r, lidar, state, frame); });
}

// ---------------------------------------------------------------------------------------------
// Motor.
// ---------------------------------------------------------------------------------------------

namespace {

/// The (type, name) of the fields of a message definition's own section (constants, comments
/// and the dependency sections after the first `===` line left out).
std::vector<std::pair<std::string, std::string>> OwnFields(const std::string& definition) {
  std::istringstream in(definition);
  std::string line;
  std::vector<std::pair<std::string, std::string>> fields;
  while (std::getline(in, line)) {
    if (line.rfind("===", 0) == 0) break;  // the definitions of nested types follow
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string type, name;
    if (!(words >> type >> name)) continue;
    if (name.find('=') != std::string::npos || line.find('=') != std::string::npos) continue;
    fields.emplace_back(type, name);
  }
  return fields;
}

bool IsHeaderType(const std::string& type) {
  return type == "Header" || type == "std_msgs/Header" || type == "std_msgs/msg/Header";
}

}  // namespace

StampedIntLayout ParseStampedIntDefinition(const std::string& definition) {
  const std::vector<std::pair<std::string, std::string>> fields = OwnFields(definition);
  StampedIntLayout layout;
  if (fields.size() != 2) return layout;
  if (!IsHeaderType(fields[0].first)) return layout;
  static const std::pair<const char*, std::pair<int, bool>> kInts[] = {{"int8", {1, true}},
                                                                       {"uint8", {1, false}},
                                                                       {"int16", {2, true}},
                                                                       {"uint16", {2, false}},
                                                                       {"int32", {4, true}},
                                                                       {"uint32", {4, false}},
                                                                       {"int64", {8, true}},
                                                                       {"uint64", {8, false}}};
  for (const auto& [name, spec] : kInts) {
    if (fields[1].first == name) {
      layout.valid = true;
      layout.bytes = spec.first;
      layout.is_signed = spec.second;
    }
  }
  return layout;
}

bool ParsePositionString(const std::string& text, double* value) {
  // "Position:<deg>,..." -> the number after the first ':'; a bare number is taken as is.
  std::size_t start = 0;
  const std::size_t colon = text.find(':');
  if (colon != std::string::npos) start = colon + 1;
  while (start < text.size() && std::isspace(static_cast<unsigned char>(text[start]))) ++start;
  const std::size_t end = text.find_first_of(",; \t\r\n", start);
  const std::string number = text.substr(start, end == std::string::npos ? end : end - start);
  if (number.empty()) return false;
  char* stop = nullptr;
  const double v = std::strtod(number.c_str(), &stop);
  if (stop != number.c_str() + number.size() || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

namespace {

template <class Reader>
double ReadInteger(Reader* r, const StampedIntLayout& layout) {
  switch (layout.bytes) {
    case 1: {
      const std::uint8_t v = r->U8();
      return layout.is_signed ? static_cast<std::int8_t>(v) : v;
    }
    case 2: {
      const std::uint16_t v = r->U16();
      return layout.is_signed ? static_cast<std::int16_t>(v) : v;
    }
    case 8: {
      const std::uint64_t v = r->U64();
      return layout.is_signed ? static_cast<double>(static_cast<std::int64_t>(v))
                              : static_cast<double>(v);
    }
    default: {
      const std::uint32_t v = r->U32();
      // Not `is_signed ? int32_t(v) : v`: that converts the int32 back to unsigned.
      return layout.is_signed ? static_cast<double>(static_cast<std::int32_t>(v))
                              : static_cast<double>(v);
    }
  }
}

template <class Reader>
void Motor(MotorMessageType type,
           const StampedIntLayout& layout,
           Reader& r,
           const std::string& joint,
           MotorMessage* out) {
  switch (type) {
    case MotorMessageType::kString: {
      const std::string text = r.String();
      if (!ParsePositionString(text, &out->raw)) {
        throw Error(ErrorCode::kInvalidInput,
                    "motor String '" + text.substr(0, 60) +
                        "' holds no number (expected Position:<degrees>,...)");
      }
      return;
    }
    case MotorMessageType::kJointState: {
      out->header_s = ReadHeader(&r).stamp_s;
      const std::uint32_t names = r.Count(4);
      std::vector<std::string> name(names);
      for (auto& n : name) n = r.String();
      const std::uint32_t positions = r.Count(8);
      std::size_t index = 0;
      if (!joint.empty()) {
        const auto it = std::find(name.begin(), name.end(), joint);
        if (it == name.end()) {
          std::string list;
          for (const auto& n : name) list += (list.empty() ? "" : ", ") + n;
          throw Error(ErrorCode::kInvalidInput,
                      "JointState has no joint '" + joint +
                          "' (motor.joint); joints: " + (list.empty() ? "none" : list));
        }
        index = static_cast<std::size_t>(it - name.begin());
      }
      if (index >= positions) {
        throw Error(ErrorCode::kInvalidInput,
                    "JointState has " + std::to_string(positions) + " positions, no position " +
                        "for joint " + std::to_string(index) +
                        (joint.empty() ? "" : " ('" + joint + "')"));
      }
      r.Align(8);  // CDR: the doubles of a non-empty sequence are 8-aligned
      const std::uint8_t* p = r.Take(static_cast<std::size_t>(positions) * 8);
      out->raw = r.swapped() ? LoadAs<true, double>(p + index * 8) : Load<double>(p + index * 8);
      // velocity and effort (often empty) are not needed, but must be there
      for (int k = 0; k < 2; ++k) {
        const std::uint32_t n = r.Count(8);
        if (n > 0) r.Align(8);
        r.Take(static_cast<std::size_t>(n) * 8);
      }
      return;
    }
    case MotorMessageType::kFloat64:
      out->raw = r.F64();
      return;
    case MotorMessageType::kFloat32:
      out->raw = r.F32();
      return;
    case MotorMessageType::kStampedInt:
      out->header_s = ReadHeader(&r).stamp_s;
      out->raw = ReadInteger(&r, layout);
      return;
  }
}

}  // namespace

void DecodeMotor(MotorMessageType type,
                 const StampedIntLayout& layout,
                 const std::uint8_t* data,
                 std::size_t size,
                 const std::string& joint,
                 MotorMessage* out) {
  DecodeMotor(type, layout, data, size, MessageEncoding::kRos1, joint, out);
}

void DecodeMotor(MotorMessageType type,
                 const StampedIntLayout& layout,
                 const std::uint8_t* data,
                 std::size_t size,
                 MessageEncoding encoding,
                 const std::string& joint,
                 MotorMessage* out) {
  WithReader(encoding, data, size, [&](auto& r) { Motor(type, layout, r, joint, out); });
}

// ---------------------------------------------------------------------------------------------
// Encoders (the messages limo writes without a generated type).
// ---------------------------------------------------------------------------------------------

void SplitStamp(double stamp_s, std::uint32_t* sec, std::uint32_t* nsec) {
  const double whole = std::floor(stamp_s);
  *sec = static_cast<std::uint32_t>(whole);
  *nsec = static_cast<std::uint32_t>(std::llround((stamp_s - whole) * 1e9));
  if (*nsec >= 1000000000u) {
    ++*sec;
    *nsec -= 1000000000u;
  }
}

namespace {

void PutHeader(ByteWriter* w,
               std::uint32_t seq,
               std::uint32_t sec,
               std::uint32_t nsec,
               const std::string& frame_id) {
  w->U32(seq);
  w->U32(sec);
  w->U32(nsec);
  w->String(frame_id);
}

void PutHeader(CdrWriter* w,
               std::uint32_t /*seq*/,
               std::uint32_t sec,
               std::uint32_t nsec,
               const std::string& frame_id) {
  w->I32(static_cast<std::int32_t>(sec));
  w->U32(nsec);
  w->String(frame_id);
}

/// Runs `write(writer)` with the writer of `encoding` and returns its bytes.
template <class F>
std::vector<std::uint8_t> Serialise(MessageEncoding encoding, F&& write) {
  if (encoding == MessageEncoding::kCdr) {
    CdrWriter w;
    write(w);
    return std::move(w.bytes());
  }
  ByteWriter w;
  write(w);
  return std::move(w.bytes());
}

}  // namespace

void WriteHeader(ByteWriter* w, std::uint32_t seq, double stamp_s, const std::string& frame_id) {
  std::uint32_t sec = 0, nsec = 0;
  SplitStamp(stamp_s, &sec, &nsec);
  PutHeader(w, seq, sec, nsec, frame_id);
}

void WriteHeader(CdrWriter* w, double stamp_s, const std::string& frame_id) {
  std::uint32_t sec = 0, nsec = 0;
  SplitStamp(stamp_s, &sec, &nsec);
  PutHeader(w, 0, sec, nsec, frame_id);
}

std::vector<std::uint8_t> EncodeLivoxCustom(std::uint32_t seq,
                                            std::uint64_t timebase_ns,
                                            const std::string& frame_id,
                                            const std::vector<LivoxPoint>& points,
                                            MessageEncoding encoding) {
  return Serialise(encoding, [&](auto& w) {
    PutHeader(&w,
              seq,
              static_cast<std::uint32_t>(timebase_ns / 1000000000ULL),
              static_cast<std::uint32_t>(timebase_ns % 1000000000ULL),
              frame_id);
    w.U64(timebase_ns);
    w.U32(static_cast<std::uint32_t>(points.size()));
    w.U8(0);  // lidar_id
    w.U8(0);  // rsvd[3]
    w.U8(0);
    w.U8(0);
    w.U32(static_cast<std::uint32_t>(points.size()));
    for (const LivoxPoint& p : points) {
      w.U32(p.offset_time);  // CDR: after one byte of padding, from the second point on
      w.F32(p.x);
      w.F32(p.y);
      w.F32(p.z);
      w.U8(p.reflectivity);
      w.U8(p.tag);
      w.U8(p.line);
    }
  });
}

std::vector<std::uint8_t> EncodeStampedInt32(std::uint32_t seq,
                                             double stamp_s,
                                             const std::string& frame_id,
                                             std::int32_t value,
                                             MessageEncoding encoding) {
  std::uint32_t sec = 0, nsec = 0;
  SplitStamp(stamp_s, &sec, &nsec);
  return Serialise(encoding, [&](auto& w) {
    PutHeader(&w, seq, sec, nsec, frame_id);
    w.I32(value);
  });
}

std::vector<std::uint8_t> EncodeJointState(std::uint32_t seq,
                                           double stamp_s,
                                           const std::string& frame_id,
                                           const std::vector<std::string>& names,
                                           const std::vector<double>& positions,
                                           MessageEncoding encoding) {
  std::uint32_t sec = 0, nsec = 0;
  SplitStamp(stamp_s, &sec, &nsec);
  return Serialise(encoding, [&](auto& w) {
    PutHeader(&w, seq, sec, nsec, frame_id);
    w.U32(static_cast<std::uint32_t>(names.size()));
    for (const std::string& n : names) w.String(n);
    w.U32(static_cast<std::uint32_t>(positions.size()));
    for (const double v : positions) w.F64(v);
    w.U32(0);  // velocity
    w.U32(0);  // effort
  });
}

std::vector<std::uint8_t> EncodeString(const std::string& data, MessageEncoding encoding) {
  return Serialise(encoding, [&](auto& w) { w.String(data); });
}

std::vector<std::uint8_t> EncodeFloat64(double data, MessageEncoding encoding) {
  return Serialise(encoding, [&](auto& w) { w.F64(data); });
}

std::vector<std::uint8_t> EncodeFloat32(float data, MessageEncoding encoding) {
  return Serialise(encoding, [&](auto& w) { w.F32(data); });
}

std::vector<std::uint8_t> Encode(const PointCloud2& cloud, MessageEncoding encoding) {
  return Serialise(encoding, [&](auto& w) {
    PutHeader(&w, cloud.seq, cloud.sec, cloud.nsec, cloud.frame_id);
    w.U32(cloud.height);
    w.U32(cloud.width);
    w.U32(static_cast<std::uint32_t>(cloud.fields.size()));
    for (const PointField& f : cloud.fields) {
      w.String(f.name);
      w.U32(f.offset);
      w.U8(f.datatype);
      w.U32(f.count);
    }
    w.Bool(cloud.is_bigendian);
    w.U32(cloud.point_step);
    w.U32(cloud.row_step);
    w.U32(static_cast<std::uint32_t>(cloud.data.size()));
    w.Put(cloud.data.data(), cloud.data.size());
    w.Bool(cloud.is_dense);
  });
}

namespace {

template <class Reader>
PointCloud2 ReadPointCloud2(Reader& r) {
  PointCloud2 c;
  if constexpr (!kIsCdr<Reader>) c.seq = r.U32();
  c.sec = r.U32();
  c.nsec = r.U32();
  c.frame_id = r.String();
  c.height = r.U32();
  c.width = r.U32();
  c.fields.resize(r.Count(13));
  for (PointField& f : c.fields) {
    f.name = r.String();
    f.offset = r.U32();
    f.datatype = r.U8();
    f.count = r.U32();
  }
  c.is_bigendian = r.Bool();
  c.point_step = r.U32();
  c.row_step = r.U32();
  const std::uint32_t n = r.Count(1);
  const std::uint8_t* p = r.Take(n);
  c.data.assign(p, p + n);
  c.is_dense = r.Bool();
  return c;
}

}  // namespace

PointCloud2 DecodePointCloud2Message(const std::uint8_t* data,
                                     std::size_t size,
                                     MessageEncoding encoding) {
  return WithReader(encoding, data, size, [](auto& r) { return ReadPointCloud2(r); });
}

namespace {

#define LIMO_HEADER_DEFINITION                                                         \
  "================================================================================\n" \
  "MSG: std_msgs/Header\n"                                                             \
  "# Standard metadata for higher-level stamped data types.\n"                         \
  "# This is generally used to communicate timestamped data \n"                        \
  "# in a particular coordinate frame.\n"                                              \
  "# \n"                                                                               \
  "# sequence ID: consecutively increasing ID \n"                                      \
  "uint32 seq\n"                                                                       \
  "#Two-integer timestamp that is expressed as:\n"                                     \
  "# * stamp.sec: seconds (stamp_secs) since epoch (in Python the variable is called " \
  "'secs')\n"                                                                          \
  "# * stamp.nsec: nanoseconds since stamp_secs (in Python the variable is called "    \
  "'nsecs')\n"                                                                         \
  "# time-handling sugar is provided by the client library\n"                          \
  "time stamp\n"                                                                       \
  "#Frame this data is associated with\n"                                              \
  "string frame_id\n"

}  // namespace

const char* const kLivoxCustomMsgDefinition =
    "# Livox publish pointcloud msg format.\n"
    "\n"
    "Header header             # ROS standard message header\n"
    "uint64 timebase          # The time of first point\n"
    "uint32 point_num      # Total number of pointclouds\n"
    "uint8  lidar_id         # Lidar device id number\n"
    "uint8[3]  rsvd          # Reserved use\n"
    "CustomPoint[] points    # Pointcloud data\n"
    "\n" LIMO_HEADER_DEFINITION
    "\n"
    "================================================================================\n"
    "MSG: livox_ros_driver2/CustomPoint\n"
    "# Livox costom pointcloud format.\n"
    "\n"
    "uint32 offset_time      # offset time relative to the base time\n"
    "float32 x               # X axis, unit:m\n"
    "float32 y               # Y axis, unit:m\n"
    "float32 z               # Z axis, unit:m\n"
    "uint8 reflectivity      # reflectivity, 0~255\n"
    "uint8 tag               # livox tag\n"
    "uint8 line              # laser number in lidar\n";

const char* const kStampedInt32Definition =
    "Header header\n"
    "int32 data\n"
    "\n" LIMO_HEADER_DEFINITION;

#undef LIMO_HEADER_DEFINITION

// ---------------------------------------------------------------------------------------------
// The types limo writes, and ROS 2 type recognition.
// ---------------------------------------------------------------------------------------------

namespace {

// ROS 1 message definitions, as ros::message_traits::Definition of Debian's generated headers
// gives them (checked by tests/test_cdr.cpp against those headers).
const char* const kRos1PointCloud2Definition =
    "# This message holds a collection of N-dimensional points, which may\n"
    "# contain additional information such as normals, intensity, etc. The\n"
    "# point data is stored as a binary blob, its layout described by the\n"
    "# contents of the \"fields\" array.\n"
    "\n"
    "# The point cloud data may be organized 2d (image-like) or 1d\n"
    "# (unordered). Point clouds organized as 2d images may be produced by\n"
    "# camera depth sensors such as stereo or time-of-flight.\n"
    "\n"
    "# Time of sensor data acquisition, and the coordinate frame ID (for 3d\n"
    "# points).\n"
    "Header header\n"
    "\n"
    "# 2D structure of the point cloud. If the cloud is unordered, height is\n"
    "# 1 and width is the length of the point cloud.\n"
    "uint32 height\n"
    "uint32 width\n"
    "\n"
    "# Describes the channels and their layout in the binary data blob.\n"
    "PointField[] fields\n"
    "\n"
    "bool    is_bigendian # Is this data bigendian?\n"
    "uint32  point_step   # Length of a point in bytes\n"
    "uint32  row_step     # Length of a row in bytes\n"
    "uint8[] data         # Actual point data, size is (row_step*height)\n"
    "\n"
    "bool is_dense        # True if there are no invalid points\n"
    "\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "# Standard metadata for higher-level stamped data types.\n"
    "# This is generally used to communicate timestamped data \n"
    "# in a particular coordinate frame.\n"
    "# \n"
    "# sequence ID: consecutively increasing ID \n"
    "uint32 seq\n"
    "#Two-integer timestamp that is expressed as:\n"
    "# * stamp.sec: seconds (stamp_secs) since epoch (in Python the variable is called 'secs')\n"
    "# * stamp.nsec: nanoseconds since stamp_secs (in Python the variable is called 'nsecs')\n"
    "# time-handling sugar is provided by the client library\n"
    "time stamp\n"
    "#Frame this data is associated with\n"
    "string frame_id\n"
    "\n"
    "================================================================================\n"
    "MSG: sensor_msgs/PointField\n"
    "# This message holds the description of one point entry in the\n"
    "# PointCloud2 message format.\n"
    "uint8 INT8    = 1\n"
    "uint8 UINT8   = 2\n"
    "uint8 INT16   = 3\n"
    "uint8 UINT16  = 4\n"
    "uint8 INT32   = 5\n"
    "uint8 UINT32  = 6\n"
    "uint8 FLOAT32 = 7\n"
    "uint8 FLOAT64 = 8\n"
    "\n"
    "string name      # Name of field\n"
    "uint32 offset    # Offset from start of point struct\n"
    "uint8  datatype  # Datatype enumeration, see above\n"
    "uint32 count     # How many elements in the field\n";

const char* const kRos1JointStateDefinition =
    "# This is a message that holds data to describe the state of a set of torque controlled "
    "joints. \n"
    "#\n"
    "# The state of each joint (revolute or prismatic) is defined by:\n"
    "#  * the position of the joint (rad or m),\n"
    "#  * the velocity of the joint (rad/s or m/s) and \n"
    "#  * the effort that is applied in the joint (Nm or N).\n"
    "#\n"
    "# Each joint is uniquely identified by its name\n"
    "# The header specifies the time at which the joint states were recorded. All the joint "
    "states\n"
    "# in one message have to be recorded at the same time.\n"
    "#\n"
    "# This message consists of a multiple arrays, one for each part of the joint state. \n"
    "# The goal is to make each of the fields optional. When e.g. your joints have no\n"
    "# effort associated with them, you can leave the effort array empty. \n"
    "#\n"
    "# All arrays in this message should have the same size, or be empty.\n"
    "# This is the only way to uniquely associate the joint name with the correct\n"
    "# states.\n"
    "\n"
    "\n"
    "Header header\n"
    "\n"
    "string[] name\n"
    "float64[] position\n"
    "float64[] velocity\n"
    "float64[] effort\n"
    "\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "# Standard metadata for higher-level stamped data types.\n"
    "# This is generally used to communicate timestamped data \n"
    "# in a particular coordinate frame.\n"
    "# \n"
    "# sequence ID: consecutively increasing ID \n"
    "uint32 seq\n"
    "#Two-integer timestamp that is expressed as:\n"
    "# * stamp.sec: seconds (stamp_secs) since epoch (in Python the variable is called 'secs')\n"
    "# * stamp.nsec: nanoseconds since stamp_secs (in Python the variable is called 'nsecs')\n"
    "# time-handling sugar is provided by the client library\n"
    "time stamp\n"
    "#Frame this data is associated with\n"
    "string frame_id\n";

const char* const kRos1StringDefinition = "string data\n";

const char* const kRos1Float64Definition = "float64 data\n";

const char* const kRos1Float32Definition = "float32 data\n";

// ROS 2 ros2msg schemas: the .msg files of ROS 2 Jazzy (common_interfaces, rcl_interfaces,
// livox_ros_driver2), dependencies appended as rosbag2 does.
// The dependency sections of every ROS 2 type with a std_msgs/Header, as rosbag2 appends them
// (a macro so that each schema stays one string literal for the MessageTypeInfo table).
#define LIMO_ROS2_HEADER_SECTIONS                                                      \
  "================================================================================\n" \
  "MSG: std_msgs/Header\n"                                                             \
  "# Standard metadata for higher-level stamped data types.\n"                         \
  "# This is generally used to communicate timestamped data\n"                         \
  "# in a particular coordinate frame.\n"                                              \
  "\n"                                                                                 \
  "# Two-integer timestamp that is expressed as seconds and nanoseconds.\n"            \
  "builtin_interfaces/Time stamp\n"                                                    \
  "\n"                                                                                 \
  "# Transform frame with which this data is associated.\n"                            \
  "string frame_id\n"                                                                  \
  "\n"                                                                                 \
  "================================================================================\n" \
  "MSG: builtin_interfaces/Time\n"                                                     \
  "# This message communicates ROS Time defined here:\n"                               \
  "# https://design.ros2.org/articles/clock_and_time.html\n"                           \
  "\n"                                                                                 \
  "# The seconds component, valid over all int32 values.\n"                            \
  "int32 sec\n"                                                                        \
  "\n"                                                                                 \
  "# The nanoseconds component, valid in the range [0, 1e9).\n"                        \
  "uint32 nanosec\n"

const char* const kRos2LivoxCustomMsgDefinition =
    "# Livox publish pointcloud msg format.\n"
    "\n"
    "std_msgs/Header header    # ROS standard message header\n"
    "uint64 timebase           # The time of first point\n"
    "uint32 point_num          # Total number of pointclouds\n"
    "uint8  lidar_id           # Lidar device id number\n"
    "uint8[3]  rsvd            # Reserved use\n"
    "CustomPoint[] points      # Pointcloud data\n"
    "\n"
    "\n"
    "================================================================================\n"
    "MSG: livox_ros_driver2/CustomPoint\n"
    "# Livox costom pointcloud format.\n"
    "\n"
    "uint32 offset_time      # offset time relative to the base time\n"
    "float32 x               # X axis, unit:m\n"
    "float32 y               # Y axis, unit:m\n"
    "float32 z               # Z axis, unit:m\n"
    "uint8 reflectivity      # reflectivity, 0~255\n"
    "uint8 tag               # livox tag\n"
    "uint8 line              # laser number in lidar\n"
    "\n"
    "\n" LIMO_ROS2_HEADER_SECTIONS;

const char* const kRos2PointCloud2Definition =
    "# This message holds a collection of N-dimensional points, which may\n"
    "# contain additional information such as normals, intensity, etc. The\n"
    "# point data is stored as a binary blob, its layout described by the\n"
    "# contents of the \"fields\" array.\n"
    "#\n"
    "# The point cloud data may be organized 2d (image-like) or 1d (unordered).\n"
    "# Point clouds organized as 2d images may be produced by camera depth sensors\n"
    "# such as stereo or time-of-flight.\n"
    "\n"
    "# Time of sensor data acquisition, and the coordinate frame ID (for 3d points).\n"
    "std_msgs/Header header\n"
    "\n"
    "# 2D structure of the point cloud. If the cloud is unordered, height is\n"
    "# 1 and width is the length of the point cloud.\n"
    "uint32 height\n"
    "uint32 width\n"
    "\n"
    "# Describes the channels and their layout in the binary data blob.\n"
    "PointField[] fields\n"
    "\n"
    "bool    is_bigendian # Is this data bigendian?\n"
    "uint32  point_step   # Length of a point in bytes\n"
    "uint32  row_step     # Length of a row in bytes\n"
    "uint8[] data         # Actual point data, size is (row_step*height)\n"
    "\n"
    "bool is_dense        # True if there are no invalid points\n"
    "\n"
    "================================================================================\n"
    "MSG: sensor_msgs/PointField\n"
    "# This message holds the description of one point entry in the\n"
    "# PointCloud2 message format.\n"
    "uint8 INT8    = 1\n"
    "uint8 UINT8   = 2\n"
    "uint8 INT16   = 3\n"
    "uint8 UINT16  = 4\n"
    "uint8 INT32   = 5\n"
    "uint8 UINT32  = 6\n"
    "uint8 FLOAT32 = 7\n"
    "uint8 FLOAT64 = 8\n"
    "\n"
    "# Common PointField names are x, y, z, intensity, rgb, rgba\n"
    "string name      # Name of field\n"
    "uint32 offset    # Offset from start of point struct\n"
    "uint8  datatype  # Datatype enumeration, see above\n"
    "uint32 count     # How many elements in the field\n"
    "\n" LIMO_ROS2_HEADER_SECTIONS;

const char* const kRos2JointStateDefinition =
    "# This is a message that holds data to describe the state of a set of torque controlled "
    "joints.\n"
    "#\n"
    "# The state of each joint (revolute or prismatic) is defined by:\n"
    "#  * the position of the joint (rad or m),\n"
    "#  * the velocity of the joint (rad/s or m/s) and\n"
    "#  * the effort that is applied in the joint (Nm or N).\n"
    "#\n"
    "# Each joint is uniquely identified by its name\n"
    "# The header specifies the time at which the joint states were recorded. All the joint "
    "states\n"
    "# in one message have to be recorded at the same time.\n"
    "#\n"
    "# This message consists of a multiple arrays, one for each part of the joint state.\n"
    "# The goal is to make each of the fields optional. When e.g. your joints have no\n"
    "# effort associated with them, you can leave the effort array empty.\n"
    "#\n"
    "# All arrays in this message should have the same size, or be empty.\n"
    "# This is the only way to uniquely associate the joint name with the correct\n"
    "# states.\n"
    "\n"
    "std_msgs/Header header\n"
    "\n"
    "string[] name\n"
    "float64[] position\n"
    "float64[] velocity\n"
    "float64[] effort\n"
    "\n" LIMO_ROS2_HEADER_SECTIONS;

const char* const kRos2StringDefinition =
    "# This was originally provided as an example message.\n"
    "# It is deprecated as of Foxy\n"
    "# It is recommended to create your own semantically meaningful message.\n"
    "# However if you would like to continue using this please use the equivalent in "
    "example_msgs.\n"
    "\n"
    "string data\n";

const char* const kRos2Float64Definition =
    "# This was originally provided as an example message.\n"
    "# It is deprecated as of Foxy\n"
    "# It is recommended to create your own semantically meaningful message.\n"
    "# However if you would like to continue using this please use the equivalent in "
    "example_msgs.\n"
    "\n"
    "float64 data\n";

const char* const kRos2Float32Definition =
    "# This was originally provided as an example message.\n"
    "# It is deprecated as of Foxy\n"
    "# It is recommended to create your own semantically meaningful message.\n"
    "# However if you would like to continue using this please use the equivalent in "
    "example_msgs.\n"
    "\n"
    "float32 data\n";

const char* const kRos2StampedInt32Definition =
    "# A motor angle in encoder counts with its time stamp (written by limo).\n"
    "std_msgs/Header header\n"
    "int32 data\n"
    "\n" LIMO_ROS2_HEADER_SECTIONS;

}  // namespace

const MessageTypeInfo kLivoxCustomMsgType = {"livox_ros_driver2/CustomMsg",
                                             kLivoxCustomMsgMd5,
                                             kLivoxCustomMsgDefinition,
                                             "livox_ros_driver2/msg/CustomMsg",
                                             kRos2LivoxCustomMsgDefinition};
const MessageTypeInfo kPointCloud2Type = {"sensor_msgs/PointCloud2",
                                          "1158d486dd51d683ce2f1be655c3c181",
                                          kRos1PointCloud2Definition,
                                          "sensor_msgs/msg/PointCloud2",
                                          kRos2PointCloud2Definition};
const MessageTypeInfo kJointStateType = {"sensor_msgs/JointState",
                                         "3066dcd76a6cfaef579bd0f34173e9fd",
                                         kRos1JointStateDefinition,
                                         "sensor_msgs/msg/JointState",
                                         kRos2JointStateDefinition};
const MessageTypeInfo kStringType = {"std_msgs/String",
                                     "992ce8a1687cec8c8bd883ec73ca41d1",
                                     kRos1StringDefinition,
                                     "std_msgs/msg/String",
                                     kRos2StringDefinition};
const MessageTypeInfo kFloat64Type = {"std_msgs/Float64",
                                      "fdb28210bfa9d7c91146260178d9a584",
                                      kRos1Float64Definition,
                                      "std_msgs/msg/Float64",
                                      kRos2Float64Definition};
const MessageTypeInfo kFloat32Type = {"std_msgs/Float32",
                                      "73fcbf46b49191e672908e50842a83d4",
                                      kRos1Float32Definition,
                                      "std_msgs/msg/Float32",
                                      kRos2Float32Definition};
const MessageTypeInfo kStampedInt32Type = {"fast_lio/StampedInt32",
                                           kStampedInt32Md5,
                                           kStampedInt32Definition,
                                           "limo_msgs/msg/StampedInt32",
                                           kRos2StampedInt32Definition};

namespace {

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

/// A definition with the fields of a Livox CustomMsg (any package name).
bool HasLivoxFields(const std::string& definition) {
  const std::vector<std::pair<std::string, std::string>> f = OwnFields(definition);
  if (f.size() != 6 || !IsHeaderType(f[0].first)) return false;
  const std::string& points = f[5].first;
  return f[1].first == "uint64" && f[2].first == "uint32" && f[3].first == "uint8" &&
         f[4].first == "uint8[3]" &&
         (points == "CustomPoint[]" || EndsWith(points, "/CustomPoint[]"));
}

}  // namespace

std::optional<LidarMessageType> LidarTypeOfRos2(const std::string& type,
                                                const std::string& definition) {
  if (type == "livox_ros_driver2/msg/CustomMsg" || type == "livox_interfaces/msg/CustomMsg")
    return LidarMessageType::kLivoxCustom;
  if (type == "sensor_msgs/msg/PointCloud2") return LidarMessageType::kPointCloud2;
  if (EndsWith(type, "/msg/CustomMsg") && HasLivoxFields(definition))
    return LidarMessageType::kLivoxCustom;
  return std::nullopt;
}

std::optional<MotorMessageType> MotorTypeOfRos2(const std::string& type,
                                                const std::string& definition) {
  if (type == "std_msgs/msg/String") return MotorMessageType::kString;
  if (type == "sensor_msgs/msg/JointState") return MotorMessageType::kJointState;
  if (type == "std_msgs/msg/Float64") return MotorMessageType::kFloat64;
  if (type == "std_msgs/msg/Float32") return MotorMessageType::kFloat32;
  if (StampedIntLayoutOfRos2(type, definition).valid) return MotorMessageType::kStampedInt;
  return std::nullopt;
}

StampedIntLayout StampedIntLayoutOfRos2(const std::string& type, const std::string& definition) {
  if (definition.empty() && type == kStampedInt32Type.ros2_type)
    return ParseStampedIntDefinition(kStampedInt32Type.ros2_definition);
  return ParseStampedIntDefinition(definition);
}

}  // namespace limo::bag
