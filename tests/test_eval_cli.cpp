// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// limo evaluate / sweep / stability / report and calibrate --report, end to end through the
// built `limo`, on a simulated bag and on plain files.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "limo/io/rig_yaml.hpp"

namespace fs = std::filesystem;

namespace {

using Result = limo::test::CliResult;
using limo::test::Slurp;

std::size_t Lines(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

class EvalCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("limo_eval_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // 500k points over 2.5 s, one motor turn: 3 batches of 167k span 120 degrees each.
    const Result r =
        Limo("simulate -q --points 500000 --out " + P("sim") + " --bag " + P("sim/scan.bag"));
    ASSERT_EQ(r.code, 0) << r.err;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::string P(const std::string& name) { return (dir_ / name).string(); }
  static std::string Bag() { return "--bag " + P("sim/scan.bag"); }
  static std::string Files() {
    return "--points " + P("sim/scan.pcd") + " --encoder " + P("sim/encoder.csv");
  }

  static Result Limo(const std::string& args) {
    return limo::test::RunShell(std::string(LIMO_CLI) + " " + args, dir_.string());
  }

  static fs::path dir_;
};

fs::path EvalCli::dir_;

TEST_F(EvalCli, CalibrateWritesAReportAndReportRebuildsIt) {
  Result r =
      Limo("calibrate -q " + Bag() + " --rig " + P("sim/initial.yaml") + " -o " + P("result.yaml") +
           " --report " + P("report.html") + " --truth " + P("sim/truth.yaml"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = Slurp(P("report.html"));
  ASSERT_GT(html.size(), 10000u);
  for (const char* plot : {"cloud-top-before",
                           "cloud-top-after",
                           "plane-error",
                           "cost",
                           "normals-before",
                           "normals-after",
                           "residuals"})
    EXPECT_NE(html.find(std::string("data-plot=\"") + plot + "\""), std::string::npos) << plot;
  EXPECT_EQ(html.find("data-plot=\"sweep-error\""), std::string::npos);  // not run
  // limo report from the saved result, on the plain files of the same recording
  r = Limo("report " + Files() + " --result " + P("result.yaml") + " -o " + P("again.html"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string again = Slurp(P("again.html"));
  EXPECT_NE(again.find("data-plot=\"normals-after\""), std::string::npos);
  EXPECT_NE(again.find("data-plot=\"cost\""), std::string::npos);
}

TEST_F(EvalCli, EvaluateRanksTheRigsOnTheSameRegions) {
  Result r =
      Limo("calibrate -q " + Files() + " --rig " + P("sim/initial.yaml") + " -o " + P("limo.yaml"));
  ASSERT_EQ(r.code, 0) << r.err;
  r = Limo("calibrate -q " + Files() + " --method vanilla --rig " + P("sim/initial.yaml") + " -o " +
           P("vanilla.yaml"));
  ASSERT_EQ(r.code, 0) << r.err;
  r = Limo("evaluate " + Bag() + " --rig " + P("sim/initial.yaml") + " --rig " + P("vanilla.yaml") +
           " --rig " + P("limo.yaml") + " --truth " + P("sim/truth.yaml") + " --csv " +
           P("eval.csv") + " --json " + P("eval.json") + " --save-regions " + P("regions.yaml"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("initial"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("vanilla"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("roll err"), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(P("regions.yaml")));
  ASSERT_TRUE(fs::exists(P("eval.json")));
  // CSV: a row per (rig, region) and an 'all' row per rig; the initial guess is the worst
  const std::string csv = Slurp(P("eval.csv"));
  std::istringstream rows(csv);
  std::string line;
  std::getline(rows, line);
  double initial = -1, limo = -1;
  std::size_t all_rows = 0;
  while (std::getline(rows, line)) {
    if (line.find(",all,") == std::string::npos) continue;
    ++all_rows;
    const double mse = std::stod(line.substr(line.find(",all,,") + 6));
    if (line.rfind("initial", 0) == 0) initial = mse;
    if (line.rfind("limo", 0) == 0) limo = mse;
  }
  EXPECT_EQ(all_rows, 3u);
  EXPECT_GT(initial, 1.5 * limo);
  // the same regions from the file give the same numbers (the bag's data: its stamps are ns)
  r = Limo("evaluate " + Bag() + " --rig " + P("sim/initial.yaml") + " --rig " + P("vanilla.yaml") +
           " --rig " + P("limo.yaml") + " --regions " + P("regions.yaml") + " --truth " +
           P("sim/truth.yaml") + " --csv " + P("eval2.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Slurp(P("eval2.csv")), csv);
  // one label per rig
  r = Limo("evaluate " + Files() + " --rig " + P("limo.yaml") + " --label a --label b");
  EXPECT_EQ(r.code, 3) << r.err;
}

TEST_F(EvalCli, SweepAndStabilityWriteTheirFilesAndReport) {
  Result r = Limo("sweep -q " + Files() + " --rig " + P("sim/initial.yaml") + " --truth " +
                  P("sim/truth.yaml") + " --voxels 1,2 --planarities 0.5,0.7 --csv " +
                  P("sweep.csv") + " --json " + P("sweep.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Lines(P("sweep.csv")), 5u);  // header + 2 x 2 cells
  r = Limo("stability -q " + Bag() + " --rig " + P("sim/initial.yaml") + " --batches 3 --csv " +
           P("stability.csv") + " --json " + P("stability.json"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(Lines(P("stability.csv")), 7u);  // header + 2 methods x 3 batches
  r = Limo("calibrate -q " + Files() + " --rig " + P("sim/initial.yaml") + " -o " + P("r.yaml"));
  ASSERT_EQ(r.code, 0) << r.err;
  r = Limo("report " + Files() + " --result " + P("r.yaml") + " --sweep " + P("sweep.json") +
           " --stability " + P("stability.json") + " -o " + P("full.html"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = Slurp(P("full.html"));
  for (const char* plot : {"sweep-error", "sweep-runtime", "stability-params", "stability-cost"})
    EXPECT_NE(html.find(std::string("data-plot=\"") + plot + "\""), std::string::npos) << plot;
  // a corrupt experiment file is a clear error
  std::ofstream(P("bad.json")) << "{\"voxel_sizes_m\": [1], \"planarities\": [0.5], \"cells\": []}";
  r = Limo("report " + Files() + " --result " + P("r.yaml") + " --sweep " + P("bad.json") + " -o " +
           P("bad.html"));
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_FALSE(fs::exists(P("bad.html")));
}

}  // namespace
