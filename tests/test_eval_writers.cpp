// SPDX-License-Identifier: Apache-2.0
// The eval layer's files: the evaluation's CSV and JSON (limo evaluate --csv / --json) and the
// experiments' (sweep, stability), all from one JSON and CSV writer: strings escaped, NaN and the
// infinities written as null (JSON) or an empty cell (CSV), the files replaced atomically.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "eval/json_csv.hpp"
#include "limo/core/error.hpp"
#include "limo/eval/experiments.hpp"
#include "limo/eval/writers.hpp"

namespace limo {
namespace {

namespace fs = std::filesystem;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

fs::path Dir() {
  const fs::path dir = fs::path(::testing::TempDir()) / "limo_test_eval_writers";
  fs::create_directories(dir);
  return dir;
}

std::string Temp(const std::string& name) { return (Dir() / name).string(); }

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Two rigs on two regions; the second with a label that needs escaping and a NaN error.
std::vector<RigEvaluation> Evaluation() {
  RigEvaluation a;
  a.label = "initial";
  a.rig.extrinsic.roll_rad = 0.01;
  a.rig.extrinsic.pitch_rad = -0.02;
  a.rig.extrinsic.translation = {0.05, -0.25, 0.1};
  a.regions = {{"floor", 1200, 4e-4, 0.02, Eigen::Vector3d::UnitZ()},
               {"wall", 800, 9e-4, 0.03, Eigen::Vector3d::UnitX()}};
  a.mean_mse_m2 = 6e-4;
  a.mean_region_mse_m2 = 6.5e-4;
  TruthError t;
  t.roll_deg = 0.5;
  t.pitch_deg = -0.25;
  t.x_mm = 3.0;
  t.y_mm = -1.5;
  a.truth_error = t;
  RigEvaluation b = a;
  b.label = "say \"hi\",\\ to\nme\t";
  b.regions[1].mse_m2 = kNaN;
  b.regions[1].rms_m = kNaN;
  b.mean_mse_m2 = kInf;
  b.mean_region_mse_m2 = kNaN;
  b.truth_error.reset();
  return {a, b};
}

TEST(JsonWriter, EscapesStrings) {
  EXPECT_EQ(detail::JsonString("plain"), "\"plain\"");
  EXPECT_EQ(detail::JsonString("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(detail::JsonString("line\nnext\ttab\x01"), "\"line\\u000anext\\u0009tab\\u0001\"");
  EXPECT_EQ(detail::JsonString("caf\xc3\xa9"), "\"caf\xc3\xa9\"");  // UTF-8 as it is
}

TEST(JsonWriter, WritesNullForNanAndInfinities) {
  EXPECT_EQ(detail::JsonNumber(kNaN), "null");
  EXPECT_EQ(detail::JsonNumber(kInf), "null");
  EXPECT_EQ(detail::JsonNumber(-kInf), "null");
  EXPECT_EQ(detail::JsonNumber(0.1), "0.10000000000000001");  // round trip by default
  EXPECT_EQ(detail::JsonNumber(0.1, 10), "0.1");
  EXPECT_EQ(detail::JsonObject(10)
                .String("k", "v\"")
                .Number("x", kNaN)
                .Integer("n", std::size_t{3})
                .Bool("ok", false)
                .Raw("list",
                     detail::JsonList(std::vector<double>{1.5, kInf},
                                      [](double v) { return detail::JsonNumber(v); }))
                .str(),
            "{\"k\": \"v\\\"\", \"x\": null, \"n\": 3, \"ok\": false, \"list\": [1.5, null]}");
  EXPECT_EQ(detail::JsonObject().str(), "{}");
}

TEST(CsvWriter, QuotesTextAndLeavesNonFiniteNumbersEmpty) {
  EXPECT_EQ(detail::CsvRow(10)
                .Text("a,b")
                .Text("say \"x\"")
                .Text("plain")
                .Number(kNaN)
                .Number(0.25)
                .Integer(-3)
                .Empty(2)
                .Number(kInf)
                .str(),
            "\"a,b\",\"say \"\"x\"\"\",plain,,0.25,-3,,,\n");
  EXPECT_EQ(detail::CsvRow().Empty(3).str(), ",,\n");
}

TEST(EvaluationJson, EscapesLabelsAndWritesNullForNan) {
  const std::string path = Temp("evaluation.json");
  WriteEvaluationJson(path, Evaluation());
  const std::string text = Slurp(path);
  EXPECT_EQ(text.rfind("{\"rigs\": [\n  {\"label\": \"initial\", \"roll_deg\": 0.5729577951,", 0),
            0u)
      << text;
  EXPECT_NE(text.find("\"truth_error\": {\"roll_deg\": 0.5, \"pitch_deg\": -0.25, \"x_mm\": 3, "
                      "\"y_mm\": -1.5}, \"regions\": [{\"name\": \"floor\", \"points\": 1200, "
                      "\"mse_m2\": 0.0004}, {\"name\": \"wall\", \"points\": 800, \"mse_m2\": "
                      "0.0009}]},\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("{\"label\": \"say \\\"hi\\\",\\\\ to\\u000ame\\u0009\""), std::string::npos)
      << text;
  EXPECT_NE(text.find("\"mean_mse_m2\": null, \"mean_region_mse_m2\": null, \"regions\""),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("{\"name\": \"wall\", \"points\": 800, \"mse_m2\": null}]}\n]}\n"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("nan"), std::string::npos) << text;
  EXPECT_EQ(text.find("inf"), std::string::npos) << text;
  // valid JSON (yaml-cpp reads it): the label comes back as it was
  const YAML::Node root = YAML::Load(text);
  ASSERT_EQ(root["rigs"].size(), 2u);
  EXPECT_EQ(root["rigs"][1]["label"].as<std::string>(), Evaluation()[1].label);
  EXPECT_TRUE(root["rigs"][1]["mean_mse_m2"].IsNull());
  EXPECT_FALSE(root["rigs"][1]["truth_error"]);
  EXPECT_EQ(root["rigs"][0]["regions"][1]["points"].as<int>(), 800);
}

TEST(EvaluationCsv, HasARowPerRigAndRegionThenTheRigsAllRow) {
  const std::string path = Temp("evaluation.csv");
  WriteEvaluationCsv(path, Evaluation());
  EXPECT_EQ(Slurp(path),
            "rig,region,points,mse_m2,rms_m\n"
            "initial,floor,1200,0.0004,0.02\n"
            "initial,wall,800,0.0009,0.03\n"
            "initial,all,,0.0006,0.02449489743\n"
            "\"say \"\"hi\"\",\\ to\nme\t\",floor,1200,0.0004,0.02\n"
            "\"say \"\"hi\"\",\\ to\nme\t\",wall,800,,\n"
            "\"say \"\"hi\"\",\\ to\nme\t\",all,,,\n");
}

TEST(EvaluationFiles, AreReplacedAtomically) {
  const fs::path dir = Dir() / "atomic";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string json = (dir / "e.json").string(), csv = (dir / "e.csv").string();
  std::ofstream(json) << "old";
  WriteEvaluationJson(json, Evaluation());
  WriteEvaluationCsv(csv, Evaluation());
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_TRUE(entry.path() == json || entry.path() == csv) << entry.path();
  }
  EXPECT_EQ(files, 2u);  // no temporary file left behind
  EXPECT_NE(Slurp(json), "old");
  // a directory that does not exist: limo::Error(kIo), nothing written
  const std::string missing = (dir / "no" / "e.json").string();
  try {
    WriteEvaluationJson(missing, Evaluation());
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kIo);
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  EXPECT_THROW(WriteEvaluationCsv((dir / "no" / "e.csv").string(), Evaluation()), Error);
}

TEST(ExperimentFiles, EscapeStringsAndWriteNullOrEmptyForNan) {
  SweepResult s;
  s.voxel_sizes_m = {1.0};
  s.planarities = {0.5, 0.7};
  SweepCell ok;
  ok.voxel_size_m = 1.0;
  ok.min_planarity = 0.5;
  ok.ok = true;
  ok.mse_m2 = 2e-4;
  ok.planes = 12;
  ok.selected = 10;
  SweepCell failed = ok;
  failed.min_planarity = 0.7;
  failed.ok = false;
  failed.error = "no \"planes\"\nat all";
  failed.mse_m2 = kNaN;
  s.cells = {ok, failed};
  const std::string json = Temp("sweep.json"), csv = Temp("sweep.csv");
  WriteSweepJson(json, s);
  const std::string text = Slurp(json);
  EXPECT_NE(text.find("\"error\": \"no \\\"planes\\\"\\u000aat all\", \"mse_m2\": null"),
            std::string::npos)
      << text;
  const SweepResult back = ReadSweepJson(json);
  ASSERT_EQ(back.cells.size(), 2u);
  EXPECT_EQ(back.cells[1].error, failed.error);
  EXPECT_FALSE(back.cells[1].ok);
  EXPECT_EQ(back.cells[0].mse_m2, ok.mse_m2);
  WriteSweepCsv(csv, s);
  std::istringstream rows(Slurp(csv));
  std::string header, first, second;
  std::getline(rows, header);
  std::getline(rows, first);
  std::getline(rows, second);
  EXPECT_EQ(header.rfind("voxel_size_m,min_planarity,ok,mse_m2,runtime_s,planes,selected,", 0), 0u);
  EXPECT_EQ(first, "1,0.5,1,0.00020000000000000001,0,12,10,0,0,0,0,,,,");
  EXPECT_EQ(second, "1,0.69999999999999996,0,,0,12,10,0,0,0,0,,,,");

  StabilityResult st;
  st.batches = 1;
  BatchResult b;
  b.method = "paper, \"strict\"";
  b.error = "tab\there";
  b.runtime_s = kInf;
  st.results = {b};
  MethodSpread m;
  m.method = b.method;
  m.roll_std_deg = kNaN;
  st.spread = {m};
  WriteStabilityJson(json, st);
  const std::string stability = Slurp(json);
  EXPECT_NE(stability.find("{\"method\": \"paper, \\\"strict\\\"\", \"batch\": 0, \"points\": 0, "
                           "\"ok\": false, \"error\": \"tab\\u0009here\", \"runtime_s\": null"),
            std::string::npos)
      << stability;
  EXPECT_NE(stability.find("\"roll_std_deg\": null"), std::string::npos) << stability;
  const StabilityResult again = ReadStabilityJson(json);
  ASSERT_EQ(again.results.size(), 1u);
  EXPECT_EQ(again.results[0].method, b.method);
  EXPECT_EQ(again.results[0].error, b.error);
  WriteStabilityCsv(csv, st);
  EXPECT_EQ(Slurp(csv).substr(Slurp(csv).find('\n') + 1),
            "\"paper, \"\"strict\"\"\",0,0,0,,0,,0,0,0,0,,,,\n");
}

}  // namespace
}  // namespace limo
