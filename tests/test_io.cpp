// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Tests of the PCD / PLY / encoder-CSV readers and writers.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "limo/core/error.hpp"
#include "limo/io/encoder_csv.hpp"
#include "limo/io/point_cloud.hpp"

namespace limo {
namespace {

namespace fs = std::filesystem;

const std::string kPandar = std::string(LIMO_DATA_DIR) + "/real/pjlab_factory_room_pandar64_1.pcd";
const std::string kHdl32 = std::string(LIMO_DATA_DIR) + "/real/fastgicp_hdl32_251370668.pcd";

std::string TempPath(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / "limo_test_io";
  fs::create_directories(dir);
  return (dir / name).string();
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(f.good()) << path;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

template <typename T>
std::string Raw(T v) {
  std::string s(sizeof(T), '\0');
  std::memcpy(s.data(), &v, sizeof(T));
  return s;
}

/// Runs fn and returns the limo::Error it throws (a test failure if it throws none).
Error CatchError(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "expected a limo::Error";
  return Error(ErrorCode::kNotConverged, "<no error thrown>");
}

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

PointReadOptions NoTime() {
  PointReadOptions o;
  o.require_time = false;
  return o;
}

/// A scan with values that are not exactly representable as float.
Scan MakeScan(std::size_t n, bool with_intensity, bool with_times) {
  Scan s;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 0.001 * static_cast<double>(i);
    s.points.emplace_back(10.0 * std::cos(a) + 0.1, -7.3 * std::sin(a) + 1e-7, 0.3 * a - 2.0);
    if (with_intensity) s.intensity.push_back(static_cast<float>(i % 256) + 0.25f);
    if (with_times) s.times.push_back(1639647695.650245 + 1.0e-7 * static_cast<double>(i));
  }
  return s;
}

/// A compressed PCD payload of only LZF literal runs (valid LZF, no compression).
std::string LzfLiterals(const std::string& data) {
  std::string out;
  for (std::size_t i = 0; i < data.size(); i += 32) {
    const std::size_t len = std::min<std::size_t>(32, data.size() - i);
    out += static_cast<char>(len - 1);
    out += data.substr(i, len);
  }
  return out;
}

std::size_t HeaderEnd(const std::string& bytes, const std::string& last_line) {
  const std::size_t p = bytes.find(last_line);
  return p == std::string::npos ? std::string::npos : bytes.find('\n', p) + 1;
}

// ---------------------------------------------------------------------------------------------
// Round trips

class RoundTrip : public ::testing::TestWithParam<CloudFormat> {};

TEST_P(RoundTrip, PointsIntensityAndTimesAreExact) {
  const Scan in = MakeScan(1500, true, true);
  const std::string path = TempPath(std::string("rt_") + ToString(GetParam()));
  WritePointCloud(path, in, GetParam());
  PointReadInfo info;
  const Scan out = ReadPointCloud(path, {}, &info);
  ASSERT_EQ(out.size(), in.size());
  ASSERT_EQ(out.times.size(), in.size());
  ASSERT_EQ(out.intensity.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(out.points[i][k], static_cast<double>(static_cast<float>(in.points[i][k])))
          << "point " << i << " coord " << k;
    }
    ASSERT_EQ(out.intensity[i], in.intensity[i]) << i;
    ASSERT_EQ(out.times[i], in.times[i]) << i;
  }
  EXPECT_EQ(info.time_field, "t");
  EXPECT_EQ(info.time_unit, "s");
  EXPECT_EQ(info.points_in_file, in.size());
  EXPECT_EQ(info.dropped_zero, 0u);
  EXPECT_EQ(info.dropped_nonfinite, 0u);
  const bool pcd = std::string(ToString(GetParam())).rfind("pcd", 0) == 0;
  EXPECT_EQ(info.format.substr(0, 3), pcd ? "pcd" : "ply");
}

TEST_P(RoundTrip, WithoutIntensityOrTimes) {
  const Scan in = MakeScan(100, false, false);
  const std::string path = TempPath(std::string("rt_plain_") + ToString(GetParam()));
  WritePointCloud(path, in, GetParam());
  PointReadInfo info;
  const Scan out = ReadPointCloud(path, NoTime(), &info);
  ASSERT_EQ(out.size(), 100u);
  EXPECT_TRUE(out.times.empty());
  EXPECT_TRUE(out.intensity.empty());
  EXPECT_EQ(out.points[42].x(), static_cast<double>(static_cast<float>(in.points[42].x())));
  EXPECT_EQ(info.time_field, "");
  EXPECT_EQ(CatchError([&] { ReadPointCloud(path); }).code(), ErrorCode::kInvalidInput);
}

TEST_P(RoundTrip, EmptyScan) {
  const std::string path = TempPath(std::string("rt_empty_") + ToString(GetParam()));
  Scan empty;
  WritePointCloud(path, empty, GetParam());
  PointReadInfo info;
  EXPECT_EQ(ReadPointCloud(path, NoTime(), &info).size(), 0u);
  EXPECT_EQ(info.points_in_file, 0u);
}

TEST_P(RoundTrip, DropsZeroAndNonFinitePoints) {
  Scan in = MakeScan(10, true, true);
  in.points[3].setZero();
  in.points[5].y() = std::numeric_limits<double>::quiet_NaN();
  in.times[7] = std::numeric_limits<double>::infinity();
  const std::string path = TempPath(std::string("rt_drop_") + ToString(GetParam()));
  WritePointCloud(path, in, GetParam());
  PointReadInfo info;
  const Scan out = ReadPointCloud(path, {}, &info);
  EXPECT_EQ(out.size(), 7u);
  EXPECT_EQ(out.intensity.size(), 7u);
  EXPECT_EQ(info.dropped_zero, 1u);
  EXPECT_EQ(info.dropped_nonfinite, 2u);
  EXPECT_EQ(out.times[3], in.times[4]);  // indices shift past the dropped zero point
  EXPECT_EQ(out.intensity[3], in.intensity[4]);
  PointReadOptions keep;
  keep.drop_zero_points = false;
  EXPECT_EQ(ReadPointCloud(path, keep, &info).size(), 8u);
  EXPECT_EQ(info.dropped_zero, 0u);
}

// PointCloudWriter: chunks appended, the same file as one WritePointCloud of the whole cloud.
TEST_P(RoundTrip, ChunkedWriterEqualsOneShotWrite) {
  const Scan in = MakeScan(2500, true, true);
  const std::string chunked = TempPath(std::string("chunked_") + ToString(GetParam()));
  const std::string whole = TempPath(std::string("whole_") + ToString(GetParam()));
  fs::remove(chunked);
  {
    PointCloudWriter w(chunked, GetParam());
    for (std::size_t begin = 0; begin < in.size(); begin += 999) {
      const std::size_t end = std::min(in.size(), begin + 999);
      Scan part;
      part.points.assign(in.points.begin() + begin, in.points.begin() + end);
      part.times.assign(in.times.begin() + begin, in.times.begin() + end);
      part.intensity.assign(in.intensity.begin() + begin, in.intensity.begin() + end);
      w.Append(part);
    }
    EXPECT_FALSE(fs::exists(chunked)) << "the file must appear only when closed";
    w.Close();
    EXPECT_EQ(w.points(), in.size());
  }
  WritePointCloud(whole, in, GetParam());
  EXPECT_EQ(ReadBytes(chunked), ReadBytes(whole));
  // a writer destroyed without Close() leaves nothing behind
  const std::string abandoned = TempPath(std::string("abandoned_") + ToString(GetParam()));
  {
    PointCloudWriter w(abandoned, GetParam());
    w.Append(in);
  }
  EXPECT_FALSE(fs::exists(abandoned));
  for (const auto& entry : fs::directory_iterator(fs::path(abandoned).parent_path()))
    EXPECT_EQ(entry.path().filename().string().find("abandoned_" +
                                                    std::string(ToString(GetParam())) + ".tmp"),
              std::string::npos)
        << entry.path();
}

INSTANTIATE_TEST_SUITE_P(AllFormats,
                         RoundTrip,
                         ::testing::Values(CloudFormat::kPcdAscii,
                                           CloudFormat::kPcdBinary,
                                           CloudFormat::kPcdBinaryCompressed,
                                           CloudFormat::kPlyAscii,
                                           CloudFormat::kPlyBinary),
                         [](const ::testing::TestParamInfo<CloudFormat>& p) {
                           std::string s = ToString(p.param);
                           std::replace(s.begin(), s.end(), '-', '_');
                           return s;
                         });

TEST(CloudFormat, StringsRoundTrip) {
  for (CloudFormat f : {CloudFormat::kPcdAscii,
                        CloudFormat::kPcdBinary,
                        CloudFormat::kPcdBinaryCompressed,
                        CloudFormat::kPlyAscii,
                        CloudFormat::kPlyBinary}) {
    EXPECT_EQ(CloudFormatFromString(ToString(f)), f);
  }
  EXPECT_EQ(CloudFormatFromString("PCD_Binary_Compressed"), CloudFormat::kPcdBinaryCompressed);
  EXPECT_STREQ(ToString(CloudFormat::kPlyBinary), "ply-binary");
  const Error e = CatchError([] { CloudFormatFromString("las"); });
  EXPECT_EQ(e.code(), ErrorCode::kInvalidConfig);
  EXPECT_TRUE(Contains(e.what(), "las"));
}

TEST(WritePointCloud, RejectsMismatchedSizesAndBadPaths) {
  Scan s = MakeScan(5, true, true);
  s.times.pop_back();
  EXPECT_EQ(
      CatchError([&] { WritePointCloud(TempPath("bad.pcd"), s, CloudFormat::kPcdBinary); }).code(),
      ErrorCode::kInvalidInput);
  const Scan ok = MakeScan(5, false, true);
  EXPECT_EQ(CatchError([&] {
              WritePointCloud("/nonexistent_dir_limo/x.pcd", ok, CloudFormat::kPcdBinary);
            }).code(),
            ErrorCode::kIo);
}

TEST(WritePointCloud, CompressedHeaderAndSizesFollowPcl) {
  const Scan in = MakeScan(1000, true, true);
  const std::string path = TempPath("layout.pcd");
  WritePointCloud(path, in, CloudFormat::kPcdBinaryCompressed);
  const std::string b = ReadBytes(path);
  const std::size_t data = HeaderEnd(b, "DATA binary_compressed");
  ASSERT_NE(data, std::string::npos);
  EXPECT_TRUE(Contains(b.substr(0, data), "FIELDS x y z intensity t\nSIZE 4 4 4 4 8\n"));
  EXPECT_TRUE(Contains(b.substr(0, data), "TYPE F F F F F\nCOUNT 1 1 1 1 1\nWIDTH 1000\n"));
  std::uint32_t csize = 0, usize = 0;
  std::memcpy(&csize, b.data() + data, 4);
  std::memcpy(&usize, b.data() + data + 4, 4);
  EXPECT_EQ(usize, 1000u * 24u);
  EXPECT_EQ(b.size(), data + 8 + csize);
}

// ---------------------------------------------------------------------------------------------
// Real scans

TEST(RealScans, Pandar64BinaryCompressed) {
  PointReadInfo info;
  const Scan s = ReadPointCloud(kPandar, {}, &info);
  ASSERT_EQ(s.size(), 113255u);
  ASSERT_EQ(s.times.size(), s.size());
  ASSERT_EQ(s.intensity.size(), s.size());
  EXPECT_EQ(info.format, "pcd binary_compressed");
  EXPECT_EQ(info.time_field, "timestamp");
  EXPECT_EQ(info.time_unit, "s");
  EXPECT_EQ(info.points_in_file, 113255u);
  EXPECT_EQ(info.dropped_zero, 0u);
  EXPECT_EQ(info.dropped_nonfinite, 0u);
  const auto [tmin, tmax] = std::minmax_element(s.times.begin(), s.times.end());
  EXPECT_NEAR(*tmin, 1639647695.650245, 2e-6);
  EXPECT_NEAR(*tmax, 1639647695.750365, 2e-6);
  EXPECT_EQ(s.times.front(), *tmin);
  EXPECT_EQ(s.times.back(), *tmax);
  EXPECT_TRUE(std::is_sorted(s.times.begin(), s.times.end()));
  const auto [imin, imax] = std::minmax_element(s.intensity.begin(), s.intensity.end());
  EXPECT_GE(*imin, 0.0f);
  EXPECT_LE(*imax, 254.0f);
  EXPECT_GT(*imax, 100.0f);
  std::vector<double> z;
  for (const auto& p : s.points) z.push_back(p.z());
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  EXPECT_GT(z[z.size() / 2], -2.1);
  EXPECT_LT(z[z.size() / 2], 1.6);
}

TEST(RealScans, Hdl32BinaryWithoutTime) {
  PointReadInfo info;
  const Scan s = ReadPointCloud(kHdl32, NoTime(), &info);
  EXPECT_EQ(s.size(), 64056u);
  EXPECT_EQ(info.points_in_file, 69088u);
  EXPECT_EQ(info.dropped_zero, 5032u);
  EXPECT_EQ(info.dropped_nonfinite, 0u);
  EXPECT_EQ(info.format, "pcd binary");
  EXPECT_EQ(info.time_field, "");
  EXPECT_TRUE(s.times.empty());
  EXPECT_EQ(s.intensity.size(), s.size());
  double max_range = 0.0;
  for (const auto& p : s.points) max_range = std::max(max_range, p.norm());
  EXPECT_NEAR(max_range, 77.6, 0.1);
  PointReadOptions keep = NoTime();
  keep.drop_zero_points = false;
  EXPECT_EQ(ReadPointCloud(kHdl32, keep).size(), 69088u);
}

TEST(RealScans, Hdl32RequireTimeIsInvalidInput) {
  const Error e = CatchError([] { ReadPointCloud(kHdl32); });
  EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Contains(e.what(), kHdl32)) << e.what();
  EXPECT_TRUE(Contains(e.what(), "x y z intensity")) << e.what();
  EXPECT_TRUE(Contains(e.what(), "--time-field")) << e.what();
  PointReadOptions named;
  named.time_field = "stamp";
  named.require_time = false;
  const Error e2 = CatchError([&] { ReadPointCloud(kHdl32, named); });
  EXPECT_EQ(e2.code(), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Contains(e2.what(), "'stamp'")) << e2.what();
}

