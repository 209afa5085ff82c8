// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "limo/core/config.hpp"
#include "limo/core/error.hpp"
#include "limo/io/config_yaml.hpp"
#include "limo/io/rig_yaml.hpp"

namespace limo {
namespace {

const std::string kDefaultYaml = std::string(LIMO_SOURCE_DIR) + "/config/default.yaml";
const std::string kVanillaYaml = std::string(LIMO_SOURCE_DIR) + "/config/vanilla.yaml";

/// A valid config in which every field differs from its default.
CalibrationConfig EveryFieldChanged() {
  CalibrationConfig c;
  c.method = "vanilla";
  c.seed = std::numeric_limits<std::uint64_t>::max();
  c.input.start_s = 1.5;
  c.input.duration_s = 12.25;
  c.input.max_points = 123456;
  c.input.max_uncovered_fraction = 0.125;
  c.preprocess.min_range_m = 0.25;
  c.preprocess.max_range_m = 55.5;
  c.preprocess.max_encoder_gap_s = 0.03125;
  c.preprocess.max_motor_speed_rad_s = 7.5;
  c.preprocess.max_plausible_speed_rad_s = 33.0;
  c.preprocess.crop_boxes = {{CropFrame::kLidar, {-0.1, -0.2, -0.3}, {0.1, 0.2, 0.3}},
                             {CropFrame::kBase, {-0.5, -0.25, -0.6}, {0.5, 0.25, -0.125}}};
  c.kernels.voxel_size_m = 0.7;
  c.kernels.min_points_per_voxel = 12;
  c.neighbors.max_voxel_points = 99;
  c.neighbors.k_max = 60;
  c.neighbors.gamma = 0.1 + 0.2;
  c.neighbors.k_min = 7;
  c.neighbors.radius_factor = 2.25;
  c.neighbors.max_radius_points = 333;
  c.plane.distance_weighting = false;
  c.plane.spectrum = Spectrum::kPointSingularValues;
  c.plane.min_planarity = 0.123456789012345678;
  c.plane.max_condition = 1e9;
  c.plane.max_linearity = 0.75;
  c.plane.max_thickness_m = 0.02;
  c.plane.trim_sigma = 2.5;
  c.plane.trim_floor_m = 0.001;
  c.plane.max_trimmed_fraction = 0.4;
  c.plane.max_relative_thickness = 3.5;
  c.plane.planarity_weights = false;
  c.homogenize.enabled = false;
  c.homogenize.bin_deg = 7.5;
  c.correspondences.min_angle_gap_deg = 45.0;
  c.correspondences.pairing = PairStrategy::kStar;
  c.correspondences.pairs_per_point = 3;
  c.correspondences.max_pairs_per_plane = 1000;
  c.solver.huber_m = 0.0314;
  c.solver.max_iterations = 77;
  c.solver.function_tolerance = 1e-9;
  c.solver.step_sigma_tolerance = 0.125;
  c.solver.threads = 3;
  c.solver.time_offset = TimeOffsetMode::kOff;
  c.solver.min_speed_variation = 0.5;
  c.solver.max_time_offset_step_s = 0.002;
  c.solver.refine_solver = RefineSolver::kCeres;
  c.solver.pair_solver = PairSolver::kCeres;
  c.solver.score_bin_deg = 7.5;
  c.outer.levels = {
      {4.0, 0.0625, 2, ResidualModel::kPointToPlane, NeighborhoodMode::kRadius, false, 1.5},
      {0.25, 0.75, 5, ResidualModel::kPointPair, NeighborhoodMode::kAdaptiveKnn, true, 0.125}};
  c.outer.relative_cost_tolerance = 1e-12;
  c.outer.rotation_tolerance_deg = 3e-5;
  c.outer.translation_tolerance_m = 2e-7;
  c.observability.covariance = CovarianceModel::kIndependent;
  c.observability.cluster_size_m = 1.5;
  c.observability.sigma_scale = 1.25;
  c.observability.weak_rotation_deg = 0.02;
  c.observability.weak_translation_m = 0.001;
  c.observability.weak_time_offset_s = 0.0025;
  c.observability.unconstrained_factor = 10.0;
  c.observability.min_translation_sensitivity = 0.005;
  c.observability.min_rotation_sensitivity = 0.0025;
  c.observability.min_rotation_deg = 180.0;
  c.starts.count = 7;
  c.starts.spread_deg = 4.5;
  c.starts.spread_m = 0.04;
  c.starts.agree_deg = 0.02;
  c.starts.agree_m = 0.003;
  c.starts.confirm_sigmas = 2.5;
  return c;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

/// Runs `f`, expects a limo::Error of `code` and returns its message.
std::string ErrorOf(const std::function<void()>& f, ErrorCode code) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no limo::Error thrown";
  return "";
}

std::string ParseError(const std::string& yaml, ErrorCode code = ErrorCode::kInvalidConfig) {
  return ErrorOf([&] { ParseConfig(yaml); }, code);
}

std::string ValidateError(const std::function<void(CalibrationConfig*)>& change) {
  CalibrationConfig c;
  change(&c);
  return ErrorOf([&] { Validate(c); }, ErrorCode::kInvalidConfig);
}

// Number of fields of an aggregate (as in Boost.PFR): the most initialisers T{...} accepts.
struct AnyField {
  template <class T>
  operator T() const;  // never defined: only used in unevaluated contexts
};

template <class T, std::size_t... I>
constexpr auto BraceInitializable(std::index_sequence<I...>)
    -> decltype(T{(static_cast<void>(I), AnyField{})...}, true) {
  return true;
}
template <class T>
constexpr bool BraceInitializable(...) {
  return false;
}

template <class T, std::size_t N = 0>
constexpr std::size_t FieldCount() {
  if constexpr (BraceInitializable<T>(std::make_index_sequence<N + 1>{})) {
    return FieldCount<T, N + 1>();
  } else {
    return N;
  }
}

TEST(ConfigYaml, DefaultFileIsTheStructDefaults) {
  const CalibrationConfig loaded = LoadConfig(kDefaultYaml);
  EXPECT_EQ(DumpConfig(loaded), DumpConfig(CalibrationConfig{}));
  const CalibrationConfig defaults;
  EXPECT_EQ(loaded.method, "limo");
  EXPECT_EQ(loaded.seed, defaults.seed);
  EXPECT_EQ(loaded.preprocess.max_range_m, defaults.preprocess.max_range_m);
  EXPECT_EQ(loaded.outer.levels.back().neighborhood, NeighborhoodMode::kVoxel);
  EXPECT_EQ(loaded.neighbors.gamma, defaults.neighbors.gamma);
  EXPECT_EQ(loaded.plane.spectrum, defaults.plane.spectrum);
  EXPECT_EQ(loaded.solver.function_tolerance, defaults.solver.function_tolerance);
  EXPECT_EQ(loaded.solver.time_offset, TimeOffsetMode::kAuto);
  ASSERT_EQ(loaded.outer.levels.size(), defaults.outer.levels.size());
  for (std::size_t i = 0; i < loaded.outer.levels.size(); ++i) {
    EXPECT_EQ(loaded.outer.levels[i].voxel_size_m, defaults.outer.levels[i].voxel_size_m);
    EXPECT_EQ(loaded.outer.levels[i].sample_fraction, defaults.outer.levels[i].sample_fraction);
    EXPECT_EQ(loaded.outer.levels[i].max_outer_iterations,
              defaults.outer.levels[i].max_outer_iterations);
    EXPECT_EQ(loaded.outer.levels[i].residual, defaults.outer.levels[i].residual);
  }
}

TEST(ConfigYaml, DefaultFileSetsEveryKey) {
  // Over a base in which everything differs, only a complete file gives back the defaults.
  EXPECT_EQ(DumpConfig(LoadConfig(kDefaultYaml, EveryFieldChanged())),
            DumpConfig(CalibrationConfig{}));
}

TEST(ConfigYaml, VanillaFileIsMakeVanillaConfig) {
  const CalibrationConfig loaded = LoadConfig(kVanillaYaml, EveryFieldChanged());
  const CalibrationConfig vanilla = MakeVanillaConfig();
  EXPECT_EQ(DumpConfig(loaded), DumpConfig(vanilla));
  EXPECT_EQ(loaded.method, "vanilla");
  EXPECT_EQ(loaded.outer.levels[0].neighborhood, NeighborhoodMode::kRadius);
  EXPECT_EQ(loaded.plane.spectrum, Spectrum::kPointSingularValues);
  EXPECT_FALSE(loaded.plane.distance_weighting);
  EXPECT_FALSE(loaded.homogenize.enabled);
  EXPECT_EQ(loaded.correspondences.pairing, PairStrategy::kStar);
  EXPECT_EQ(loaded.outer.levels.size(), 1u);
}

TEST(ConfigYaml, DumpCoversEveryField) {
  // Fails when a field is added to config.hpp but not to the tables in src/io/config_yaml.cpp.
  const YAML::Node dump = YAML::Load(DumpConfig(CalibrationConfig{}));
  EXPECT_EQ(dump.size(), FieldCount<CalibrationConfig>());
  EXPECT_EQ(dump["preprocess"].size(), FieldCount<PreprocessConfig>());
  EXPECT_EQ(dump["kernels"].size(), FieldCount<KernelConfig>());
  EXPECT_EQ(dump["neighbors"].size(), FieldCount<NeighborConfig>());
  EXPECT_EQ(dump["plane"].size(), FieldCount<PlaneFitConfig>());
  EXPECT_EQ(dump["homogenize"].size(), FieldCount<HomogenizeConfig>());
  EXPECT_EQ(dump["correspondences"].size(), FieldCount<CorrespondenceConfig>());
  EXPECT_EQ(dump["solver"].size(), FieldCount<SolverConfig>());
  EXPECT_EQ(dump["outer"].size(), FieldCount<OuterLoopConfig>());
  EXPECT_EQ(dump["outer"]["levels"][0].size(), FieldCount<LevelConfig>());
  EXPECT_EQ(dump["observability"].size(), FieldCount<ObservabilityConfig>());
}

TEST(ConfigYaml, RoundTripWithEveryFieldChanged) {
  const CalibrationConfig changed = EveryFieldChanged();
  ASSERT_NO_THROW(Validate(changed));
  // Every value line of the dump differs from the default's.
  const auto a = Lines(DumpConfig(changed));
  const auto b = Lines(DumpConfig(CalibrationConfig{}));
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].back() != ':') {
      EXPECT_NE(a[i], b[i]);
    }
  }
  const CalibrationConfig back = ParseConfig(DumpConfig(changed));
  EXPECT_EQ(DumpConfig(back), DumpConfig(changed));
  EXPECT_EQ(back.seed, changed.seed);
  EXPECT_EQ(back.neighbors.gamma, 0.1 + 0.2);
  EXPECT_EQ(back.plane.min_planarity, changed.plane.min_planarity);
  EXPECT_EQ(back.solver.time_offset, TimeOffsetMode::kOff);
  EXPECT_EQ(back.solver.function_tolerance, 1e-9);
  EXPECT_EQ(back.outer.levels[1].sample_fraction, 0.75);
}

