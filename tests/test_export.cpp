// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// limo export: each form parsed back and composed with its tool's own convention (URDF's and
// tf2's setRPY quaternion from half angles, ROS 1's positional yaw pitch roll, ROS 2's flags,
// the JSON quaternion and matrix) gives the rig's T_motor_lidar; and the command end to end.
#include "limo/io/export.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "limo/core/config.hpp"
#include "limo/core/error.hpp"
#include "limo/core/result.hpp"
#include "limo/io/result_yaml.hpp"
#include "limo/io/rig_yaml.hpp"

namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// tf2::Quaternion::setRPY (and urdfdom's Rotation::setFromRPY): fixed axes X, Y, Z.
Eigen::Quaterniond SetRpy(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll / 2), sr = std::sin(roll / 2);
  const double cp = std::cos(pitch / 2), sp = std::sin(pitch / 2);
  const double cy = std::cos(yaw / 2), sy = std::sin(yaw / 2);
  return Eigen::Quaterniond(cr * cp * cy + sr * sp * sy,   // w
                            sr * cp * cy - cr * sp * sy,   // x
                            cr * sp * cy + sr * cp * sy,   // y
                            cr * cp * sy - sr * sp * cy);  // z
}

Eigen::Matrix4d Compose(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = q.normalized().toRotationMatrix();
  m.topRightCorner<3, 1>() = t;
  return m;
}

std::vector<double> Numbers(const std::string& s) {
  std::istringstream in(s);
  std::vector<double> v;
  for (std::string w; in >> w;) v.push_back(std::stod(w));
  return v;
}

/// The value of attribute `attr` of the first element `tag`.
std::string Attribute(const std::string& xml, const std::string& tag, const std::string& attr) {
  const std::regex re("<" + tag + "\\b[^>]*\\b" + attr + "=\"([^\"]*)\"");
  std::smatch m;
  if (!std::regex_search(xml, m, re)) return "<missing>";
  return m[1];
}

Eigen::Matrix4d FromOrigin(const std::string& xml) {
  const std::vector<double> xyz = Numbers(Attribute(xml, "origin", "xyz"));
  const std::vector<double> rpy = Numbers(Attribute(xml, "origin", "rpy"));
  EXPECT_EQ(xyz.size(), 3u);
  EXPECT_EQ(rpy.size(), 3u);
  if (xyz.size() != 3 || rpy.size() != 3) return Eigen::Matrix4d::Zero();
  return Compose({xyz[0], xyz[1], xyz[2]}, SetRpy(rpy[0], rpy[1], rpy[2]));
}

/// The words of the line starting with `prefix`.
std::vector<std::string> LineWords(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) != 0) continue;
    std::istringstream w(line.substr(prefix.size()));
    std::vector<std::string> words;
    for (std::string s; w >> s;) words.push_back(s);
    return words;
  }
  return {};
}

/// ROS 1: x y z yaw pitch roll parent child; setRPY(argv[6], argv[5], argv[4]).
Eigen::Matrix4d FromRos1(const std::string& text, std::string* parent, std::string* child) {
  const auto w = LineWords(text, "rosrun tf2_ros static_transform_publisher ");
  EXPECT_EQ(w.size(), 8u) << text;
  if (w.size() != 8) return Eigen::Matrix4d::Zero();
  *parent = w[6];
  *child = w[7];
  return Compose({std::stod(w[0]), std::stod(w[1]), std::stod(w[2])},
                 SetRpy(std::stod(w[5]), std::stod(w[4]), std::stod(w[3])));
}

/// ROS 2: --x --y --z --roll --pitch --yaw --frame-id --child-frame-id, in any order.
Eigen::Matrix4d FromRos2(const std::string& text, std::string* parent, std::string* child) {
  const auto w = LineWords(text, "ros2 run tf2_ros static_transform_publisher ");
  EXPECT_EQ(w.size(), 16u) << text;
  std::map<std::string, std::string> flags;
  for (std::size_t i = 0; i + 1 < w.size(); i += 2) flags[w[i]] = w[i + 1];
  for (const char* f : {"--x", "--y", "--z", "--roll", "--pitch", "--yaw"})
    if (!flags.count(f)) return Eigen::Matrix4d::Zero();
  *parent = flags["--frame-id"];
  *child = flags["--child-frame-id"];
  auto d = [&](const char* f) { return std::stod(flags[f]); };
  return Compose({d("--x"), d("--y"), d("--z")}, SetRpy(d("--roll"), d("--pitch"), d("--yaw")));
}

void ExpectNear(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b, const std::string& what) {
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-12) << what << "\n" << a << "\n\n" << b;
}