TEST(RealScans, ConvertPandarToEveryFormatAndBack) {
  const Scan ref = ReadPointCloud(kPandar);
  for (CloudFormat f : {CloudFormat::kPcdAscii, CloudFormat::kPlyBinary}) {
    const std::string path = TempPath(std::string("pandar_") + ToString(f));
    WritePointCloud(path, ref, f);
    const Scan back = ReadPointCloud(path);
    ASSERT_EQ(back.size(), ref.size());
    EXPECT_EQ(back.times, ref.times);
    EXPECT_EQ(back.points.back(), ref.points.back());
  }
}

// ---------------------------------------------------------------------------------------------
// Hand-written files: time fields, units, types

const char* kAsciiNsPcd =
    "# .PCD v0.7 - Point Cloud Data file format\n"
    "VERSION 0.7\n"
    "FIELDS x y z intensity t\n"
    "SIZE 4 4 4 4 8\n"
    "TYPE F F F F U\n"
    "COUNT 1 1 1 1 1\n"
    "WIDTH 3\n"
    "HEIGHT 1\n"
    "VIEWPOINT 0 0 0 1 0 0 0\n"
    "POINTS 3\n"
    "DATA ascii\n"
    "1.5 2 3 10 1639647695123456789\n"
    "-1 +2.25 3e-1 11 1639647695623456789\n"
    "\n"
    "4 5 6 12 1639647696123456789\n";

