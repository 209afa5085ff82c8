// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Regression tests for what the libFuzzer targets of fuzz/ found (see fuzz/README.md), and for
// the nastiest inputs tried on the parsers: each must end in a limo::Error (or a correct
// result), never in a crash, a hang, a huge allocation or undefined behaviour. The reproducers
// are inline; under scripts/test_sanitizers.sh a regression is also a sanitizer report.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "eval/internal.hpp"
#include "io/internal.hpp"
#include "limo/bag/messages.hpp"
#include "limo/core/error.hpp"
#include "limo/eval/evaluate.hpp"
#include "limo/io/config_yaml.hpp"
#include "limo/io/encoder_csv.hpp"
#include "limo/io/point_cloud.hpp"
#include "limo/io/result_yaml.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/calibrate.hpp"

namespace limo {
namespace {

namespace fs = std::filesystem;

using Bytes = std::vector<std::uint8_t>;

std::string Text(const Bytes& b) { return std::string(b.begin(), b.end()); }

/// Runs fn; returns the code of the limo::Error it throws (a failure if none, or another type).
ErrorCode CodeOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.code();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a limo::Error: " << e.what();
    return ErrorCode::kNotConverged;
  }
  ADD_FAILURE() << "no limo::Error thrown";
  return ErrorCode::kNotConverged;
}

Scan ReadPcdText(const std::string& bytes, const PointReadOptions& options = {}) {
  PointReadInfo info;
  return detail::ReadPcd("fuzz.pcd", bytes, options, &info);
}

Scan ReadPlyText(const std::string& bytes, const PointReadOptions& options = {}) {
  PointReadInfo info;
  return detail::ReadPly("fuzz.ply", bytes, options, &info);
}

