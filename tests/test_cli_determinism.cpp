// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Determinism of the command-line tool: the same input and seed give byte-identical output
// files (simulated recording, calibrated rig and report, deskewed cloud, HTML report) when run
// with --reproducible, which leaves wall-clock values (run times, the date) out of the files.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "cli_run.hpp"

namespace limo {
namespace {

namespace fs = std::filesystem;
using test::CliResult;
using test::Slurp;

class CliDeterminism : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::temp_directory_path() /
        ("limo_determinism_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CliResult Limo(const std::string& args) {
    return test::RunShell(std::string(LIMO_CLI) + " " + args, dir_.string());
  }
  std::string P(const std::string& name) const { return (dir_ / name).string(); }

  // Every regular file under `sub`, by relative path, with its bytes.
  std::map<std::string, std::string> Files(const std::string& sub) const {
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(dir_ / sub))
      if (e.is_regular_file())
        files[fs::relative(e.path(), dir_ / sub).string()] = Slurp(e.path().string());
    return files;
  }

  // Calibrates the simulation in sim/ into out/ and moves out/ to `keep`.
  void CalibrateInto(const std::string& keep, const std::string& extra) {
    fs::create_directories(dir_ / "out");
    const CliResult r = Limo(
        "--reproducible calibrate --points " + P("sim/scan.pcd") + " --encoder " +
        P("sim/encoder.csv") + " --rig " + P("sim/initial.yaml") + " -o " + P("out/result.yaml") +
        " --deskewed " + P("out/cloud.pcd") + " --report " + P("out/report.html") + " " + extra);
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    fs::rename(dir_ / "out", dir_ / keep);
  }

  fs::path dir_;
};

TEST_F(CliDeterminism, SameInputAndSeedGiveIdenticalFiles) {
  // The simulator: the same config and seed give the same recording, byte for byte.
  for (const char* sub : {"sim", "sim2"}) {
    const CliResult r = Limo("simulate --scene pipes --points 150000 --seed 5 -q --out " + P(sub));
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const auto sim = Files("sim"), sim2 = Files("sim2");
  ASSERT_GE(sim.size(), 4u);  // scan, encoder, truth, initial
  EXPECT_EQ(sim, sim2);

  // The calibration, twice with the same output paths (the report records the command line).
  CalibrateInto("run1", "");
  CalibrateInto("run2", "");
  const auto a = Files("run1"), b = Files("run2");
  ASSERT_EQ(a.size(), 3u);
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_GT(bytes.size(), 1000u) << name;
    EXPECT_TRUE(bytes == b.at(name)) << name << " differs between two identical runs";
  }
  // No wall-clock value left in the result.
  EXPECT_NE(a.at("result.yaml").find("runtime_s: 0"), std::string::npos);

  // Control: the comparison sees a change of seed.
  CalibrateInto("run3", "--seed 2");
  EXPECT_FALSE(a.at("result.yaml") == Files("run3").at("result.yaml"));
}

TEST_F(CliDeterminism, WithoutTheFlagTheFilesCarryRunTimes) {
  const CliResult sim =
      Limo("simulate --scene pipes --points 150000 --seed 5 -q --out " + P("sim"));
  ASSERT_EQ(sim.code, 0) << sim.err;
  const CliResult r =
      Limo("calibrate -q --points " + P("sim/scan.pcd") + " --encoder " + P("sim/encoder.csv") +
           " --rig " + P("sim/initial.yaml") + " -o " + P("result.yaml"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string yaml = Slurp(P("result.yaml"));
  EXPECT_EQ(yaml.find("runtime_s: 0\n"), std::string::npos) << "a real run time is recorded";
}

}  // namespace
}  // namespace limo