TEST(AsciiPcd, IntegerNanosecondsAreDetected) {
  const std::string path = TempPath("ns.pcd");
  WriteBytes(path, kAsciiNsPcd);
  PointReadInfo info;
  const Scan s = ReadPointCloud(path, {}, &info);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(info.format, "pcd ascii");
  EXPECT_EQ(info.time_unit, "ns");
  EXPECT_EQ(info.time_field, "t");
  EXPECT_NEAR(s.times[0], 1639647695.123456789, 3e-7);
  EXPECT_EQ(s.times[1] - s.times[0], 0.5);  // whole seconds and remainder kept apart
  EXPECT_EQ(s.times[2] - s.times[0], 1.0);
  EXPECT_EQ(s.points[1], Eigen::Vector3d(-1.0, 2.25, static_cast<double>(0.3f)));
  EXPECT_EQ(s.intensity[2], 12.0f);
}

TEST(AsciiPcd, TimeUnitOverride) {
  const std::string path = TempPath("ns_override.pcd");
  WriteBytes(path, kAsciiNsPcd);
  PointReadOptions us;
  us.time_unit = TimeUnit::kMicroseconds;
  PointReadInfo info;
  const Scan s = ReadPointCloud(path, us, &info);
  EXPECT_EQ(info.time_unit, "us");
  EXPECT_NEAR(s.times[0], 1639647695123.456789, 1e-3);
  PointReadOptions sec;
  sec.time_unit = TimeUnit::kSeconds;
  EXPECT_EQ(ReadPointCloud(path, sec).times[2], 1639647696123456789.0);
  PointReadOptions ms;
  ms.time_unit = TimeUnit::kMilliseconds;
  EXPECT_NEAR(ReadPointCloud(path, ms).times[0], 1639647695123456.789, 0.5);
}