TEST(ConfigYaml, AbsentKeysKeepTheBase) {
  const CalibrationConfig c = ParseConfig("solver:\n  huber_m: 0.1\n", MakeVanillaConfig());
  CalibrationConfig expected = MakeVanillaConfig();
  expected.solver.huber_m = 0.1;
  EXPECT_EQ(DumpConfig(c), DumpConfig(expected));
  EXPECT_EQ(DumpConfig(ParseConfig("")), DumpConfig(CalibrationConfig{}));
  EXPECT_EQ(DumpConfig(ParseConfig("homogenize:\n")), DumpConfig(CalibrationConfig{}));
}

TEST(ConfigYaml, LevelsReplaceTheBaseList) {
  const CalibrationConfig c = ParseConfig("outer:\n  levels:\n    - {voxel_size_m: 3.0}\n");
  ASSERT_EQ(c.outer.levels.size(), 1u);
  EXPECT_EQ(c.outer.levels[0].voxel_size_m, 3.0);
  EXPECT_EQ(c.outer.levels[0].sample_fraction, LevelConfig{}.sample_fraction);
  EXPECT_TRUE(ParseConfig("outer: {levels: []}").outer.levels.empty());
}

TEST(ConfigYaml, UnknownKeysAreRejected) {
  std::string m = ParseError("solver:\n  huber_m: 0.1\n  hubr_m: 0.2\n");
  EXPECT_NE(m.find("unknown key 'solver.hubr_m' at line 3"), std::string::npos) << m;
  EXPECT_NE(m.find("did you mean 'huber_m'?"), std::string::npos) << m;
  m = ParseError("solvr:\n  huber_m: 0.1\n");
  EXPECT_NE(m.find("'solvr'"), std::string::npos) << m;
  EXPECT_NE(m.find("'solver'"), std::string::npos) << m;
  m = ParseError("outer:\n  levels:\n    - voxel: 1.0\n");
  EXPECT_NE(m.find("'outer.levels[0].voxel'"), std::string::npos) << m;
  m = ParseError("kernels:\n  zzzzzzzzzz: 1\n");
  EXPECT_NE(m.find("expected one of: voxel_size_m, min_points_per_voxel"), std::string::npos) << m;
  m = ParseError("seed: 1\nseed: 2\n");
  EXPECT_NE(m.find("duplicate key 'seed' at line 2"), std::string::npos) << m;
}

