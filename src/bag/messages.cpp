// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/bag/messages.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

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

void DecodeLivoxCustom(const std::uint8_t* data,
                       std::size_t size,
                       const LidarStream& lidar,
                       LidarDecodeState* state,
                       LidarFrame* frame) {
  ResetFrame(frame);
  ByteReader r(data, size);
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
  const std::uint8_t* p = r.Take(static_cast<std::size_t>(n) * kLivoxPointBytes);
  for (std::uint32_t i = 0; i < n; ++i, p += kLivoxPointBytes) {
    const auto offset_ns = Load<std::uint32_t>(p);
    AddPoint(frame,
             Load<float>(p + 4),
             Load<float>(p + 8),
             Load<float>(p + 12),
             base + 1e-9 * static_cast<double>(offset_ns),
             static_cast<float>(p[16]),
             p[18]);
  }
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

double ReadAs(const std::uint8_t* p, std::uint8_t type) {
  switch (type) {
    case kI8:
      return static_cast<std::int8_t>(*p);
    case kU8:
      return *p;
    case kI16:
      return Load<std::int16_t>(p);
    case kU16:
      return Load<std::uint16_t>(p);
    case kI32:
      return Load<std::int32_t>(p);
    case kU32:
      return Load<std::uint32_t>(p);
    case kF32:
      return Load<float>(p);
    case kF64:
      return Load<double>(p);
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

}  // namespace

void DecodePointCloud2(const std::uint8_t* data,
                       std::size_t size,
                       const LidarStream& lidar,
                       LidarDecodeState* state,
                       LidarFrame* frame) {
  ResetFrame(frame);
  ByteReader r(data, size);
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
  const bool big_endian = r.U8() != 0;
  const std::uint32_t point_step = r.U32();
  const std::uint32_t row_step = r.U32();
  const std::uint32_t data_bytes = r.Count(1);
  const std::uint8_t* cloud = r.Take(data_bytes);
  r.U8();  // is_dense: the message must be complete
  if (big_endian) throw Error(ErrorCode::kParse, "PointCloud2 is big-endian (not supported)");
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
  // No rows for width 0: 2^32 - 1 empty rows would be a hang (and row_step 0 passes the check).
  for (std::uint32_t row = 0; count > 0 && row < height; ++row) {
    const std::uint8_t* p = cloud + static_cast<std::size_t>(row) * row_step;
    for (std::uint32_t col = 0; col < width; ++col, p += point_step) {
      const double tv = ReadAs(p + ft->offset, ft->type);
      const auto x = static_cast<float>(ReadAs(p + fx->offset, fx->type));
      const auto y = static_cast<float>(ReadAs(p + fy->offset, fy->type));
      const auto z = static_cast<float>(ReadAs(p + fz->offset, fz->type));
      if (!state->decided && std::isfinite(tv) && (x != 0.0f || y != 0.0f || z != 0.0f))
        DecideTime(*ft, tv, h.stamp_s, lidar, state);
      const double t = state->time_scale * tv + (state->time_relative ? h.stamp_s : 0.0);
      AddPoint(frame,
               x,
               y,
               z,
               t,
               fi ? static_cast<float>(ReadAs(p + fi->offset, fi->type)) : 0.0f,
               fr ? ToRing(ReadAs(p + fr->offset, fr->type)) : 0);
    }
  }
  if (!state->decided) {
    // No valid point yet: nothing was kept (every point was zero or non-finite).
    const std::size_t zero = frame->dropped_zero, nonfinite = frame->dropped_nonfinite;
    ResetFrame(frame);
    frame->dropped_zero = zero;
    frame->dropped_nonfinite = nonfinite;
  }
}

// ---------------------------------------------------------------------------------------------
// Motor.
// ---------------------------------------------------------------------------------------------

StampedIntLayout ParseStampedIntDefinition(const std::string& definition) {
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
  StampedIntLayout layout;
  if (fields.size() != 2) return layout;
  if (fields[0].first != "Header" && fields[0].first != "std_msgs/Header") return layout;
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

double ReadInteger(ByteReader* r, const StampedIntLayout& layout) {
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
      return layout.is_signed ? static_cast<std::int32_t>(v) : v;
    }
  }
}

}  // namespace

void DecodeMotor(MotorMessageType type,
                 const StampedIntLayout& layout,
                 const std::uint8_t* data,
                 std::size_t size,
                 const std::string& joint,
                 MotorMessage* out) {
  ByteReader r(data, size);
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
      const std::uint8_t* p = r.Take(static_cast<std::size_t>(positions) * 8);
      out->raw = Load<double>(p + index * 8);
      // velocity and effort are often empty and never needed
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

// ---------------------------------------------------------------------------------------------
// Encoders (the messages limo writes without a generated type).
// ---------------------------------------------------------------------------------------------

void WriteHeader(ByteWriter* w, std::uint32_t seq, double stamp_s, const std::string& frame_id) {
  const double whole = std::floor(stamp_s);
  auto sec = static_cast<std::uint32_t>(whole);
  auto nsec = static_cast<std::uint32_t>(std::llround((stamp_s - whole) * 1e9));
  if (nsec >= 1000000000u) {
    ++sec;
    nsec -= 1000000000u;
  }
  w->U32(seq);
  w->U32(sec);
  w->U32(nsec);
  w->String(frame_id);
}

std::vector<std::uint8_t> EncodeLivoxCustom(std::uint32_t seq,
                                            std::uint64_t timebase_ns,
                                            const std::string& frame_id,
                                            const std::vector<LivoxPoint>& points) {
  ByteWriter w;
  w.U32(seq);
  w.U32(static_cast<std::uint32_t>(timebase_ns / 1000000000ULL));
  w.U32(static_cast<std::uint32_t>(timebase_ns % 1000000000ULL));
  w.String(frame_id);
  w.U64(timebase_ns);
  w.U32(static_cast<std::uint32_t>(points.size()));
  w.U8(0);  // lidar_id
  w.U8(0);  // rsvd[3]
  w.U8(0);
  w.U8(0);
  w.U32(static_cast<std::uint32_t>(points.size()));
  for (const LivoxPoint& p : points) {
    w.U32(p.offset_time);
    w.F32(p.x);
    w.F32(p.y);
    w.F32(p.z);
    w.U8(p.reflectivity);
    w.U8(p.tag);
    w.U8(p.line);
  }
  return std::move(w.bytes());
}

std::vector<std::uint8_t> EncodeStampedInt32(std::uint32_t seq,
                                             double stamp_s,
                                             const std::string& frame_id,
                                             std::int32_t value) {
  ByteWriter w;
  WriteHeader(&w, seq, stamp_s, frame_id);
  w.I32(value);
  return std::move(w.bytes());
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

}  // namespace limo::bag