TEST(AsciiPcd, FloatTimeUnitsAndFieldChoice) {
  const std::string pcd =
      "VERSION .7\n"  // 0.6-style: no VIEWPOINT, no POINTS, no COUNT
      "FIELDS x y z time timestamp\n"
      "SIZE 4 4 4 4 8\n"
      "TYPE F F F F F\n"
      "WIDTH 2\n"
      "HEIGHT 1\n"
      "DATA ascii\n"
      "1 1 1 0.05 1.7e18\n"
      "2 2 2 0.075 1.7000000001e18\n";
  const std::string path = TempPath("float_time.pcd");
  WriteBytes(path, pcd);
  PointReadInfo info;
  Scan s = ReadPointCloud(path, {}, &info);  // `time` comes before `timestamp`
  EXPECT_EQ(info.time_field, "time");
  EXPECT_EQ(info.time_unit, "s");
  EXPECT_EQ(s.times[1], static_cast<double>(0.075f));
  PointReadOptions o;
  o.time_field = "timestamp";
  s = ReadPointCloud(path, o, &info);  // > 1e12: nanoseconds
  EXPECT_EQ(info.time_unit, "ns");
  EXPECT_DOUBLE_EQ(s.times[0], 1.7e9);
  EXPECT_NEAR(s.times[1] - s.times[0], 0.1, 1e-6);
  o.time_unit = TimeUnit::kSeconds;
  EXPECT_EQ(ReadPointCloud(path, o).times[0], 1.7e18);
}

TEST(AsciiPcd, NonFiniteRowsAreDroppedAndCounted) {
  const std::string pcd =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z t\nSIZE 4 4 4 8\nTYPE F F F F\nCOUNT 1 1 1 1\n"
      "WIDTH 5\nHEIGHT 1\nPOINTS 5\nDATA ascii\n"
      "1 2 3 0.1\n"
      "nan 2 3 0.2\n"
      "1 2 3 inf\n"
      "0 0 0 0.4\n"
      "4 5 6 0.5\n";
  const std::string path = TempPath("nan.pcd");
  WriteBytes(path, pcd);
  PointReadInfo info;
  const Scan s = ReadPointCloud(path, {}, &info);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(info.dropped_nonfinite, 2u);
  EXPECT_EQ(info.dropped_zero, 1u);
  EXPECT_EQ(s.times[1], 0.5);
}

TEST(AsciiPcd, BadNumberNamesLineAndField) {
  std::string pcd = kAsciiNsPcd;
  pcd.replace(pcd.find("+2.25"), 5, "2.x5");
  const std::string path = TempPath("badnum.pcd");
  WriteBytes(path, pcd);
  const Error e = CatchError([&] { ReadPointCloud(path); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "line 13")) << e.what();
  EXPECT_TRUE(Contains(e.what(), "'y'")) << e.what();
  EXPECT_TRUE(Contains(e.what(), path)) << e.what();
}

TEST(AsciiPcd, RowShapeAndCountErrors) {
  const std::string path = TempPath("shape.pcd");
  std::string short_row = kAsciiNsPcd;
  short_row.replace(short_row.find(" 11 "), 4, " ");
  WriteBytes(path, short_row);
  Error e = CatchError([&] { ReadPointCloud(path); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "line 13: expected 5 values, found 4")) << e.what();

  WriteBytes(path, std::string(kAsciiNsPcd) + "7 8 9 1 1639647697123456789\n");
  e = CatchError([&] { ReadPointCloud(path); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "more data rows")) << e.what();

  std::string few = kAsciiNsPcd;
  few.resize(few.find("4 5 6"));
  WriteBytes(path, few);
  e = CatchError([&] { ReadPointCloud(path); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "2 of 3 points")) << e.what();

  std::string neg = kAsciiNsPcd;
  neg.replace(neg.find(" 1639647695623456789"), 20, " -5");
  WriteBytes(path, neg);
  e = CatchError([&] { ReadPointCloud(path); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "an integer")) << e.what();
}