TEST(ConfigYaml, WrongTypesAreRejected) {
  std::string m = ParseError("solver:\n  huber_m: abc\n");
  EXPECT_NE(m.find("'solver.huber_m' at line 2"), std::string::npos) << m;
  EXPECT_NE(m.find("expected a number"), std::string::npos) << m;
  m = ParseError("neighbors: {k_max: 1.5}");
  EXPECT_NE(m.find("'neighbors.k_max'"), std::string::npos) << m;
  m = ParseError("homogenize: {enabled: maybe}");
  EXPECT_NE(m.find("'homogenize.enabled'"), std::string::npos) << m;
  m = ParseError("seed: -1");
  EXPECT_NE(m.find("'seed'"), std::string::npos) << m;
  m = ParseError("solver:\n  time_offset: sometimes\n");
  EXPECT_NE(m.find("'solver.time_offset' at line 2"), std::string::npos) << m;
  EXPECT_NE(m.find("expected one of: off, on, auto"), std::string::npos) << m;
  m = ParseError("solver: 3");
  EXPECT_NE(m.find("'solver'"), std::string::npos) << m;
  m = ParseError("outer: {levels: {voxel_size_m: 1.0}}");
  EXPECT_NE(m.find("'outer.levels'"), std::string::npos) << m;
  m = ParseError("preprocess:\n  min_range_m:\n");
  EXPECT_NE(m.find("'preprocess.min_range_m' at line 2"), std::string::npos) << m;
  ParseError("- a\n- b\n");
}

