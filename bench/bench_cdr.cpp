// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// ROS 2 CDR decoding speed (Google Benchmark): limo's own bounds-checked decoder
// (limo::bag::DecodeLivoxCustom / DecodePointCloud2 with MessageEncoding::kCdr) against
// Debian's libfastcdr (eprosima::fastcdr::Cdr over a FastBuffer, the CDR library of ROS 2's
// Fast DDS), each turning the same message into the same LidarFrame (points, times, intensity,
// ring; zero and non-finite points dropped). fastcdr is a dependency of this program only.
//
//  - BM_Limo{CustomMsg,PointCloud2}/20000: a 20,000-point livox_ros_driver2 CustomMsg (20-byte
//    CDR points) / a 20,000-point Livox PointCloud2 (26-byte points: x y z intensity F32, tag,
//    line U8, timestamp F64), little-endian CDR as rosbag2 stores them.
//  - BM_FastCdr{CustomMsg,PointCloud2}/20000: the same with fastcdr (operator>> per field; the
//    PointCloud2 data as the std::vector<uint8_t> fastcdr deserialises, then a point loop that
//    reads each field by its datatype as limo's does).
//  - BM_*Truncated: the same message cut in half: both throw (limo::Error kParse;
//    fastcdr's NotEnoughMemoryException), timed to the throw.
// Median of 5 repetitions.
//
// Measured on an AMD EPYC (2 cores, shared with other builds: load 4.3, so wall time was twice
// the CPU time; CPU time quoted), GCC 12 -O2 (Release), Debian libfastcdr 1.0.26; median of 5:
//
//   20,000 points, CDR little-endian      limo            fastcdr
//   CustomMsg (20-byte points)            149 us          574 us   (3.8x slower)
//   PointCloud2 (26-byte points)          193 us          224 us   (copies the 520 kB data)
//   CustomMsg cut in half                 3.9 us, throws  289 us, throws (after half the points)
//   PointCloud2 cut in half               3.6 us, throws  1.7 us, throws
//
// Choice: limo's own decoder. It is as fast or faster (CustomMsg: one bounds check for the whole
// point array, then plain loads at a 20-byte stride, against fastcdr's checked operator>> per
// field), needs no copy of the PointCloud2 data, and is safer on damaged input: every count is
// checked against the bytes left before anything is reserved (fastcdr checks a sequence count
// only against one byte an element, and a hand-written struct loop not at all), a string must
// end with its NUL (fastcdr takes it as is), and the parameter-list kinds are refused by name
// (fastcdr 1.0 reads PL_CDR_LE as plain CDR; it rejects the XCDR2 kinds with "Unexpected CDR
// type"). One code path then serves ROS 1 and ROS 2, and the library gains no dependency.

#include <benchmark/benchmark.h>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/NotEnoughMemoryException.h>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "limo/bag/messages.hpp"
#include "limo/bag/point_cloud2.hpp"
#include "limo/core/error.hpp"