std::vector<limo::Extrinsic> Extrinsics() {
  std::vector<limo::Extrinsic> out;
  auto add = [&](double r, double p, double y, double x, double ty, double z) {
    limo::Extrinsic e;
    e.roll_rad = r;
    e.pitch_rad = p;
    e.yaw_rad = y;
    e.translation = {x, ty, z};
    out.push_back(e);
  };
  add(0.1, -0.2, 0.3, 0.05, -0.02, 0.1);
  add(kPi / 2 - 1e-9, kPi / 2 - 1e-7, -2.5, -1.9, 1.99, -0.7);  // pitch near +90 deg
  add(-3.0, -kPi / 2, 6.0, 1e-9, -0.0, 2.0);                    // pitch exactly -90 deg
  add(kPi, 1.0 / 3.0, -kPi, 0.123456789012345678, 0.3, 0.0);
  add(0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
  return out;
}

limo::Rig RigOf(const limo::Extrinsic& e) {
  limo::Rig rig;
  rig.extrinsic = e;
  return rig;
}

TEST(Export, FormatNames) {
  for (const auto f : {limo::ExportFormat::kUrdf,
                       limo::ExportFormat::kXacro,
                       limo::ExportFormat::kStaticTf,
                       limo::ExportFormat::kJson}) {
    limo::ExportFormat g = limo::ExportFormat::kJson;
    ASSERT_TRUE(limo::FromString(limo::ToString(f), &g));
    EXPECT_EQ(g, f);
  }
  limo::ExportFormat g;
  EXPECT_FALSE(limo::FromString("sdf", &g));
}

TEST(Export, UrdfComposesBack) {
  for (const auto& e : Extrinsics()) {
    const std::string xml = limo::ExportTransform(RigOf(e), limo::ExportFormat::kUrdf, {});
    ExpectNear(FromOrigin(xml), e.Transform().matrix(), xml);
    EXPECT_EQ(Attribute(xml, "joint", "name"), "limo_lidar_joint");
    EXPECT_EQ(Attribute(xml, "joint", "type"), "fixed");
    EXPECT_EQ(Attribute(xml, "parent", "link"), "motor");
    EXPECT_EQ(Attribute(xml, "child", "link"), "lidar");
    // The rig's own values, exactly.
    const std::vector<double> rpy = Numbers(Attribute(xml, "origin", "rpy"));
    ASSERT_EQ(rpy.size(), 3u);
    EXPECT_EQ(rpy[0], e.roll_rad);
    EXPECT_EQ(rpy[1], e.pitch_rad);
    EXPECT_EQ(rpy[2], e.yaw_rad);
    EXPECT_NE(xml.find("gauge"), std::string::npos);
    EXPECT_NE(xml.find("Rz(yaw) Ry(pitch) Rx(roll)"), std::string::npos);
    // XML comments may not hold "--".
    const std::regex comment("<!--(.*?)-->");
    int comments = 0;
    for (std::sregex_iterator it(xml.begin(), xml.end(), comment), end; it != end; ++it, ++comments)
      EXPECT_EQ((*it)[1].str().find("--"), std::string::npos) << xml;
    EXPECT_EQ(comments, 3);
  }
}

TEST(Export, XacroIsAMacroWithTheJoint) {
  limo::ExportOptions o;
  o.parent = "base_link";
  o.child = "livox_frame";
  o.joint_name = "mount";
  for (const auto& e : Extrinsics()) {
    const std::string xml = limo::ExportTransform(RigOf(e), limo::ExportFormat::kXacro, o);
    ExpectNear(FromOrigin(xml), e.Transform().matrix(), xml);
    EXPECT_NE(xml.find("<robot xmlns:xacro=\"http://www.ros.org/wiki/xacro\">"), std::string::npos);
    EXPECT_EQ(Attribute(xml, "xacro:macro", "name"), "limo_lidar_mount");
    EXPECT_EQ(Attribute(xml, "xacro:macro", "params"), "parent:=base_link child:=livox_frame");
    EXPECT_EQ(Attribute(xml, "joint", "name"), "mount");
    EXPECT_EQ(Attribute(xml, "parent", "link"), "${parent}");
    EXPECT_EQ(Attribute(xml, "child", "link"), "${child}");
    EXPECT_LT(xml.find("<xacro:macro"), xml.find("<joint"));
    EXPECT_LT(xml.find("</joint>"), xml.find("</xacro:macro>"));
    EXPECT_LT(xml.find("</xacro:macro>"), xml.find("</robot>"));
  }
}

TEST(Export, StaticTfLinesComposeBack) {
  limo::ExportOptions o;
  o.parent = "motor_link";
  o.child = "lidar_link";
  for (const auto& e : Extrinsics()) {
    const std::string text = limo::ExportTransform(RigOf(e), limo::ExportFormat::kStaticTf, o);
    std::string parent, child;
    ExpectNear(FromRos1(text, &parent, &child), e.Transform().matrix(), "ROS 1\n" + text);
    EXPECT_EQ(parent, "motor_link");
    EXPECT_EQ(child, "lidar_link");
    parent.clear();
    child.clear();
    ExpectNear(FromRos2(text, &parent, &child), e.Transform().matrix(), "ROS 2\n" + text);
    EXPECT_EQ(parent, "motor_link");
    EXPECT_EQ(child, "lidar_link");
    // Everything but the two commands is a shell comment.
    std::istringstream in(text);
    int commands = 0;
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      ++commands;
    }
    EXPECT_EQ(commands, 2) << text;
    EXPECT_NE(text.find("gauge"), std::string::npos);
  }
}