TEST(ConfigYaml, ParsedValuesAreValidated) {
  const std::string m = ParseError("neighbors: {k_min: 2}");
  EXPECT_NE(m.find("neighbors.k_min"), std::string::npos) << m;
}

TEST(ConfigYaml, SyntaxAndFileErrors) {
  const std::string m = ParseError("solver: {huber_m: 0.1\n", ErrorCode::kParse);
  EXPECT_NE(m.find("line"), std::string::npos) << m;
  ErrorOf([] { LoadConfig("/nonexistent/limo/config.yaml"); }, ErrorCode::kIo);
  const std::string named =
      ErrorOf([] { ParseConfig("sover: {}", {}, "my.yaml"); }, ErrorCode::kInvalidConfig);
  EXPECT_EQ(named.rfind("my.yaml: ", 0), 0u) << named;
}

TEST(ConfigValidate, RejectsBadValuesNamingTheField) {
  EXPECT_NO_THROW(Validate(CalibrationConfig{}));
  EXPECT_NO_THROW(Validate(MakeVanillaConfig()));
  EXPECT_NE(
      ValidateError([](CalibrationConfig* c) { c->neighbors.k_min = 2; }).find("neighbors.k_min"),
      std::string::npos);
  EXPECT_NE(ValidateError([](CalibrationConfig* c) {
              c->kernels.voxel_size_m = -1.0;
            }).find("kernels.voxel_size_m"),
            std::string::npos);
  EXPECT_NE(
      ValidateError([](CalibrationConfig* c) { c->neighbors.gamma = 1.5; }).find("neighbors.gamma"),
      std::string::npos);
  EXPECT_NE(ValidateError([](CalibrationConfig* c) { c->method = ""; }).find("method"),
            std::string::npos);
  EXPECT_NE(ValidateError([](CalibrationConfig* c) {
              c->outer.levels[1].sample_fraction = 0.0;
            }).find("outer.levels[1].sample_fraction"),
            std::string::npos);
  EXPECT_NE(ValidateError([](CalibrationConfig* c) {
              c->outer.levels[0].max_outer_iterations = 0;
            }).find("outer.levels[0].max_outer_iterations"),
            std::string::npos);
}

}  // namespace
}  // namespace limo