TEST(BinaryPcd, AllScalarTypesAndCountGreaterThanOne) {
  // x F8, y I2, z U1, normal F4 x3 (skipped), reflectivity U2, offset_time I8 [ns].
  std::string pcd =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z normal reflectivity offset_time\n"
      "SIZE 8 2 1 4 2 8\nTYPE F I U F U I\nCOUNT 1 1 1 3 1 1\nWIDTH 2\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n";
  for (int i = 0; i < 2; ++i) {
    pcd += Raw(0.1 + i) + Raw<std::int16_t>(static_cast<std::int16_t>(-300 + i)) +
           Raw<std::uint8_t>(static_cast<std::uint8_t>(200 + i));
    pcd += Raw(9.0f) + Raw(9.0f) + Raw(9.0f);
    pcd += Raw<std::uint16_t>(static_cast<std::uint16_t>(60000 + i));
    pcd += Raw<std::int64_t>(i == 0 ? -2500000000LL : 1500000001LL);
  }
  const std::string path = TempPath("types.pcd");
  WriteBytes(path, pcd);
  PointReadInfo info;
  const Scan s = ReadPointCloud(path, {}, &info);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.points[0], Eigen::Vector3d(0.1, -300.0, 200.0));
  EXPECT_EQ(s.points[1], Eigen::Vector3d(1.1, -299.0, 201.0));
  EXPECT_EQ(s.intensity[1], 60001.0f);
  EXPECT_EQ(info.time_field, "offset_time");
  EXPECT_EQ(info.time_unit, "ns");
  EXPECT_EQ(s.times[0], -2.5);
  EXPECT_EQ(s.times[1], 1.500000001);
}

TEST(CompressedPcd, StructureOfArraysWithCountGreaterThanOne) {
  // Fields x y z F4, pad U1 COUNT 3, ring U2, t U8 [ns]; 3 points, column-wise.
  const std::size_t n = 3;
  std::string soa;
  for (int k = 0; k < 3; ++k) {
    for (std::size_t i = 0; i < n; ++i) soa += Raw(static_cast<float>(k * 10 + i));
  }
  for (std::size_t i = 0; i < n; ++i) soa += std::string(3, static_cast<char>(0x7f));
  for (std::size_t i = 0; i < n; ++i) soa += Raw<std::uint16_t>(static_cast<std::uint16_t>(i));
  for (std::size_t i = 0; i < n; ++i) soa += Raw<std::uint64_t>(1700000000000000000ULL + i);
  const std::string lzf = LzfLiterals(soa);
  std::string pcd =
      "VERSION 0.7\nFIELDS x y z _ ring t\nSIZE 4 4 4 1 2 8\nTYPE F F F U U U\n"
      "COUNT 1 1 1 3 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA binary_compressed\n";
  pcd += Raw<std::uint32_t>(static_cast<std::uint32_t>(lzf.size()));
  pcd += Raw<std::uint32_t>(static_cast<std::uint32_t>(soa.size())) + lzf;
  const std::string path = TempPath("soa.pcd");
  WriteBytes(path, pcd);
  PointReadInfo info;
  const Scan s = ReadPointCloud(path, {}, &info);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.points[2], Eigen::Vector3d(2.0, 12.0, 22.0));
  EXPECT_TRUE(s.intensity.empty());
  EXPECT_EQ(info.time_unit, "ns");
  EXPECT_EQ(s.times[0], 1.7e9);
  EXPECT_NEAR(s.times[2] - s.times[0], 2e-9, 1e-6);
}

TEST(Ply, AsciiWithIntegerNanosecondsAndFaces) {
  const std::string ply =
      "ply\r\n"
      "format ascii 1.0\r\n"
      "comment offset_time in ns\r\n"
      "element vertex 3\r\n"
      "property float x\r\n"
      "property float32 y\r\n"
      "property double z\r\n"
      "property uchar reflectivity\r\n"
      "property uint offset_time\r\n"
      "element face 1\r\n"
      "property list uchar int vertex_indices\r\n"
      "end_header\r\n"
      "1 2 3 7 100000\r\n"
      "4 5 6 8 250000000\r\n"
      "7 8 9 9 4000000000\r\n"
      "3 0 1 2\r\n";
  const std::string path = TempPath("ns.ply");
  WriteBytes(path, ply);
  PointReadInfo info;
  const Scan s = ReadPointCloud(path, {}, &info);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(info.format, "ply ascii");
  EXPECT_EQ(info.time_field, "offset_time");
  EXPECT_EQ(info.time_unit, "ns");
  EXPECT_EQ(s.times[0], 1e-4);
  EXPECT_EQ(s.times[1], 0.25);
  EXPECT_EQ(s.times[2], 4.0);
  EXPECT_EQ(s.intensity[2], 9.0f);
  EXPECT_EQ(s.points[1], Eigen::Vector3d(4, 5, 6));
  PointReadOptions ms;
  ms.time_unit = TimeUnit::kMilliseconds;
  EXPECT_EQ(ReadPointCloud(path, ms).times[1], 250000.0);
}