namespace {

using limo::bag::MessageEncoding;
using Bytes = std::vector<std::uint8_t>;

constexpr std::uint64_t kTimebase = 1700000000000000000ULL;

const Bytes& CustomMsg(std::size_t n) {
  static Bytes b;
  if (b.empty()) {
    std::vector<limo::bag::LivoxPoint> pts(n);
    for (std::size_t i = 0; i < n; ++i) {
      pts[i].offset_time = static_cast<std::uint32_t>(5000 * i);
      pts[i].x = 1.0f + 0.001f * static_cast<float>(i);
      pts[i].y = -2.0f + 0.0005f * static_cast<float>(i);
      pts[i].z = 0.5f;
      pts[i].reflectivity = static_cast<std::uint8_t>(i);
      pts[i].tag = 0x10;
      pts[i].line = static_cast<std::uint8_t>(i % 4);
    }
    b = limo::bag::EncodeLivoxCustom(0, kTimebase, "livox_frame", pts, MessageEncoding::kCdr);
  }
  return b;
}

const Bytes& Cloud(std::size_t n) {
  static Bytes b;
  if (b.empty()) {
    limo::bag::PointCloud2 c;
    c.sec = 1700000000;
    c.frame_id = "livox_frame";
    c.width = static_cast<std::uint32_t>(n);
    using F = limo::bag::PointField;
    c.fields = {{"x", 0, F::kFloat32, 1},
                {"y", 4, F::kFloat32, 1},
                {"z", 8, F::kFloat32, 1},
                {"intensity", 12, F::kFloat32, 1},
                {"tag", 16, F::kUint8, 1},
                {"line", 17, F::kUint8, 1},
                {"timestamp", 18, F::kFloat64, 1}};
    c.point_step = 26;
    c.row_step = static_cast<std::uint32_t>(26 * n);
    c.data.resize(26 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const float v[4] = {1.0f + 0.001f * i, -2.0f, 0.5f, 10.0f};
      std::memcpy(&c.data[26 * i], v, 16);
      c.data[26 * i + 16] = 0x10;
      c.data[26 * i + 17] = static_cast<std::uint8_t>(i % 4);
      const double t = 1700000000e9 + 5000.0 * static_cast<double>(i);
      std::memcpy(&c.data[26 * i + 18], &t, 8);
    }
    b = limo::bag::Encode(c, MessageEncoding::kCdr);
  }
  return b;
}

void Add(limo::LidarFrame* f, float x, float y, float z, double t, float intensity, int ring) {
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
  f->ring.push_back(static_cast<std::uint16_t>(ring));
}

void Clear(limo::LidarFrame* f) {
  f->scan.points.clear();
  f->scan.times.clear();
  f->scan.intensity.clear();
  f->ring.clear();
  f->dropped_zero = f->dropped_nonfinite = 0;
}

/// A PointField value by datatype, as limo's decoder reads any field (the same per-point cost).
double ReadAs(const std::uint8_t* p, std::uint8_t type) {
  const auto load = [p](auto v) {
    std::memcpy(&v, p, sizeof(v));
    return static_cast<double>(v);
  };
  switch (type) {
    case 1:
      return load(std::int8_t{});
    case 2:
      return load(std::uint8_t{});
    case 3:
      return load(std::int16_t{});
    case 4:
      return load(std::uint16_t{});
    case 5:
      return load(std::int32_t{});
    case 6:
      return load(std::uint32_t{});
    case 7:
      return load(float{});
    case 8:
      return load(double{});
    default:
      return 0.0;
  }
}

/// A CustomMsg through fastcdr, into the same frame as limo's decoder makes.
void FastCdrCustomMsg(Bytes& msg, std::size_t size, limo::LidarFrame* f) {
  using eprosima::fastcdr::Cdr;
  Clear(f);
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(msg.data()), size);
  Cdr cdr(buffer, Cdr::DEFAULT_ENDIAN, Cdr::DDS_CDR);
  cdr.read_encapsulation();
  std::int32_t sec = 0;
  std::uint32_t nsec = 0, point_num = 0, count = 0;
  std::string frame_id;
  std::uint64_t timebase = 0;
  std::uint8_t lidar_id = 0, rsvd[3];
  cdr >> sec >> nsec >> frame_id >> timebase >> point_num >> lidar_id;
  cdr.deserializeArray(rsvd, 3);
  cdr >> count;
  f->stamp_s = static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);
  // As fastcdr's own std::vector deserialisation checks a count: at least a byte an element.
  if (count > size - cdr.getSerializedDataLength()) {
    throw eprosima::fastcdr::exception::NotEnoughMemoryException(
        eprosima::fastcdr::exception::NotEnoughMemoryException::NOT_ENOUGH_MEMORY_MESSAGE_DEFAULT);
  }
  f->scan.points.reserve(count);
  f->scan.times.reserve(count);
  f->scan.intensity.reserve(count);
  f->ring.reserve(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    std::uint32_t offset = 0;
    float x = 0, y = 0, z = 0;
    std::uint8_t refl = 0, tag = 0, line = 0;
    cdr >> offset >> x >> y >> z >> refl >> tag >> line;
    Add(f, x, y, z, f->stamp_s + 1e-9 * static_cast<double>(offset), refl, line);
  }
}

