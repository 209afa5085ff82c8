// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The README's C++ example (built from README.md by tests/CMakeLists.txt) on a simulated scan:
// it runs, and its result is the one `limo calibrate` gives on the same files, bit for bit.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_run.hpp"
#include "limo/io/rig_yaml.hpp"

namespace limo {
namespace {

namespace fs = std::filesystem;

TEST(Readme, TheCppExampleGivesTheCliResult) {
  const fs::path dir = fs::temp_directory_path() / "limo_test_readme";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string d = dir.string();
  const auto run = [&](const std::string& command) { return test::RunShell(command, d); };
  ASSERT_EQ(run(std::string(LIMO_CLI) +
                " simulate --scene room --seed 3 --quiet "
                "--out " +
                d)
                .code,
            0);
  const std::string inputs = d + "/scan.pcd " + d + "/encoder.csv " + d + "/initial.yaml ";
  const test::CliResult example =
      run(std::string(LIMO_README_EXAMPLE) + " " + inputs + d + "/example.yaml");
  ASSERT_EQ(example.code, 0) << example.err;
  EXPECT_NE(example.out.find("ok: roll "), std::string::npos) << example.out;
  const test::CliResult cli =
      run(std::string(LIMO_CLI) + " calibrate --quiet --points " + d + "/scan.pcd --encoder " + d +
          "/encoder.csv --rig " + d + "/initial.yaml --output " + d + "/cli.yaml");
  ASSERT_EQ(cli.code, 0) << cli.err;
  const Rig a = ReadRig(d + "/example.yaml"), b = ReadRig(d + "/cli.yaml");
  EXPECT_EQ(a.extrinsic.roll_rad, b.extrinsic.roll_rad);
  EXPECT_EQ(a.extrinsic.pitch_rad, b.extrinsic.pitch_rad);
  EXPECT_EQ(a.extrinsic.yaw_rad, b.extrinsic.yaw_rad);
  EXPECT_EQ(a.extrinsic.translation, b.extrinsic.translation);
  EXPECT_EQ(a.motor.time_offset_s, b.motor.time_offset_s);
  // A usage error is an exit code, not a crash.
  EXPECT_EQ(run(std::string(LIMO_README_EXAMPLE)).code, 2);
  EXPECT_EQ(run(std::string(LIMO_README_EXAMPLE) + " " + d + "/missing.pcd " +
                inputs.substr(inputs.find(' ') + 1) + d + "/x.yaml")
                .code,
            1);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace limo
