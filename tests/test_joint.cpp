// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Joint calibration of several recordings of one rig (Calibrate over a list): one recording is
// the single-scan calibration bit for bit; information adds up (a floor-only recording and a
// corridor, two weak quarter turns); each recording's contribution is reported; errors name the
// recording; the result YAML carries the contributions; the CLI takes repeated inputs.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "limo/core/config.hpp"
#include "limo/core/error.hpp"
#include "limo/io/result_yaml.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/sim/simulate.hpp"
#ifdef LIMO_CLI
#include "cli_run.hpp"
#include "limo/io/encoder_csv.hpp"
#include "limo/io/point_cloud.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/preprocess.hpp"
#endif

namespace limo {
namespace {

constexpr double kDeg = M_PI / 180.0;

SimulationConfig SimConfig(SceneKind scene, std::size_t points, std::uint64_t seed = 4) {
  SimulationConfig sc;
  sc.scene = scene;
  sc.seed = seed;  // the same seed gives the same truth and initial rig in every scene
  sc.num_points = points;
  return sc;
}

Recording RecordingOf(Simulation s, const std::string& name) {
  return {std::move(s.scan), std::move(s.encoder), name};
}

// The points of `s` with times in [t0, t1) (the encoder stream whole).
Recording Window(const Simulation& s, double t0, double t1, const std::string& name) {
  Recording r;
  r.encoder = s.encoder;
  r.name = name;
  for (std::size_t i = 0; i < s.scan.size(); ++i) {
    if (s.scan.times[i] < t0 || s.scan.times[i] >= t1) continue;
    r.scan.points.push_back(s.scan.points[i]);
    r.scan.times.push_back(s.scan.times[i]);
    if (!s.scan.intensity.empty()) r.scan.intensity.push_back(s.scan.intensity[i]);
  }
  return r;
}

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// |error| of roll, pitch [deg] and x, y [m] against the truth.
std::vector<double> Errors(const CalibrationResult& r, const Rig& truth) {
  const Extrinsic& e = r.rig.extrinsic;
  const Extrinsic& t = truth.extrinsic;
  return {std::abs(e.roll_rad - t.roll_rad) / kDeg,
          std::abs(e.pitch_rad - t.pitch_rad) / kDeg,
          std::abs(e.translation.x() - t.translation.x()),
          std::abs(e.translation.y() - t.translation.y())};
}

TEST(Joint, OneRecordingIsTheSingleScanCalibrationBitForBit) {
  const Simulation s = Simulate(SimConfig(SceneKind::kRoom, 150000));
  const CalibrationConfig config;
  const CalibrationResult single = Calibrate(s.scan, s.encoder, s.initial, config);
  const Recording rec{s.scan, s.encoder, "room"};
  const CalibrationResult joint = Calibrate({&rec}, s.initial, config);
  const Extrinsic &a = single.rig.extrinsic, &b = joint.rig.extrinsic;
  EXPECT_TRUE(SameBits(a.roll_rad, b.roll_rad));
  EXPECT_TRUE(SameBits(a.pitch_rad, b.pitch_rad));
  EXPECT_TRUE(SameBits(a.translation.x(), b.translation.x()));
  EXPECT_TRUE(SameBits(a.translation.y(), b.translation.y()));
  ASSERT_EQ(single.uncertainty.stddev.size(), joint.uncertainty.stddev.size());
  for (std::size_t i = 0; i < single.uncertainty.stddev.size(); ++i)
    EXPECT_TRUE(SameBits(single.uncertainty.stddev[i], joint.uncertainty.stddev[i]));
  EXPECT_EQ(single.passes.size(), joint.passes.size());
  EXPECT_EQ(single.time_offset_note, joint.time_offset_note);
  // One recording holds all the information.
  ASSERT_EQ(joint.recordings.size(), 1u);
  EXPECT_EQ(joint.recordings[0].name, "room");
  EXPECT_EQ(single.recordings[0].name, "recording 1");
  for (const double share : joint.recordings[0].information_share) EXPECT_NEAR(share, 1.0, 1e-12);
  EXPECT_EQ(joint.recordings[0].used_points, joint.used_points);
  EXPECT_EQ(joint.recordings[0].residuals, joint.residuals);
}

TEST(Joint, AFloorAndACorridorAddUpAndSayWhoConstrainsWhat) {
  const Simulation floor = Simulate(SimConfig(SceneKind::kFloor, 200000));
  const Simulation corridor = Simulate(SimConfig(SceneKind::kCorridor, 200000));
  ASSERT_EQ(floor.truth.extrinsic.translation, corridor.truth.extrinsic.translation);
  const CalibrationConfig config;
  // The floor alone cannot see x and y.
  const CalibrationResult alone = Calibrate(floor.scan, floor.encoder, floor.initial, config);
  EXPECT_EQ(alone.verdict, Verdict::kDegenerate);
  const std::vector<Recording> recs = {RecordingOf(floor, "floor"),
                                       RecordingOf(corridor, "corridor")};
  const CalibrationResult r = Calibrate(recs, floor.initial, config);
  // Together every parameter is constrained (the corridor's 200k points leave x weak: a 1-sigma
  // of about 0.8 mm against the 0.5 mm bar).
  EXPECT_NE(r.verdict, Verdict::kDegenerate) << (r.hints.empty() ? "" : r.hints.front());
  for (const ParameterVerdict v : r.uncertainty.verdict)
    EXPECT_NE(v, ParameterVerdict::kUnconstrained);
  const std::vector<double> err = Errors(r, floor.truth);
  EXPECT_LT(err[0], 0.01);
  EXPECT_LT(err[1], 0.01);
  EXPECT_LT(err[2], 0.5e-3);
  EXPECT_LT(err[3], 0.5e-3);
  ASSERT_EQ(r.recordings.size(), 2u);
  const RecordingReport &f = r.recordings[0], &c = r.recordings[1];
  EXPECT_EQ(f.name, "floor");
  EXPECT_EQ(c.name, "corridor");
  EXPECT_EQ(f.used_points + c.used_points, r.used_points);
  EXPECT_EQ(f.input_points + c.input_points, r.input_points);
  EXPECT_EQ(f.residuals + c.residuals, r.residuals);
  ASSERT_EQ(f.information_share.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_NEAR(f.information_share[i] + c.information_share[i], 1.0, 1e-9) << i;
  // x and y come from the corridor's walls; the floor sees roll and pitch only, and its
  // translation is held (its spurious x/y information cannot pull the corridor's answer).
  EXPECT_TRUE(f.translation_held);
  EXPECT_FALSE(c.translation_held);
  EXPECT_EQ(f.information_share[2], 0.0);
  EXPECT_EQ(f.information_share[3], 0.0);
  EXPECT_TRUE(std::isinf(f.stddev_alone[2]));
  EXPECT_GT(f.information_share[0], 0.2);
  EXPECT_EQ(f.verdict_alone[2], ParameterVerdict::kUnconstrained);
  EXPECT_EQ(f.verdict_alone[0], ParameterVerdict::kOk);
  EXPECT_NE(c.verdict_alone[2], ParameterVerdict::kUnconstrained);
  // Together about as good as the better one alone, or better (the cluster-robust 1-sigma of a
  // joint solve is not bound to be below each part's: within 25 %).
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_LE(r.uncertainty.stddev[i], std::min(f.stddev_alone[i], c.stddev_alone[i]) * 1.25) << i;
}

TEST(Joint, TwoWeakQuarterTurnsGiveOk) {
  // One slow recording (12 rpm, half a turn) cut in two halves of about 90 degrees of motor
  // travel each: each alone is weak in a translation, together they are ok.
  SimulationConfig sc = SimConfig(SceneKind::kRoom, 500000);
  sc.motor_speed_rad_s = 12.0 * 2.0 * M_PI / 60.0;
  const Simulation s = Simulate(sc);
  const double t0 = s.scan.times.front(), t1 = s.scan.times.back();
  const double mid = 0.5 * (t0 + t1);
  const std::vector<Recording> halves = {Window(s, t0, mid, "first half"),
                                         Window(s, mid, t1 + 1.0, "second half")};
  CalibrationConfig config;
  // Bars a little above the defaults (0.5 mm, 0.01 deg), which the joint's calibrated 1-sigma
  // (0.51 mm, 0.0101 deg) just misses: each half alone misses these, the two together do not.
  config.observability.weak_translation_m = 0.0006;
  config.observability.weak_rotation_deg = 0.0125;
  for (const Recording& h : halves) {
    const CalibrationResult r = Calibrate(h.scan, h.encoder, s.initial, config);
    EXPECT_NE(r.verdict, Verdict::kOk) << h.name;
  }
  const CalibrationResult joint = Calibrate(halves, s.initial, config);
  EXPECT_EQ(joint.verdict, Verdict::kOk) << (joint.hints.empty() ? "" : joint.hints.front());
  const std::vector<double> err = Errors(joint, s.truth);
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_LE(err[i], 4.0 * joint.uncertainty.stddev[i] + (i < 2 ? 2e-3 : 2e-4)) << i;
  // Neither half alone would have been ok in every parameter.
  for (const RecordingReport& rep : joint.recordings) {
    bool all_ok = true;
    for (const ParameterVerdict v : rep.verdict_alone)
      all_ok = all_ok && v == ParameterVerdict::kOk;
    EXPECT_FALSE(all_ok) << rep.name;
  }
}

TEST(Joint, OneTimeOffsetForAllRecordings) {
  // A constant-speed recording cannot see the offset; one with speed ripple can: estimated once,
  // for the rig, from the joint data.
  SimulationConfig a = SimConfig(SceneKind::kRoom, 150000);
  a.encoder_time_offset_s = 0.012;
  SimulationConfig b = a;
  b.speed_ripple = 0.3;
  const Simulation sa = Simulate(a), sb = Simulate(b);
  const std::vector<Recording> recs = {RecordingOf(sa, "steady"), RecordingOf(sb, "ripple")};
  const CalibrationResult r = Calibrate(recs, sa.initial, CalibrationConfig{});
  EXPECT_TRUE(r.time_offset_estimated) << r.time_offset_note;
  EXPECT_NE(r.time_offset_note.find("recording 2 (ripple)"), std::string::npos)
      << r.time_offset_note;
  EXPECT_NEAR(r.rig.motor.time_offset_s, 0.012, 1e-3);
  ASSERT_EQ(r.uncertainty.parameters.size(), 5u);
  // The steady recording contributes nothing of its own to the offset (a yaw gauge for it).
  EXPECT_LT(r.recordings[0].information_share[4], r.recordings[1].information_share[4]);
}

TEST(Joint, IsDeterministic) {
  const std::vector<Recording> recs = {
      RecordingOf(Simulate(SimConfig(SceneKind::kPipes, 100000)), "pipes"),
      RecordingOf(Simulate(SimConfig(SceneKind::kRoom, 100000)), "room")};
  const Rig initial = Simulate(SimConfig(SceneKind::kRoom, 2000)).initial;
  CalibrationConfig config;
  config.solver.threads = 2;
  const CalibrationResult a = Calibrate(recs, initial, config);
  const CalibrationResult b = Calibrate(recs, initial, config);
  EXPECT_TRUE(SameBits(a.rig.extrinsic.roll_rad, b.rig.extrinsic.roll_rad));
  EXPECT_TRUE(SameBits(a.rig.extrinsic.translation.y(), b.rig.extrinsic.translation.y()));
  // The recordings draw their own random choices: swapping them is another (equally valid) run,
  // not a crash, and agrees within noise.
  const std::vector<Recording> swapped = {recs[1], recs[0]};
  const CalibrationResult c = Calibrate(swapped, initial, config);
  EXPECT_NEAR(c.rig.extrinsic.roll_rad / kDeg, a.rig.extrinsic.roll_rad / kDeg, 0.01);
  EXPECT_NEAR(c.rig.extrinsic.translation.x(), a.rig.extrinsic.translation.x(), 0.5e-3);
  EXPECT_EQ(c.recordings[0].name, "room");
}

TEST(Joint, ErrorsNameTheRecording) {
  const Simulation s = Simulate(SimConfig(SceneKind::kRoom, 150000));
  Recording good{s.scan, s.encoder, "good"};
  Recording bad{s.scan, s.encoder, "late.pcd"};
  for (double& t : bad.encoder.times) t += 1000.0;  // no encoder sample near any point
  try {
    Calibrate({&good, &bad}, s.initial, CalibrationConfig{});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
    EXPECT_EQ(std::string(e.what()).rfind("recording 2 (late.pcd): ", 0), 0u) << e.what();
  }
  try {
    Calibrate(std::vector<Recording>{}, s.initial, CalibrationConfig{});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
  }
  try {
    Calibrate(std::vector<const Recording*>{&good, nullptr}, s.initial, CalibrationConfig{});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
  }
}

TEST(Joint, TheResultYamlCarriesEachRecordingsContribution) {
  const std::vector<Recording> recs = {
      RecordingOf(Simulate(SimConfig(SceneKind::kFloor, 150000)), "floor: \"yard\""),
      RecordingOf(Simulate(SimConfig(SceneKind::kRoom, 150000)), "room")};
  const CalibrationConfig config;
  const CalibrationResult r =
      Calibrate(recs, Simulate(SimConfig(SceneKind::kRoom, 2000)).initial, config);
  const std::string text = ResultText(r, config);
  EXPECT_NE(text.find("recordings:"), std::string::npos);
  const std::string path =
      (std::filesystem::temp_directory_path() /
       ("limo_test_joint_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
        ".yaml"))
          .string();
  WriteResult(path, r, config);
  const CalibrationResult back = ReadResult(path);
  std::filesystem::remove(path);
  ASSERT_EQ(back.recordings.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const RecordingReport &a = r.recordings[k], &b = back.recordings[k];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.used_points, b.used_points);
    EXPECT_EQ(a.residuals, b.residuals);
    EXPECT_EQ(a.parameters, b.parameters);
    ASSERT_EQ(a.information_share.size(), b.information_share.size());
    for (std::size_t i = 0; i < a.information_share.size(); ++i) {
      EXPECT_EQ(a.information_share[i], b.information_share[i]);
      EXPECT_EQ(a.stddev_alone[i], b.stddev_alone[i]);  // .inf too
      EXPECT_EQ(a.verdict_alone[i], b.verdict_alone[i]);
    }
  }
  // A single-scan result has no recordings section (it would repeat the result).
  const Simulation one = Simulate(SimConfig(SceneKind::kRoom, 150000));
  const CalibrationResult single = Calibrate(one.scan, one.encoder, one.initial, config);
  EXPECT_EQ(ResultText(single, config).find("recordings:"), std::string::npos);
}

#ifdef LIMO_CLI
namespace fs = std::filesystem;

class JointCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("limo_test_joint_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  test::CliResult Limo(const std::string& args) {
    return test::RunShell(std::string(LIMO_CLI) + " " + args, dir_.string());
  }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(JointCli, RepeatedInputsCalibrateJointlyAsTheLibraryDoes) {
  for (const char* scene : {"floor", "corridor"}) {
    const test::CliResult s =
        Limo(std::string("--reproducible simulate --quiet --points 120000 --seed 5 --scene ") +
             scene + " --out " + Path(scene));
    ASSERT_EQ(s.code, 0) << s.err;
  }
  const std::string args = "--points " + Path("floor/scan.pcd") + " --encoder " +
                           Path("floor/encoder.csv") + " --points " + Path("corridor/scan.pcd") +
                           " --encoder " + Path("corridor/encoder.csv") + " --rig " +
                           Path("floor/initial.yaml");
  const test::CliResult r =
      Limo("--reproducible calibrate " + args + " -o " + Path("r.yaml") + " --report " +
           Path("r.html") + " --deskewed " + Path("d.pcd") + " --threads 2");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("what each recording contributes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("floor/scan.pcd"), std::string::npos);
  EXPECT_TRUE(fs::exists(Path("d-1.pcd")));
  EXPECT_TRUE(fs::exists(Path("d-2.pcd")));
  const std::string html = test::Slurp(Path("r.html"));
  EXPECT_NE(html.find("<section id=\"recordings\">"), std::string::npos);
  EXPECT_NE(html.find("recording-2-top-after"), std::string::npos);
  // The library on the same files gives the same numbers.
  CalibrationConfig config;
  config.solver.threads = 2;
  std::vector<Recording> recs;
  for (const char* scene : {"floor", "corridor"}) {
    PointReadOptions ro;
    recs.push_back(
        {SelectWindow(ReadPointCloud(Path(std::string(scene) + "/scan.pcd"), ro), config.input),
         ReadEncoderCsv(Path(std::string(scene) + "/encoder.csv")),
         scene});
  }
  CalibrationResult lib = Calibrate(recs, ReadRig(Path("floor/initial.yaml")), config);
  // Compared as written (the YAML's degrees read back to the written radians exactly).
  lib.runtime_s = 0.0;
  WriteResult(Path("lib.yaml"), lib, config);
  lib = ReadResult(Path("lib.yaml"));
  const CalibrationResult cli = ReadResult(Path("r.yaml"));
  EXPECT_EQ(cli.rig.extrinsic.roll_rad, lib.rig.extrinsic.roll_rad);
  EXPECT_EQ(cli.rig.extrinsic.translation.x(), lib.rig.extrinsic.translation.x());
  ASSERT_EQ(cli.recordings.size(), 2u);
  EXPECT_EQ(cli.recordings[1].information_share, lib.recordings[1].information_share);
}

TEST_F(JointCli, CountsThatDoNotFitAreClearErrors) {
  const test::CliResult s =
      Limo("simulate --quiet --points 20000 --scene room --out " + Path("room"));
  ASSERT_EQ(s.code, 0) << s.err;
  const std::string one =
      " --points " + Path("room/scan.pcd") + " --encoder " + Path("room/encoder.csv");
  const std::string rig = " --rig " + Path("room/initial.yaml");
  test::CliResult r = Limo("calibrate" + one + " --points " + Path("room/scan.pcd") + rig);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("give one --encoder per --points (got 2 --points and 1 --encoder)"),
            std::string::npos)
      << r.err;
  r = Limo("calibrate" + one + one + one + " --start 0 --start 1" + rig);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("--start is given 2 times for 3 recordings"), std::string::npos) << r.err;
  r = Limo("calibrate" + one + " --lidar-topic /x" + rig);
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("need a --bag"), std::string::npos) << r.err;
}