/// A PointCloud2 through fastcdr (data as fastcdr's std::vector<uint8_t>), the same point loop.
void FastCdrPointCloud2(Bytes& msg, std::size_t size, limo::LidarFrame* f) {
  using eprosima::fastcdr::Cdr;
  Clear(f);
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(msg.data()), size);
  Cdr cdr(buffer, Cdr::DEFAULT_ENDIAN, Cdr::DDS_CDR);
  cdr.read_encapsulation();
  std::int32_t sec = 0;
  std::uint32_t nsec = 0, height = 0, width = 0, nfields = 0, point_step = 0, row_step = 0;
  std::string frame_id;
  cdr >> sec >> nsec >> frame_id >> height >> width >> nfields;
  if (nfields > size - cdr.getSerializedDataLength()) {
    throw eprosima::fastcdr::exception::NotEnoughMemoryException(
        eprosima::fastcdr::exception::NotEnoughMemoryException::NOT_ENOUGH_MEMORY_MESSAGE_DEFAULT);
  }
  struct Field {
    std::string name;
    std::uint32_t offset = 0, count = 0;
    std::uint8_t type = 0;
  };
  std::vector<Field> fields(nfields);
  for (Field& fd : fields) cdr >> fd.name >> fd.offset >> fd.type >> fd.count;
  bool big_endian = false, dense = false;
  std::vector<std::uint8_t> data;
  cdr >> big_endian >> point_step >> row_step >> data >> dense;
  f->stamp_s = static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);
  // The fields of this layout (checked once, as limo's decoder does by name).
  const auto at = [&](const char* name) -> const Field& {
    for (const Field& fd : fields)
      if (fd.name == name) return fd;
    throw std::runtime_error(name);
  };
  const Field &ox = at("x"), &oy = at("y"), &oz = at("z"), &oi = at("intensity"), &ol = at("line"),
              &ot = at("timestamp");
  const std::size_t n = static_cast<std::size_t>(width) * height;
  if (n * point_step > data.size()) throw std::runtime_error("data");
  f->scan.points.reserve(n);
  f->scan.times.reserve(n);
  f->scan.intensity.reserve(n);
  f->ring.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = data.data() + i * point_step;
    Add(f,
        static_cast<float>(ReadAs(p + ox.offset, ox.type)),
        static_cast<float>(ReadAs(p + oy.offset, oy.type)),
        static_cast<float>(ReadAs(p + oz.offset, oz.type)),
        1e-9 * ReadAs(p + ot.offset, ot.type),
        static_cast<float>(ReadAs(p + oi.offset, oi.type)),
        static_cast<int>(ReadAs(p + ol.offset, ol.type)));
  }
}