TEST(Ply, BinaryLittleEndianMixedTypes) {
  std::string ply =
      "ply\nformat binary_little_endian 1.0\nelement camera 1\nproperty float fov\n"
      "element vertex 2\nproperty double x\nproperty short y\nproperty int8 z\n"
      "property ushort intensity\nproperty float64 t\nelement face 0\n"
      "property list uchar int vertex_indices\nend_header\n";
  ply += Raw(60.0f);
  for (int i = 0; i < 2; ++i) {
    ply += Raw(1.25 * i) + Raw<std::int16_t>(static_cast<std::int16_t>(-7 * i));
    ply += Raw<std::int8_t>(static_cast<std::int8_t>(-100 + i)) +
           Raw<std::uint16_t>(static_cast<std::uint16_t>(500 + i)) + Raw(1639647695.0 + i);
  }
  const std::string path = TempPath("mixed.ply");
  WriteBytes(path, ply);
  PointReadInfo info;
  const Scan s = ReadPointCloud(path, {}, &info);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(info.format, "ply binary_little_endian");
  EXPECT_EQ(info.time_unit, "s");
  EXPECT_EQ(s.points[1], Eigen::Vector3d(1.25, -7.0, -99.0));
  EXPECT_EQ(s.intensity[0], 500.0f);
  EXPECT_EQ(s.times[1], 1639647696.0);
}

TEST(Ply, BigEndianIsUnsupported) {
  const std::string path = TempPath("be.ply");
  WriteBytes(path,
             "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\n"
             "property float y\nproperty float z\nend_header\n" +
                 std::string(12, '\0'));
  const Error e = CatchError([&] { ReadPointCloud(path, NoTime()); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "unsupported")) << e.what();
  EXPECT_TRUE(Contains(e.what(), "binary_big_endian")) << e.what();
}

TEST(Ply, HeaderErrors) {
  const std::string path = TempPath("bad.ply");
  const std::string props = "property float x\nproperty float y\nproperty float z\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"ply\nformat ascii 1.0\nelement vertex 1\n" + props, "end_header"},
      {"ply\nformat ascii 1.0\nelement face 1\nend_header\n1\n", "vertex"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\nend_header\n", "half"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar int x\nend_header\n", "list"},
      {"ply\nformat ascii 1.0\nelement vertex -1\n" + props + "end_header\n", "line 3"},
      {"ply\nformat ascii 1.0\nbogus\n" + props + "end_header\n", "bogus"},
      {"ply\nelement vertex 1\n" + props + "end_header\n1 2 3\n", "format"},
  };
  for (const auto& [text, needle] : cases) {
    WriteBytes(path, text);
    const Error e = CatchError([&] { ReadPointCloud(path, NoTime()); });
    EXPECT_EQ(e.code(), ErrorCode::kParse) << text;
    EXPECT_TRUE(Contains(e.what(), needle)) << e.what();
  }
}

TEST(Detection, ByContentNotExtension) {
  const std::string path = TempPath("really_a_pcd.ply");
  WriteBytes(path, kAsciiNsPcd);
  PointReadInfo info;
  EXPECT_EQ(ReadPointCloud(path, {}, &info).size(), 3u);
  EXPECT_EQ(info.format, "pcd ascii");
}

// ---------------------------------------------------------------------------------------------
// Corrupt and truncated files

TEST(Robustness, GarbageAndMissingFiles) {
  const std::string path = TempPath("garbage.pcd");
  const std::vector<std::string> garbage = {
      "",
      "hello world\n",
      std::string(1, '\0') + "\x01\x02\xff\xfe binary junk",
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n",
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nWIDTH 1\nDATA ascii\n1 2 3\n",
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n",
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 0 1\nWIDTH 1\nDATA ascii\n",
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\nPOINTS 3\n"
      "DATA ascii\n",
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA text\n1 2 3\n",
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH -1\nDATA ascii\n1 2 3\n",
      "VERSION 0.7\nFIELDS x y z\nCOLOR 1\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n",
      "VERSION 0.9\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n",
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\n",
      "VERSION 0.7\nFIELDS x y z\nSIZE 2 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n",
      "ply\nformat ascii 1.0\n",
      "plyx\n",
  };
  for (const std::string& g : garbage) {
    WriteBytes(path, g);
    const Error e = CatchError([&] { ReadPointCloud(path, NoTime()); });
    EXPECT_EQ(e.code(), ErrorCode::kParse) << g;
    EXPECT_TRUE(Contains(e.what(), path)) << e.what();
  }
  WriteBytes(path, "VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\nDATA ascii\n1 2\n");
  const Error missing_z = CatchError([&] { ReadPointCloud(path, NoTime()); });
  EXPECT_EQ(missing_z.code(), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Contains(missing_z.what(), "'z'")) << missing_z.what();
  EXPECT_EQ(CatchError([] { ReadPointCloud(TempPath("does_not_exist.pcd")); }).code(),
            ErrorCode::kIo);
  EXPECT_EQ(CatchError([] { ReadPointCloud(::testing::TempDir()); }).code(), ErrorCode::kIo);
}

/// Every prefix cut of `full` at the given offsets must fail with kParse.
void ExpectTruncationsFail(const std::string& full,
                           const std::vector<std::size_t>& cuts,
                           const std::string& name) {
  const std::string path = TempPath(name);
  for (std::size_t cut : cuts) {
    if (cut >= full.size()) continue;
    WriteBytes(path, full.substr(0, cut));
    const Error e = CatchError([&] { ReadPointCloud(path, NoTime()); });
    EXPECT_EQ(e.code(), ErrorCode::kParse) << name << " cut at " << cut << ": " << e.what();
  }
}