TEST_F(JointCli, RepeatedBagsWithTheirOwnTopicsAndWindows) {
  // Two bags of one rig with different LiDAR message types and topics, each with its own window.
  const test::CliResult a =
      Limo("--reproducible simulate --quiet --points 100000 --seed 6 --scene room --bag " +
           Path("a.bag") + " --out " + Path("a"));
  ASSERT_EQ(a.code, 0) << a.err;
  const test::CliResult b = Limo(
      "--reproducible simulate --quiet --points 100000 --seed 6 --scene pipes --bag-lidar "
      "pointcloud2 --bag " +
      Path("b.mcap") + " --out " + Path("b"));
  ASSERT_EQ(b.code, 0) << b.err;
  const test::CliResult r =
      Limo("--reproducible calibrate --bag " + Path("a.bag") + " --bag " + Path("b.mcap") +
           " --start 0 --start 0.4 --rig " + Path("a/initial.yaml") + " -o " + Path("r.yaml"));
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const CalibrationResult res = ReadResult(Path("r.yaml"));
  ASSERT_EQ(res.recordings.size(), 2u);
  EXPECT_EQ(res.recordings[0].name, Path("a.bag"));
  EXPECT_EQ(res.recordings[1].name, Path("b.mcap"));
  EXPECT_LT(res.recordings[1].input_points, res.recordings[0].input_points);  // the later start
}
#endif

}  // namespace
}  // namespace limo