Eigen::Matrix4d JsonMatrix(const YAML::Node& m) {
  Eigen::Matrix4d out = Eigen::Matrix4d::Zero();
  EXPECT_EQ(m.size(), 4u);
  for (int r = 0; r < 4 && r < static_cast<int>(m.size()); ++r)
    for (int c = 0; c < 4; ++c) out(r, c) = m[r][c].as<double>();
  return out;
}

void CheckJson(const std::string& text, const limo::Extrinsic& e) {
  const YAML::Node j = YAML::Load(text);
  ASSERT_TRUE(j.IsMap()) << text;
  EXPECT_EQ(j["parent"].as<std::string>(), "motor");
  EXPECT_EQ(j["child"].as<std::string>(), "lidar");
  const YAML::Node t = j["translation"], rpy = j["rpy"], q = j["quaternion_xyzw"];
  ASSERT_EQ(t.size(), 3u);
  ASSERT_EQ(rpy.size(), 3u);
  ASSERT_EQ(q.size(), 4u);
  const Eigen::Vector3d tv(t[0].as<double>(), t[1].as<double>(), t[2].as<double>());
  const Eigen::Matrix4d T = e.Transform().matrix();
  ExpectNear(
      Compose(tv,
              Eigen::Quaterniond(
                  q[3].as<double>(), q[0].as<double>(), q[1].as<double>(), q[2].as<double>())),
      T,
      "quaternion\n" + text);
  ExpectNear(Compose(tv, SetRpy(rpy[0].as<double>(), rpy[1].as<double>(), rpy[2].as<double>())),
             T,
             "rpy\n" + text);
  ExpectNear(JsonMatrix(j["matrix"]), T, "matrix\n" + text);
  EXPECT_EQ(rpy[0].as<double>(), e.roll_rad);
  EXPECT_EQ(tv, e.translation);
}

TEST(Export, JsonComposesBack) {
  for (const auto& e : Extrinsics()) {
    const std::string text = limo::ExportTransform(RigOf(e), limo::ExportFormat::kJson, {});
    CheckJson(text, e);
    EXPECT_FALSE(YAML::Load(text)["verdict"]) << "a rig has no verdict";
  }
}

TEST(Export, JsonOfAResultHasVerdictAndStddevNanAsNull) {
  limo::ExportOptions o;
  o.verdict = "weak";
  o.stddev = {{"roll_deg", 0.01}, {"x_m", std::nan("")}};
  const std::string text =
      limo::ExportTransform(RigOf(Extrinsics()[0]), limo::ExportFormat::kJson, o);
  const YAML::Node j = YAML::Load(text);
  EXPECT_EQ(j["verdict"].as<std::string>(), "weak");
  EXPECT_EQ(j["stddev"]["roll_deg"].as<double>(), 0.01);
  EXPECT_TRUE(j["stddev"]["x_m"].IsNull()) << text;
  EXPECT_NE(text.find("\"x_m\": null"), std::string::npos) << text;
}

TEST(Export, BadNamesAreRejected) {
  for (const std::string bad : {"", "a b", "a\"b", "<x>", "$(rm)", "a;b", "a--b", "-x"}) {
    limo::ExportOptions o;
    o.child = bad;
    try {
      limo::ExportTransform(RigOf(Extrinsics()[0]), limo::ExportFormat::kUrdf, o);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const limo::Error& e) {
      EXPECT_EQ(e.code(), limo::ErrorCode::kInvalidInput);
      EXPECT_NE(std::string(e.what()).find("child"), std::string::npos) << e.what();
    }
  }
}

#ifdef LIMO_CLI
// ---------------------------------------------------------------------------------------------
// The command.
// ---------------------------------------------------------------------------------------------

class ExportCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("limo_export_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string P(const std::string& name) const { return (dir_ / name).string(); }
  limo::test::CliResult Limo(const std::string& args) const {
    return limo::test::RunShell(std::string(LIMO_CLI) + " " + args, dir_.string());
  }
  /// A result file of a made-up calibration (no solve needed).
  std::string WriteResultFile(const limo::Extrinsic& e) const {
    limo::CalibrationResult r;
    r.rig.extrinsic = e;
    r.initial = r.rig;
    r.converged = true;
    r.verdict = limo::Verdict::kOk;
    r.uncertainty.parameters = {
        limo::Parameter::kRoll, limo::Parameter::kPitch, limo::Parameter::kX, limo::Parameter::kY};
    r.uncertainty.stddev = {0.01, 0.02, 0.001, 0.002};
    r.uncertainty.verdict.assign(4, limo::ParameterVerdict::kOk);
    r.uncertainty.sensitivity.assign(4, 1.0);
    const std::string path = P("result.yaml");
    limo::WriteResult(path, r, limo::CalibrationConfig{});
    return path;
  }
  fs::path dir_;
};

TEST_F(ExportCli, EveryFormatToStdoutAndFile) {
  const std::string result = WriteResultFile(Extrinsics()[1]);
  // The rig as the file gives it back (degrees in the YAML).
  const limo::Extrinsic e = limo::ReadRig(result).extrinsic;
  const Eigen::Matrix4d T = e.Transform().matrix();

  auto r = Limo("export " + result + " --as urdf");
  ASSERT_EQ(r.code, 0) << r.err;
  ExpectNear(FromOrigin(r.out), T, r.out);
  EXPECT_NE(r.out.find("verdict ok"), std::string::npos) << r.out;

  r = Limo("export " + result + " --as xacro --parent base --child livox --name j -o " +
           P("mount.xacro"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  const std::string xacro = limo::test::Slurp(P("mount.xacro"));
  ExpectNear(FromOrigin(xacro), T, xacro);
  EXPECT_EQ(Attribute(xacro, "xacro:macro", "params"), "parent:=base child:=livox");
  EXPECT_EQ(Attribute(xacro, "joint", "name"), "j");

  r = Limo("export " + result + " --as static-tf");
  ASSERT_EQ(r.code, 0) << r.err;
  std::string parent, child;
  ExpectNear(FromRos1(r.out, &parent, &child), T, r.out);
  ExpectNear(FromRos2(r.out, &parent, &child), T, r.out);
  EXPECT_EQ(parent, "motor");
  EXPECT_EQ(child, "lidar");

  r = Limo("export " + result + " --as json -o " + P("t.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string json = limo::test::Slurp(P("t.json"));
  CheckJson(json, e);
  const YAML::Node j = YAML::Load(json);
  EXPECT_EQ(j["verdict"].as<std::string>(), "ok");
  EXPECT_EQ(j["stddev"]["roll_deg"].as<double>(), 0.01);
  EXPECT_EQ(j["stddev"]["y_m"].as<double>(), 0.002);
}

TEST_F(ExportCli, ARigFileHasNoVerdict) {
  limo::Rig rig;
  rig.extrinsic = Extrinsics()[0];
  limo::WriteRig(P("rig.yaml"), rig);
  const auto r = Limo("export " + P("rig.yaml") + " --as json");
  ASSERT_EQ(r.code, 0) << r.err;
  CheckJson(r.out, limo::ReadRig(P("rig.yaml")).extrinsic);
  EXPECT_FALSE(YAML::Load(r.out)["verdict"]);
}

TEST_F(ExportCli, ErrorsGiveTheirExitCodes) {
  auto r = Limo("export " + P("missing.yaml") + " --as urdf");
  EXPECT_EQ(r.code, 4) << r.err;  // kExitIo
  EXPECT_NE(r.err.find("missing.yaml"), std::string::npos) << r.err;
  const std::string result = WriteResultFile(Extrinsics()[0]);
  r = Limo("export " + result + " --as sdf");
  EXPECT_EQ(r.code, 2) << r.err;  // kExitUsage
  r = Limo("export " + result);
  EXPECT_EQ(r.code, 2) << r.err;
  r = Limo("export " + result + " --as urdf --child 'a b'");
  EXPECT_EQ(r.code, 6) << r.err;  // kExitInput
  { std::ofstream(P("garbage.yaml")) << "extrinsic: [unclosed\n"; }
  r = Limo("export " + P("garbage.yaml") + " --as urdf");
  EXPECT_EQ(r.code, 5) << r.err;  // kExitParse
}
#endif  // LIMO_CLI

}  // namespace