void BM_LimoCustomMsg(benchmark::State& state) {
  const Bytes& b = CustomMsg(static_cast<std::size_t>(state.range(0)));
  limo::LidarFrame f;
  for (auto _ : state) {
    limo::bag::LidarDecodeState s;
    limo::bag::DecodeLivoxCustom(b.data(), b.size(), MessageEncoding::kCdr, {}, &s, &f);
    benchmark::DoNotOptimize(f.scan.points.data());
  }
  state.counters["points"] = static_cast<double>(f.scan.points.size());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_FastCdrCustomMsg(benchmark::State& state) {
  Bytes b = CustomMsg(static_cast<std::size_t>(state.range(0)));
  limo::LidarFrame f;
  for (auto _ : state) {
    FastCdrCustomMsg(b, b.size(), &f);
    benchmark::DoNotOptimize(f.scan.points.data());
  }
  state.counters["points"] = static_cast<double>(f.scan.points.size());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_LimoPointCloud2(benchmark::State& state) {
  const Bytes& b = Cloud(static_cast<std::size_t>(state.range(0)));
  limo::LidarFrame f;
  for (auto _ : state) {
    limo::bag::LidarDecodeState s;
    limo::bag::DecodePointCloud2(b.data(), b.size(), MessageEncoding::kCdr, {}, &s, &f);
    benchmark::DoNotOptimize(f.scan.points.data());
  }
  state.counters["points"] = static_cast<double>(f.scan.points.size());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_FastCdrPointCloud2(benchmark::State& state) {
  Bytes b = Cloud(static_cast<std::size_t>(state.range(0)));
  limo::LidarFrame f;
  for (auto _ : state) {
    FastCdrPointCloud2(b, b.size(), &f);
    benchmark::DoNotOptimize(f.scan.points.data());
  }
  state.counters["points"] = static_cast<double>(f.scan.points.size());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// Truncated in the middle of the points: time to the exception.
template <bool kCloud>
void BM_LimoTruncated(benchmark::State& state) {
  const Bytes& b = kCloud ? Cloud(static_cast<std::size_t>(state.range(0)))
                          : CustomMsg(static_cast<std::size_t>(state.range(0)));
  limo::LidarFrame f;
  benchmark::IterationCount errors = 0;
  for (auto _ : state) {
    limo::bag::LidarDecodeState s;
    try {
      if (kCloud) {
        limo::bag::DecodePointCloud2(b.data(), b.size() / 2, MessageEncoding::kCdr, {}, &s, &f);
      } else {
        limo::bag::DecodeLivoxCustom(b.data(), b.size() / 2, MessageEncoding::kCdr, {}, &s, &f);
      }
    } catch (const limo::Error&) {
      ++errors;
    }
  }
  state.counters["threw"] = static_cast<double>(errors == state.iterations());
}

template <bool kCloud>
void BM_FastCdrTruncated(benchmark::State& state) {
  Bytes b = kCloud ? Cloud(static_cast<std::size_t>(state.range(0)))
                   : CustomMsg(static_cast<std::size_t>(state.range(0)));
  limo::LidarFrame f;
  benchmark::IterationCount errors = 0;
  for (auto _ : state) {
    try {
      if (kCloud) {
        FastCdrPointCloud2(b, b.size() / 2, &f);
      } else {
        FastCdrCustomMsg(b, b.size() / 2, &f);
      }
    } catch (const eprosima::fastcdr::exception::NotEnoughMemoryException&) {
      ++errors;
    }
  }
  state.counters["threw"] = static_cast<double>(errors == state.iterations());
}

constexpr int kReps = 5;
BENCHMARK(BM_LimoCustomMsg)->Arg(20000)->Repetitions(kReps)->ReportAggregatesOnly(true);
BENCHMARK(BM_FastCdrCustomMsg)->Arg(20000)->Repetitions(kReps)->ReportAggregatesOnly(true);
BENCHMARK(BM_LimoPointCloud2)->Arg(20000)->Repetitions(kReps)->ReportAggregatesOnly(true);
BENCHMARK(BM_FastCdrPointCloud2)->Arg(20000)->Repetitions(kReps)->ReportAggregatesOnly(true);
BENCHMARK_TEMPLATE(BM_LimoTruncated, false)
    ->Arg(20000)
    ->Repetitions(kReps)
    ->ReportAggregatesOnly(true);
BENCHMARK_TEMPLATE(BM_FastCdrTruncated, false)
    ->Arg(20000)
    ->Repetitions(kReps)
    ->ReportAggregatesOnly(true);
BENCHMARK_TEMPLATE(BM_LimoTruncated, true)
    ->Arg(20000)
    ->Repetitions(kReps)
    ->ReportAggregatesOnly(true);
BENCHMARK_TEMPLATE(BM_FastCdrTruncated, true)
    ->Arg(20000)
    ->Repetitions(kReps)
    ->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