std::vector<std::size_t> CutsAround(std::size_t header_end, std::size_t size) {
  std::vector<std::size_t> cuts = {0, 1, 3, 7, 20, header_end / 2, header_end - 1, header_end};
  for (std::size_t extra : {1, 4, 7, 8, 9, 100, 1001}) cuts.push_back(header_end + extra);
  for (int k = 1; k < 16; ++k) cuts.push_back(header_end + (size - header_end) * k / 16);
  cuts.push_back(size - 1);
  return cuts;
}

TEST(Robustness, TruncatedRealBinaryAndCompressedFiles) {
  for (const std::string& file : {kHdl32, kPandar}) {
    const std::string full = ReadBytes(file);
    ASSERT_GT(full.size(), 1000u) << file;
    const std::size_t data = HeaderEnd(full, "DATA binary");
    ExpectTruncationsFail(full, CutsAround(data, full.size()), "cut_real.pcd");
  }
}

TEST(Robustness, TruncatedWrittenFiles) {
  const Scan scan = MakeScan(3000, true, true);
  for (CloudFormat f :
       {CloudFormat::kPcdBinary, CloudFormat::kPcdBinaryCompressed, CloudFormat::kPlyBinary}) {
    const std::string path = TempPath("cut_src");
    WritePointCloud(path, scan, f);
    const std::string full = ReadBytes(path);
    const bool ply = f == CloudFormat::kPlyBinary;
    const std::size_t data = HeaderEnd(full, ply ? "end_header" : "DATA binary");
    ExpectTruncationsFail(full, CutsAround(data, full.size()), "cut_written");
  }
  // Ascii files can only be detected as short when whole rows are missing.
  const std::string path = TempPath("cut_src_ascii");
  WritePointCloud(path, scan, CloudFormat::kPcdAscii);
  const std::string full = ReadBytes(path);
  const std::size_t data = HeaderEnd(full, "DATA ascii");
  std::vector<std::size_t> cuts = {data / 2, data - 1, data};
  for (std::size_t p = full.find('\n', data + 5000); p != std::string::npos && cuts.size() < 12;
       p = full.find('\n', p + 20000)) {
    cuts.push_back(p + 1);
  }
  ExpectTruncationsFail(full, cuts, "cut_ascii.pcd");
}

TEST(Robustness, CorruptCompressedSizes) {
  const std::string full = ReadBytes(kPandar);
  const std::size_t data = HeaderEnd(full, "DATA binary_compressed");
  const std::string path = TempPath("corrupt.pcd");
  auto with_u32 = [&](std::size_t at, std::uint32_t v) {
    std::string b = full;
    std::memcpy(b.data() + at, &v, 4);
    return b;
  };
  WriteBytes(path, with_u32(data, 0xfffffff0u));
  Error e = CatchError([&] { ReadPointCloud(path); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "exceeds")) << e.what();
  WriteBytes(path, with_u32(data + 4, 12345));
  e = CatchError([&] { ReadPointCloud(path); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "uncompressed size 12345")) << e.what();
  // A back-reference before the start of the output: liblzf reports EINVAL.
  std::string bad_ref = full;
  bad_ref[data + 8] = static_cast<char>(0x3f);
  bad_ref[data + 9] = static_cast<char>(0xff);
  WriteBytes(path, bad_ref);
  e = CatchError([&] { ReadPointCloud(path); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "LZF decompression")) << e.what();
  // A compressed size one byte short of the stream.
  const std::uint32_t csize = [&] {
    std::uint32_t v = 0;
    std::memcpy(&v, full.data() + data, 4);
    return v;
  }();
  WriteBytes(path, with_u32(data, csize - 1));
  EXPECT_EQ(CatchError([&] { ReadPointCloud(path); }).code(), ErrorCode::kParse);
}

TEST(Robustness, RandomByteFlipsNeverCrash) {
  const std::string full = ReadBytes(kPandar);
  const std::string path = TempPath("flip.pcd");
  std::uint64_t state = 12345;
  int parse_errors = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::string b = full;
    for (int k = 0; k < 8; ++k) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      b[(state >> 33) % b.size()] = static_cast<char>(state >> 20);
    }
    WriteBytes(path, b);
    try {
      const Scan s = ReadPointCloud(path, NoTime());
      EXPECT_LE(s.size(), 113255u);
    } catch (const Error& e) {
      EXPECT_TRUE(e.code() == ErrorCode::kParse || e.code() == ErrorCode::kInvalidInput)
          << e.what();
      ++parse_errors;
    }
  }
  EXPECT_GT(parse_errors, 0);
}

TEST(Robustness, AbsurdPointCountsDoNotAllocate) {
  const std::string path = TempPath("absurd.pcd");
  const std::string head =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 4000000000\nHEIGHT 1000\n";
  for (const char* data : {"ascii", "binary", "binary_compressed"}) {
    WriteBytes(path, head + "DATA " + data + "\n" + std::string(64, '\x01'));
    const Error e = CatchError([&] { ReadPointCloud(path, NoTime()); });
    EXPECT_EQ(e.code(), ErrorCode::kParse) << data;
  }
  // Sizes consistent with POINTS but a tiny LZF stream: 800 MB cannot come from 16 bytes.
  std::string pcd = "VERSION 0.7\nFIELDS x y z t\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 50000000\n";
  pcd += "DATA binary_compressed\n" + Raw<std::uint32_t>(16) + Raw<std::uint32_t>(800000000u);
  pcd += std::string(16, '\0');
  WriteBytes(path, pcd);
  const Error e = CatchError([&] { ReadPointCloud(path); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "implausible")) << e.what();
  // A PLY vertex count far beyond the file.
  WriteBytes(path,
             "ply\nformat binary_little_endian 1.0\nelement vertex 999999999999\n"
             "property float x\nproperty float y\nproperty float z\nend_header\n");
  EXPECT_EQ(CatchError([&] { ReadPointCloud(path, NoTime()); }).code(), ErrorCode::kParse);
}