std::string TempFile(const std::string& name, const std::string& bytes) {
  const fs::path dir = fs::path(::testing::TempDir()) / "limo_test_fuzz_regressions";
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

/// Seconds fn takes (the hang regressions must return at once).
double Seconds(const std::function<void()>& fn) {
  const auto t0 = std::chrono::steady_clock::now();
  fn();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ---------------------------------------------------------------------------------------------
// PCD
// ---------------------------------------------------------------------------------------------

// fuzz_pcd, first run on its seed corpus: every binary_compressed file with points computed the
// columns' addresses as nullptr + offset before decompressing (UBSan: "applying non-zero offset
// 16 to null pointer", src/io_pcd.cpp RecordColumns).
TEST(FuzzRegressionPcd, CompressedColumnsAreNotOffsetFromNull) {
  const Bytes body = {
      0x50, 0x00, 0x00, 0x00, 0x50, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x40, 0x00, 0x01, 0x80,
      0x3e, 0x20, 0x05, 0x03, 0x3f, 0x00, 0x00, 0x40, 0x20, 0x03, 0x00, 0x80, 0x20, 0x03, 0x00,
      0xa0, 0x20, 0x03, 0x00, 0xc0, 0x20, 0x03, 0x00, 0xe0, 0x20, 0x03, 0x04, 0x00, 0x40, 0x00,
      0x00, 0x10, 0x20, 0x03, 0x00, 0x20, 0x20, 0x03, 0x00, 0x30, 0x20, 0x03, 0x02, 0x07, 0x00,
      0x64, 0x20, 0x03, 0x00, 0xc8, 0x20, 0x03, 0x02, 0x2c, 0x01, 0x07, 0x20, 0x1e, 0x06, 0x00,
      0x00, 0xe8, 0x03, 0x00, 0x00, 0xd0, 0x20, 0x0a, 0x03, 0xb8, 0x0b, 0x00, 0x00,
  };
  const std::string file =
      "VERSION 0.7\nFIELDS x y z intensity t\nSIZE 4 4 4 2 4\nTYPE F F F U U\nCOUNT 1 1 1 2 1\n"
      "WIDTH 4\nHEIGHT 1\nPOINTS 4\nDATA binary_compressed\n" +
      Text(body);
  PointReadOptions options;
  options.time_unit = TimeUnit::kMicroseconds;
  options.drop_zero_points = false;
  const Scan scan = ReadPcdText(file, options);
  ASSERT_EQ(scan.points.size(), 4u);
  ASSERT_EQ(scan.intensity.size(), 4u);
  ASSERT_EQ(scan.times.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(scan.points[i], Eigen::Vector3d(0.25 * i, 1 + 0.25 * i, 2 + 0.25 * i)) << i;
    EXPECT_EQ(scan.intensity[i], 100.0f * static_cast<float>(i)) << i;  // first of COUNT 2
    EXPECT_DOUBLE_EQ(scan.times[i], 1e-3 * i) << i;
  }
}

// A 3 KB ascii header with 300 fields of COUNT 2^20 asked for a 1.2 GB per-token table before
// the data size was checked (src/io_pcd.cpp ReadAsciiBody).
TEST(FuzzRegressionPcd, HugeAsciiRowIsRejectedBeforeAllocating) {
  std::string fields = "x y z", sizes = "4 4 4", types = "F F F", counts = "1 1 1";
  for (int i = 0; i < 300; ++i) {
    fields += " f" + std::to_string(i);
    sizes += " 4";
    types += " F";
    counts += " 1048576";
  }
  const std::string header = "VERSION 0.7\nFIELDS " + fields + "\nSIZE " + sizes + "\nTYPE " +
                             types + "\nCOUNT " + counts + "\nWIDTH 1\nHEIGHT 1\nPOINTS 1\n";
  PointReadOptions options;
  options.require_time = false;
  double s = Seconds([&] {
    EXPECT_EQ(CodeOf([&] { ReadPcdText(header + "DATA ascii\n1 2 3\n", options); }),
              ErrorCode::kParse);
  });
  EXPECT_LT(s, 5.0);
  // No points: no row is read, an empty cloud.
  std::string empty = header + "DATA ascii\n";
  empty.replace(empty.find("WIDTH 1"), 7, "WIDTH 0");
  empty.replace(empty.find("POINTS 1"), 8, "POINTS 0");
  s = Seconds([&] { EXPECT_TRUE(ReadPcdText(empty, options).points.empty()); });
  EXPECT_LT(s, 5.0);
}

TEST(FuzzRegressionPcd, HeaderClaiming2To40Points) {
  const std::string head =
      "VERSION 0.7\nFIELDS x y z t\nSIZE 4 4 4 8\nTYPE F F F F\nWIDTH 1099511627776\n"
      "HEIGHT 1\nPOINTS 1099511627776\n";
  for (const char* data : {"ascii", "binary", "binary_compressed"}) {
    std::string file = head + "DATA " + data + "\n1 2 3 4\n";
    if (std::string(data) == "binary_compressed") {
      // 8-byte size header: 16 compressed bytes claiming the whole cloud.
      file = head + "DATA binary_compressed\n" + std::string("\x10\0\0\0\0\0\0\0", 8) +
             std::string(16, '\0');
    }
    EXPECT_EQ(CodeOf([&] { ReadPcdText(file); }), ErrorCode::kParse) << data;
  }
  // WIDTH x HEIGHT and POINTS x point size overflow 64 bits.
  EXPECT_EQ(CodeOf([&] {
              ReadPcdText(
                  "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4294967296\n"
                  "HEIGHT 4294967296\nDATA binary\n");
            }),
            ErrorCode::kParse);
  EXPECT_EQ(CodeOf([&] {
              ReadPcdText(
                  "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1048576 1 1\n"
                  "WIDTH 2305843009213693952\nHEIGHT 1\nDATA binary\n",
                  PointReadOptions{"", TimeUnit::kAuto, true, false});
            }),
            ErrorCode::kParse);
}

TEST(FuzzRegressionPcd, CompressedSizesThatLie) {
  const std::string head =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n"
      "DATA binary_compressed\n";
  PointReadOptions options;
  options.require_time = false;
  const auto sizes = [](std::uint32_t c, std::uint32_t u) {
    std::string s(8, '\0');
    std::memcpy(s.data(), &c, 4);
    std::memcpy(s.data() + 4, &u, 4);
    return s;
  };
  // compressed size past the end, uncompressed size != POINTS x 12, garbage LZF, short header
  for (const std::string& tail : {sizes(0xffffffffu, 24) + std::string(4, '\0'),
                                  sizes(4, 0xffffffffu) + std::string(4, '\0'),
                                  sizes(4, 24) + std::string("\xff\xff\xff\xff", 4),
                                  std::string("\x04\0\0", 3)}) {
    EXPECT_EQ(CodeOf([&] { ReadPcdText(head + tail, options); }), ErrorCode::kParse);
  }
}

// ---------------------------------------------------------------------------------------------
// PLY
// ---------------------------------------------------------------------------------------------

TEST(FuzzRegressionPly, HugeVertexAndListCounts) {
  const std::string props = "property float x\nproperty float y\nproperty float z\n";
  PointReadOptions options;
  options.require_time = false;
  for (const char* format : {"ascii", "binary_little_endian"}) {
    const std::string head = std::string("ply\nformat ") + format + " 1.0\n";
    // 2^64 - 1 vertices.
    EXPECT_EQ(CodeOf([&] {
                ReadPlyText(
                    head + "element vertex 18446744073709551615\n" + props + "end_header\n1 2 3\n",
                    options);
              }),
              ErrorCode::kParse)
        << format;
    // An element of 2^64 - 1 records before the vertices.
    EXPECT_EQ(CodeOf([&] {
                ReadPlyText(head + "element junk 18446744073709551615\nproperty uchar a\n" +
                                "element vertex 1\n" + props + "end_header\n1 2 3\n",
                            options);
              }),
              ErrorCode::kParse)
        << format;
  }
  // A list before the vertices in a binary file cannot be skipped: rejected.
  EXPECT_EQ(CodeOf([&] {
              ReadPlyText(
                  "ply\nformat binary_little_endian 1.0\nelement face 1\n"
                  "property list uint int vertex_indices\nelement vertex 1\n" +
                      props + "end_header\n" + std::string("\xff\xff\xff\xff", 4),
                  options);
            }),
            ErrorCode::kParse);
  // In ascii, a face claiming 2^32 - 1 indices after the vertices is not read.
  const Scan scan =
      ReadPlyText("ply\nformat ascii 1.0\nelement vertex 1\n" + props +
                      "element face 1\nproperty list uint int vertex_indices\nend_header\n1 2 3\n"
                      "4294967295 0 0 0\n",
                  options);
  ASSERT_EQ(scan.points.size(), 1u);
  EXPECT_EQ(scan.points[0], Eigen::Vector3d(1, 2, 3));
}

// ---------------------------------------------------------------------------------------------
// Encoder CSV
// ---------------------------------------------------------------------------------------------

TEST(FuzzRegressionEncoder, ExtremeNumbers) {
  const EncoderSamples s =
      detail::ParseEncoderCsv("fuzz.csv", "time,angle\n1e308,0\n1.7976931348623157e308,-1e308\n");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.times[1], std::numeric_limits<double>::max());
  EXPECT_EQ(s.angles[1], -1e308);
  // Out of range of a double, not finite, not a number.
  EXPECT_EQ(CodeOf([] { detail::ParseEncoderCsv("f", "time,angle\n0,0\n1e309,1\n"); }),
            ErrorCode::kParse);
  EXPECT_EQ(CodeOf([] { detail::ParseEncoderCsv("f", "time,angle\n0,0\ninf,1\n"); }),
            ErrorCode::kInvalidInput);
  EXPECT_EQ(CodeOf([] { detail::ParseEncoderCsv("f", "time,angle\n0,0\n1,nan\n"); }),
            ErrorCode::kInvalidInput);
  EXPECT_EQ(CodeOf([] { detail::ParseEncoderCsv("f", "time,angle\n0,0\n1,0x10\n"); }),
            ErrorCode::kParse);
  // NUL bytes and a header with no data.
  EXPECT_EQ(CodeOf([] { detail::ParseEncoderCsv("f", std::string("time,angle\n0\0,1\n", 16)); }),
            ErrorCode::kParse);
  EXPECT_EQ(CodeOf([] { detail::ParseEncoderCsv("f", "time,angle,time\n"); }), ErrorCode::kParse);
  EXPECT_EQ(CodeOf([] { detail::ParseEncoderCsv("f", ""); }), ErrorCode::kParse);
}

TEST(FuzzRegressionEncoder, InMemoryParserMatchesTheFileReader) {
  const std::string text = "# dump\nangle, Time\n0.5,1\n1.5,2\n";
  const EncoderSamples a = detail::ParseEncoderCsv("x.csv", text);
  const EncoderSamples b = ReadEncoderCsv(TempFile("x.csv", text));
  EXPECT_EQ(a.times, b.times);
  EXPECT_EQ(a.angles, b.angles);
  const std::string bad = "time,angle\n1,0\n1,1\n";
  const std::string path = TempFile("bad.csv", bad);
  try {
    ReadEncoderCsv(path);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    try {
      detail::ParseEncoderCsv(path, bad);
      ADD_FAILURE() << "no error";
    } catch (const Error& f) {
      EXPECT_STREQ(e.what(), f.what());
      EXPECT_EQ(e.code(), f.code());
    }
  }
}

// ---------------------------------------------------------------------------------------------
// YAML: rig, config, regions, result
// ---------------------------------------------------------------------------------------------

/// A complete extrinsic and motor (ParseRig requires them), for tests about other values.
const std::string kExtrinsic =
    "extrinsic: {roll_deg: 0, pitch_deg: 0, yaw_deg: 0, x_m: 0, y_m: 0, z_m: 0}\n";
const std::string kRig = kExtrinsic + "motor: {sign: 1, units: rad}\n";

TEST(FuzzRegressionYaml, DeeplyNestedDocuments) {
  const std::string flow = "extrinsic: " + std::string(20000, '[') + std::string(20000, ']');
  std::string block;
  for (int i = 0; i < 3000; ++i) block += std::string(2 * i, ' ') + "k:\n";
  for (const std::string& text : {flow, block}) {
    EXPECT_EQ(CodeOf([&] { ParseRig(text); }), ErrorCode::kParse);
    EXPECT_EQ(CodeOf([&] { ParseConfig(text); }), ErrorCode::kParse);
    EXPECT_EQ(CodeOf([&] { detail::ParseRegions(text, "r.yaml"); }), ErrorCode::kParse);
  }
}

TEST(FuzzRegressionYaml, NastyScalars) {
  const std::string motor = "motor: {sign: 1, units: rad}\n";
  const std::string e = "pitch_deg: 0, yaw_deg: 0, x_m: 0, y_m: 0, z_m: 0";
  EXPECT_EQ(CodeOf([&] { ParseRig("extrinsic: {roll_deg: 1e999, " + e + "}\n" + motor); }),
            ErrorCode::kParse);
  EXPECT_EQ(CodeOf([&] { ParseRig("extrinsic: {roll_deg: .nan, " + e + "}\n" + motor); }),
            ErrorCode::kInvalidInput);
  EXPECT_EQ(CodeOf([] {
              ParseRig(kExtrinsic +
                       "motor: {sign: 1, units: counts, counts_per_rev: "
                       "99999999999999999999}");
            }),
            ErrorCode::kParse);
  EXPECT_EQ(CodeOf([] { ParseRig(kExtrinsic + "motor: {sign: .inf, units: rad}"); }),
            ErrorCode::kInvalidInput);
  // Self-referencing aliases: read (nothing walks them) or rejected, never a loop.
  for (const char* text : {"extrinsic: &x {roll_deg: 1, self: *x}", "extrinsic: &x [*x]"}) {
    try {
      ParseRig(text);
    } catch (const Error&) {
    }
    try {
      ParseConfig(text);
    } catch (const Error&) {
    }
  }
  EXPECT_EQ(CodeOf([] { ParseConfig("seed: -1"); }), ErrorCode::kInvalidConfig);
  EXPECT_EQ(CodeOf([] { ParseConfig("solver: {max_iterations: 1e400}"); }),
            ErrorCode::kInvalidConfig);
  EXPECT_EQ(CodeOf([] { ParseConfig("outer: {levels: [[]]}"); }), ErrorCode::kInvalidConfig);
  EXPECT_EQ(CodeOf([] { ParseConfig(std::string("seed: 1\0\n", 9)); }), ErrorCode::kParse);
  EXPECT_EQ(CodeOf([] {
              detail::ParseRegions("regions: [{min: [0, 0, 0], max: [1e308, 1e308, .inf]}]",
                                   "r.yaml");
            }),
            ErrorCode::kParse);
  EXPECT_EQ(CodeOf([] {
              detail::ParseRegions("regions: [{min: [0, 0, 0], max: [-1e308, 1, 1]}]", "r.yaml");
            }),
            ErrorCode::kInvalidInput);
}

TEST(FuzzRegressionYaml, RegionParserMatchesTheFileReader) {
  const std::string text = "regions:\n  - {name: a, min: [0, 0, 0], max: [2, 3, 0.1]}\n";
  const std::vector<PlaneRegion> a = detail::ParseRegions(text, "x.yaml");
  const std::vector<PlaneRegion> b = ReadRegions(TempFile("x.yaml", text));
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(a[0].name, b[0].name);
  EXPECT_EQ(a[0].center, b[0].center);
  EXPECT_EQ(a[0].axes, b[0].axes);
  EXPECT_EQ(a[0].half_size, b[0].half_size);
}

// fuzz_result: ReadResult let yaml-cpp's exceptions through (YAML::TypedBadConversion from
// as<std::string>() on a map), which ended the program (src/io/result_yaml.cpp ReadResult).
TEST(FuzzRegressionYaml, ResultValueOfTheWrongKind) {
  for (const char* text : {"calibration:\n  uncertainty:\n    verdict:\n      roll_deg: {a: 1}\n",
                           "calibration:\n  timings: {read: [1, 2]}\n",
                           "calibration:\n  timings: {[1]: 2}\n",
                           "calibration:\n  warnings: [{a: b}]\n",
                           "calibration:\n  uncertainty: {stddev: {x_m: abc}}\n"}) {
    EXPECT_EQ(CodeOf([&] { ReadResult(TempFile("result.yaml", kRig + text)); }), ErrorCode::kParse)
        << text;
  }
}

// A result's normal histogram: 65536 x 65536 bins overflowed int, and counts of 2^31 - 1 asked
// for 25 GB of normals (src/io/result_yaml.cpp NormalsFromHistogram).
TEST(FuzzRegressionYaml, ResultHistogramThatLies) {
  const std::string head = kRig + "calibration:\n  diagnostics:\n    normals_before: ";
  for (const char* h : {"{theta_bins: 65536, phi_bins: 65536, counts: []}",
                        "{theta_bins: 2, phi_bins: 1, counts: [2147483647, 2147483647]}",
                        "{theta_bins: -1, phi_bins: -1, counts: [1]}",
                        "{theta_bins: 1, phi_bins: 1, counts: {a: 1}}"}) {
    EXPECT_EQ(CodeOf([&] { ReadResult(TempFile("hist.yaml", head + h + "\n")); }),
              ErrorCode::kParse)
        << h;
  }
  const CalibrationResult r = ReadResult(TempFile(
      "hist.yaml", head + "{bin_deg: 90, theta_bins: 1, phi_bins: 4, counts: [1, 0, 2, -5]}\n"));
  EXPECT_EQ(r.diagnostics.normals_before.size(), 3u);
}

// ---------------------------------------------------------------------------------------------
// ROS messages (fuzz_messages: selector byte 1 = PointCloud2, then an option byte, then these)
// ---------------------------------------------------------------------------------------------

// A PointCloud2 of width 0 and height 2^32 - 1 (row_step 0 passes the size check) looped over
// 4 billion empty rows (src/bag/messages.cpp DecodePointCloud2).
TEST(FuzzRegressionMessages, PointCloud2WithoutColumnsReturnsAtOnce) {
  const Bytes msg = {
      0x03, 0x00, 0x00, 0x00, 0x00, 0xf1, 0x53, 0x65, 0x00, 0x65, 0xcd, 0x1d, 0x05, 0x00, 0x00,
      0x00, 0x6c, 0x69, 0x64, 0x61, 0x72, 0x01, 0x00, 0x03, 0x2e, 0x00, 0x00, 0x00, 0x00, 0x06,
      0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x78, 0x00, 0x00, 0x00, 0x00, 0x07, 0x2f, 0x00,
      0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x79, 0x04, 0x00, 0x00, 0x00, 0x07, 0x01, 0x00, 0x00,
      0x00, 0x01, 0x00, 0x00, 0x00, 0x7a, 0x08, 0x00, 0x00, 0x00, 0x07, 0x01, 0x00, 0x00, 0x00,
      0x09, 0x00, 0x00, 0x00, 0x69, 0x6e, 0x74, 0x65, 0x6e, 0x73, 0x69, 0x74, 0x79, 0x0c, 0x00,
      0x00, 0x00, 0x07, 0x01, 0x00, 0x00, 0x00, 0x04, 0x00, 0x00, 0x00, 0x72, 0x69, 0x6e, 0x67,
      0x10, 0x00, 0x00, 0x00, 0x04, 0x01, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x74, 0x12,
      0x00, 0x00, 0x00, 0x08, 0x01, 0x00, 0x00, 0x00, 0x00, 0x1a, 0x00, 0x00, 0x00, 0x4e, 0x00,
      0x00, 0x00, 0x4e, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3f, 0x00, 0x00, 0x00, 0x40, 0x00,
      0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00,
      0x00, 0xf1, 0x53, 0x65, 0x15, 0xcd, 0x5b, 0x07, 0x05, 0x00, 0x00, 0x00, 0x6c, 0x69, 0x76,
      0x6f, 0x78, 0x15, 0xcd, 0x85, 0x3d, 0xfe, 0x9c, 0x97, 0x17, 0x03, 0x00, 0x00, 0x00, 0x00,
      0x00, 0x00, 0x00, 0x03, 0x00, 0x00, 0x09, 0xff, 0xff, 0x00, 0x00, 0x72, 0x69, 0x6e, 0x67,
      0x10, 0x00, 0x00, 0x00, 0x04, 0x01, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0xff,
  };
  bag::LidarDecodeState state;
  LidarFrame frame;
  const double s = Seconds(
      [&] { bag::DecodePointCloud2(msg.data(), msg.size(), LidarStream{}, &state, &frame); });
  EXPECT_LT(s, 5.0);
  EXPECT_TRUE(frame.scan.points.empty());
}

// A field offset of 2^32 - 1 wrapped around in `offset + size <= point_step` (uint32), so the
// field was read 4 GB past the cloud (ASan: SEGV in ReadAs).
TEST(FuzzRegressionMessages, PointCloud2FieldOffsetDoesNotWrap) {
  const Bytes msg = {
      0x03, 0x00, 0x00, 0x00, 0x00, 0xf1, 0x53, 0x65, 0x00, 0x65, 0xcd, 0x1d, 0x05, 0x00, 0x00,
      0x00, 0x6c, 0x69, 0x64, 0x61, 0x72, 0x01, 0x00, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00, 0x06,
      0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x78, 0x00, 0x00, 0x00, 0x00, 0x07, 0x01, 0x00,
      0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x79, 0xff, 0xff, 0xff, 0xff, 0x07, 0x01, 0x00, 0x00,
      0x00, 0x01, 0x00, 0x00, 0x00, 0x7a, 0x08, 0x00, 0x00, 0x00, 0x07, 0x01, 0x00, 0x00, 0x00,
      0x09, 0x00, 0x00, 0x00, 0x69, 0x6e, 0x74, 0x65, 0x6e, 0x73, 0x69, 0x74, 0x79, 0x0c, 0x00,
      0x00, 0x00, 0x07, 0x01, 0x00, 0x00, 0x00, 0x04, 0x00, 0x00, 0x00, 0x72, 0x69, 0x6e, 0x67,
      0x10, 0x00, 0x00, 0x00, 0x04, 0x01, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x74, 0x12,
      0x00, 0x00, 0x00, 0x08, 0x01, 0x00, 0x00, 0x00, 0x00, 0x1a, 0x00, 0x00, 0x00, 0x4e, 0x00,
      0x00, 0x00, 0x4e, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3f, 0x00, 0x00, 0x00, 0x40, 0x00,
      0x00, 0x80, 0xbf, 0x00, 0x00, 0x48, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,
      0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,
      0xff, 0xff, 0x21, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,
      0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,
      0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x00, 0x00, 0x07, 0x01, 0x00, 0x00,
      0x00, 0x09, 0x00, 0x00, 0x00, 0x01,
  };
  bag::LidarDecodeState state;
  LidarFrame frame;
  EXPECT_EQ(CodeOf([&] {
              bag::DecodePointCloud2(msg.data(), msg.size(), LidarStream{}, &state, &frame);
            }),
            ErrorCode::kParse);
}

// A float32 `ring` field holding NaN was cast to int (UBSan: "-nan is outside the range of
// representable values of type 'int'").
TEST(FuzzRegressionMessages, PointCloud2NonFiniteRing) {
  const Bytes msg = {
      0xe0, 0x00, 0x00, 0x00, 0x00, 0xf1, 0x53, 0x65, 0x00, 0x65, 0xcd, 0x1d, 0x05, 0x00, 0x00,
      0x00, 0x6c, 0x69, 0x64, 0x61, 0x72, 0x01, 0x00, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00, 0x06,
      0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x78, 0x00, 0x00, 0x00, 0x00, 0x07, 0x01, 0x00,
      0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x79, 0x04, 0x00, 0x00, 0x00, 0x07, 0x01, 0x00, 0x00,
      0x00, 0x01, 0x00, 0x00, 0x00, 0x7a, 0x08, 0x00, 0x00, 0x00, 0x07, 0x01, 0x00, 0x00, 0x00,
      0x09, 0x00, 0x00, 0x00, 0x69, 0x6e, 0x74, 0x65, 0x6e, 0x73, 0x69, 0x74, 0x79, 0x0c, 0x00,
      0x00, 0x00, 0x07, 0x01, 0x00, 0x00, 0x00, 0x04, 0x00, 0x00, 0x00, 0x72, 0x69, 0x6e, 0x67,
      0x08, 0x00, 0x00, 0x00, 0x07, 0x01, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x74, 0x12,
      0x00, 0x00, 0x00, 0x08, 0x01, 0x00, 0x00, 0x00, 0x00, 0x1a, 0x00, 0x00, 0x00, 0x4e, 0x00,
      0x00, 0x00, 0x4e, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3f, 0x00, 0x00, 0x00, 0x40, 0x00,
      0x00, 0x80, 0xbf, 0x00, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,
      0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,
      0xff, 0x42, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x00, 0x40,
      0x00, 0x00, 0x00, 0x00, 0x00, 0x3f, 0x00, 0x00, 0x40, 0x40, 0x00, 0x00, 0x00, 0x48, 0x42,
      0x02, 0x00, 0xfc, 0xa9, 0xf1, 0xd2, 0x4d, 0x62, 0x60, 0x3f, 0x01,
  };
  LidarStream lidar;
  lidar.time_unit = TimeUnit::kMicroseconds;
  bag::LidarDecodeState state;
  LidarFrame frame;
  bag::DecodePointCloud2(msg.data(), msg.size(), lidar, &state, &frame);
  ASSERT_EQ(frame.ring.size(), frame.scan.points.size());
  // Its `ring` field is z (same offset): the kept points have ring = z, clamped.
  ASSERT_FALSE(frame.ring.empty());
  for (std::size_t i = 0; i < frame.ring.size(); ++i) {
    const double z = frame.scan.points[i].z();
    EXPECT_EQ(frame.ring[i], z < 0 ? 0 : z > 65535 ? 65535 : static_cast<std::uint16_t>(z)) << i;
  }
}

TEST(FuzzRegressionMessages, RingValuesAreClamped) {
  // One point: x y z float32, ring float64, t float64, through the decoder.
  for (const double ring : {std::nan(""), 1e300, -1e300, -3.5, 7.9, 70000.0}) {
    bag::ByteWriter w;
    bag::WriteHeader(&w, 1, 100.0, "l");
    w.U32(1);  // height
    w.U32(1);  // width
    w.U32(5);
    const char* names[] = {"x", "y", "z", "ring", "t"};
    const std::uint32_t offsets[] = {0, 4, 8, 12, 20};
    const std::uint8_t types[] = {7, 7, 7, 8, 8};
    for (int i = 0; i < 5; ++i) {
      w.String(names[i]);
      w.U32(offsets[i]);
      w.U8(types[i]);
      w.U32(1);
    }
    w.U8(0);
    w.U32(28);
    w.U32(28);
    w.U32(28);
    w.F32(1.0f);
    w.F32(2.0f);
    w.F32(3.0f);
    w.F64(ring);
    w.F64(0.001);
    w.U8(1);
    bag::LidarDecodeState state;
    LidarFrame frame;
    bag::DecodePointCloud2(w.bytes().data(), w.bytes().size(), LidarStream{}, &state, &frame);
    ASSERT_EQ(frame.ring.size(), 1u);
    const std::uint16_t want = std::isnan(ring) || ring < 0 ? 0 : ring > 65535 ? 65535 : 7;
    EXPECT_EQ(frame.ring[0], want) << ring;
  }
}

TEST(FuzzRegressionMessages, CountsThatLie) {
  // A Livox CustomMsg claiming 2^32 - 1 points, a JointState with 2^32 - 1 names, a String of
  // 2^32 - 1 bytes: each throws kParse without allocating for the claim.
  bag::ByteWriter livox;
  bag::WriteHeader(&livox, 1, 1.0, "");
  livox.U64(0);
  livox.U32(0);
  livox.U32(0);
  livox.U32(0xffffffffu);
  bag::LidarDecodeState state;
  LidarFrame frame;
  EXPECT_EQ(CodeOf([&] {
              bag::DecodeLivoxCustom(
                  livox.bytes().data(), livox.bytes().size(), LidarStream{}, &state, &frame);
            }),
            ErrorCode::kParse);
  bag::ByteWriter joint;
  bag::WriteHeader(&joint, 1, 1.0, "");
  joint.U32(0xffffffffu);
  bag::ByteWriter text;
  text.U32(0xffffffffu);
  MotorMessage m;
  const bag::StampedIntLayout layout;
  EXPECT_EQ(CodeOf([&] {
              bag::DecodeMotor(MotorMessageType::kJointState,
                               layout,
                               joint.bytes().data(),
                               joint.bytes().size(),
                               "",
                               &m);
            }),
            ErrorCode::kParse);
  EXPECT_EQ(
      CodeOf([&] {
        bag::DecodeMotor(
            MotorMessageType::kString, layout, text.bytes().data(), text.bytes().size(), "", &m);
      }),
      ErrorCode::kParse);
  double v = 0.0;
  EXPECT_FALSE(bag::ParsePositionString("Position:1e999,", &v));
  EXPECT_FALSE(bag::ParsePositionString(std::string("Position:\0", 10), &v));
  EXPECT_FALSE(bag::ParseStampedIntDefinition("Header header\nint128 x\n").valid);
}

}  // namespace
}  // namespace limo