// ---------------------------------------------------------------------------------------------
// Performance

TEST(Performance, HalfMillionPointsLoadQuickly) {
  const Scan scan = MakeScan(500000, true, true);
  for (CloudFormat f : {CloudFormat::kPcdBinary, CloudFormat::kPcdBinaryCompressed}) {
    const std::string path = TempPath(std::string("perf_") + ToString(f));
    WritePointCloud(path, scan, f);
    double best_ms = 1e9;
    for (int rep = 0; rep < 5; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      const Scan s = ReadPointCloud(path);
      const auto t1 = std::chrono::steady_clock::now();
      ASSERT_EQ(s.size(), 500000u);
      best_ms = std::min(best_ms, std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::printf("[ perf     ] ReadPointCloud %s, 500k points: %.1f ms\n", ToString(f), best_ms);
    // A regression guard only: typically ~5 ms (binary) and ~15 ms (compressed) once the
    // allocator's pages are warm, but first-touch page faults of the ~30 MB involved dominate on
    // some virtual machines.
    EXPECT_LT(best_ms, 1000.0) << ToString(f);
  }
}

// ---------------------------------------------------------------------------------------------
// Encoder CSV

TEST(EncoderCsv, ReadsHeaderCaseCommentsCrlfAndExtraColumns) {
  const std::string path = TempPath("enc.csv");
  WriteBytes(path,
             "# recorded by the rig\r\n"
             "\r\n"
             " Angle , extra,TIME \r\n"
             "1.5, x, 0.0\r\n"
             "# pause\r\n"
             "-2.25e1,y,0.001\r\n"
             "3,z,1639647695.123456\r\n");
  const EncoderSamples s = ReadEncoderCsv(path);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.times[0], 0.0);
  EXPECT_EQ(s.angles[0], 1.5);
  EXPECT_EQ(s.angles[1], -22.5);
  EXPECT_EQ(s.times[2], 1639647695.123456);
}

TEST(EncoderCsv, RoundTripIsExact) {
  EncoderSamples in;
  for (int i = 0; i < 1000; ++i) {
    in.times.push_back(1639647695.650245 + 0.001 * i + 1e-9 * (i % 7));
    in.angles.push_back(std::sin(0.1 * i) * 180.0 / 3.14159);
  }
  const std::string path = TempPath("enc_rt.csv");
  WriteEncoderCsv(path, in);
  const EncoderSamples out = ReadEncoderCsv(path);
  EXPECT_EQ(out.times, in.times);
  EXPECT_EQ(out.angles, in.angles);
  EXPECT_EQ(ReadBytes(path).substr(0, 11), "time,angle\n");
}

TEST(EncoderCsv, Errors) {
  const std::string path = TempPath("enc_bad.csv");
  struct Case {
    std::string text;
    ErrorCode code;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {"time,angle\n0,1\n1,2\n1,3\n", ErrorCode::kInvalidInput, "line 4"},
      {"time,angle\n0,1\n2,2\n1,3\n", ErrorCode::kInvalidInput, "strictly increasing"},
      {"t,angle\n0,1\n1,2\n", ErrorCode::kParse, "'time' and 'angle'"},
      {"0,1\n1,2\n2,3\n", ErrorCode::kParse, "line 1"},
      {"time,time,angle\n0,0,1\n", ErrorCode::kParse, "twice"},
      {"time,angle\n0,1\n1,abc\n", ErrorCode::kParse, "line 3: column 'angle'"},
      {"time,angle\n0,1\n1\n", ErrorCode::kParse, "line 3"},
      {"time,angle\n0,1\n", ErrorCode::kInvalidInput, "at least 2"},
      {"time,angle\n", ErrorCode::kInvalidInput, "at least 2"},
      {"# only a comment\n", ErrorCode::kParse, "header"},
      {"time,angle\n0,1\nnan,2\n", ErrorCode::kInvalidInput, "line 3"},
      {"time,angle\n0,1\n1,inf\n", ErrorCode::kInvalidInput, "not finite"},
  };
  for (const Case& c : cases) {
    WriteBytes(path, c.text);
    const Error e = CatchError([&] { ReadEncoderCsv(path); });
    EXPECT_EQ(e.code(), c.code) << c.text << " -> " << e.what();
    EXPECT_TRUE(Contains(e.what(), c.needle)) << c.text << " -> " << e.what();
    EXPECT_TRUE(Contains(e.what(), path)) << e.what();
  }
  EXPECT_EQ(CatchError([] { ReadEncoderCsv(TempPath("no_such.csv")); }).code(), ErrorCode::kIo);
  EncoderSamples mismatched;
  mismatched.times = {0.0, 1.0};
  mismatched.angles = {0.0};
  EXPECT_EQ(CatchError([&] { WriteEncoderCsv(path, mismatched); }).code(),
            ErrorCode::kInvalidInput);
}

}  // namespace
}  // namespace limo
