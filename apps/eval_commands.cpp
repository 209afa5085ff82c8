// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// `limo evaluate`, `limo sweep`, `limo stability`, `limo report` and calibrate's --report: the
// paper's metric and experiments (Sec. V) and the HTML report.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "input.hpp"
#include "limo/core/error.hpp"
#include "limo/eval/evaluate.hpp"
#include "limo/eval/experiments.hpp"
#include "limo/eval/writers.hpp"
#include "limo/io/config_yaml.hpp"
#include "limo/io/result_yaml.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/motor.hpp"
#include "limo/report/report.hpp"

namespace limo::cli {
namespace {

std::string& InvocationText() {
  static std::string text;
  return text;
}

std::string NowIso() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

/// The method's config: limo (default), vanilla, or the paper's LiMo-Calib alone (paper).
CalibrationConfig MethodConfig(const std::string& method, const std::string& config_path) {
  CalibrationConfig c;
  if (method == "vanilla") {
    c = MakeVanillaConfig();
  } else if (method == "paper") {
    c = MakePaperConfig(2.0, 0.7);
  } else if (method != "limo") {
    throw Error(ErrorCode::kInvalidConfig,
                "unknown method '" + method + "' (limo, vanilla or paper)");
  }
  if (!config_path.empty()) c = LoadConfig(config_path, c);
  Validate(c);
  return c;
}

/// The evaluation regions: from a file, or found in the cloud assembled with `reference`.
RegionSelection SelectRegions(const std::string& regions_path,
                              const Scan& scan,
                              const MotorTrajectory& motor,
                              const Rig& reference,
                              const EvaluationConfig& config) {
  std::vector<PlaneRegion> regions;
  if (!regions_path.empty()) {
    regions = ReadRegions(regions_path);
  } else {
    regions = FindPlaneRegions(
        AssembleScan(scan, motor, reference, config.max_encoder_gap_s).points, config);
  }
  if (regions.empty()) {
    throw Error(ErrorCode::kDegenerate,
                "no planar region large enough for the plane-fitting error was found; pick "
                "planes by hand with --regions regions.yaml (boxes in the base frame)");
  }
  return SelectRegionPoints(scan, motor, reference, regions, config);
}

/// A deterministic subsample of the scan assembled with `rig`, for the cloud views.
CloudSample Sample(const Scan& scan, const MotorTrajectory& motor, const Rig& rig) {
  constexpr std::size_t kMaxPoints = 60000;
  const std::size_t stride = std::max<std::size_t>(1, scan.size() / kMaxPoints);
  Scan sub;
  for (std::size_t i = 0; i < scan.size(); i += stride) {
    sub.points.push_back(scan.points[i]);
    sub.times.push_back(scan.times[i]);
  }
  std::vector<std::uint32_t> kept;
  const Scan base = AssembleScan(sub, motor, rig, 0.1, nullptr, &kept);
  CloudSample out;
  std::size_t hint = 0;
  for (std::size_t k = 0; k < base.size(); ++k) {
    out.points.push_back(base.points[k].cast<float>());
    double theta = 0.0, omega = 0.0;
    motor.Interpolate(
        sub.times[kept[k]] + rig.motor.time_offset_s, HUGE_VAL, &theta, &omega, &hint);
    out.motor_angle.push_back(static_cast<float>(theta));
  }
  return out;
}

void PrintEvaluation(const std::vector<RigEvaluation>& ev, const RegionSelection& sel) {
  std::printf(
      "\n  plane-fitting error (mean squared distance to the fitted plane) on %zu regions\n",
      sel.regions.size());
  std::printf("  %-22s %12s %10s", "rig", "mse [m^2]", "rms [mm]");
  const bool truth = !ev.empty() && ev.front().truth_error.has_value();
  if (truth) std::printf(" %10s %10s %8s %8s", "roll err", "pitch err", "x err", "y err");
  std::printf("\n");
  for (const RigEvaluation& e : ev) {
    std::printf(
        "  %-22s %12.4e %10.3f", e.label.c_str(), e.mean_mse_m2, std::sqrt(e.mean_mse_m2) * 1e3);
    if (e.truth_error)
      std::printf(" %9.4f° %9.4f° %6.2fmm %6.2fmm",
                  e.truth_error->roll_deg,
                  e.truth_error->pitch_deg,
                  e.truth_error->x_mm,
                  e.truth_error->y_mm);
    std::printf("\n");
  }
  std::printf("\n  %-8s %8s", "region", "points");
  for (const RigEvaluation& e : ev) std::printf(" %14.14s", e.label.c_str());
  std::printf("   (rms [mm])\n");
  for (std::size_t r = 0; r < sel.regions.size(); ++r) {
    std::printf("  %-8s %8zu", sel.regions[r].name.c_str(), sel.members[r].size());
    for (const RigEvaluation& e : ev) std::printf(" %14.3f", e.regions[r].rms_m * 1e3);
    std::printf("\n");
  }
}

std::unique_ptr<Rig> TruthOf(const std::string& path) {
  return path.empty() ? nullptr : std::make_unique<Rig>(ReadRig(path));
}

void AddRegionsOption(CLI::App* c, std::string* regions) {
  c->add_option("--regions",
                *regions,
                "plane boxes in the base frame (YAML, see docs); default: found automatically");
}

ExperimentProgress Progress(ProgressBar* bar) {
  return [bar](std::size_t done, std::size_t total) {
    bar->Update(static_cast<double>(done) / static_cast<double>(total));
  };
}

/// The first options of an experiment: the data, the initial rig, the truth.
void AddExperimentInput(CLI::App* c, ExperimentOptions* o) {
  o->in.Add(c);
  c->add_option("--rig", o->rig, "initial rig YAML")->required();
  c->add_option("--truth", o->truth, "true rig (simulated data)");
}

/// The last options of an experiment: its parameters and the files it writes.
void AddExperimentOutputs(CLI::App* c,
                          ExperimentOptions* o,
                          const char* config,
                          const char* csv,
                          const char* json,
                          const char* report) {
  c->add_option("--config", o->config, config);
  c->add_option("--csv", o->csv, csv);
  c->add_option("--json", o->json, json);
  c->add_option("--report", o->report, report);
  c->add_flag("--quiet,-q", o->quiet, "print nothing but errors");
}

/// What an experiment runs on.
struct ExperimentData {
  CalibrationConfig config;  ///< limo's parameters with --config, the input window overridden
  Rig rig;                   ///< the initial rig, overridden by the input options
  std::unique_ptr<Rig> truth;
  bool tty = false;  ///< progress bars
  LoadedInput in;
};

ExperimentData LoadExperiment(const ExperimentOptions& o) {
  CheckSources(o.in);
  ExperimentData d;
  d.config = MethodConfig("limo", o.config);
  d.config.input = WithOverrides(d.config.input, o.in);
  d.rig = WithOverrides(ReadRig(o.rig), o.in);
  d.truth = TruthOf(o.truth);
  d.tty = StderrIsTerminal() && !o.quiet;
  d.in = LoadInput(o.in, d.rig, d.config.input, d.tty);
  return d;
}

}  // namespace

bool& Reproducible() {
  static bool on = false;
  return on;
}

void StripWallClock(CalibrationResult* r) {
  if (!Reproducible()) return;
  r->runtime_s = 0.0;
  for (StageTiming& t : r->timings) t.seconds = 0.0;
  for (PassReport& p : r->passes) p.seconds = 0.0;
}

void StripWallClock(SweepResult* s) {
  if (!Reproducible()) return;
  for (SweepCell& c : s->cells) c.runtime_s = 0.0;
}

void StripWallClock(StabilityResult* s) {
  if (!Reproducible()) return;
  for (BatchResult& b : s->results) b.runtime_s = 0.0;
  for (MethodSpread& m : s->spread) m.mean_runtime_s = 0.0;
}

void SetInvocation(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + std::string(argv[i]);
  InvocationText() = s;
}

// ---------------------------------------------------------------------------------------------
// The report of one calibration.
// ---------------------------------------------------------------------------------------------

namespace {

// The report of a calibration of `scan` (the regions, the evaluation, the clouds) and, with
// several recordings, every recording's clouds.
void WriteReportOf(const ReportOptions& o,
                   const std::string& command,
                   const std::string& source,
                   const std::vector<Recording>& recordings,
                   const Scan& scan,
                   const EncoderSamples& encoder,
                   const CalibrationResult& result,
                   const Rig* truth) {
  const MotorTrajectory motor(encoder, result.initial.motor);
  const EvaluationConfig ec;
  // Regions chosen once, in the best cloud available: the truth's, else the calibrated one.
  const Rig& reference = truth ? *truth : result.rig;
  RegionSelection sel;
  try {
    sel = SelectRegions(o.regions, scan, motor, reference, ec);
  } catch (const Error& e) {
    // A scene without large planes still gets its report, without the plane-fitting error.
    if (e.code() != ErrorCode::kDegenerate || !o.regions.empty()) throw;
  }
  std::vector<std::pair<std::string, Rig>> rigs = {{"initial", result.initial},
                                                   {"calibrated", result.rig}};
  ReportInput in;
  in.command = command.empty() ? InvocationText() : command;
  in.source = source;
  in.machine = DescribeMachine();
  in.date = Reproducible() ? "(not recorded: --reproducible)" : NowIso();
  CalibrationResult shown = result;
  StripWallClock(&shown);  // --reproducible
  in.result = &shown;
  in.initial = result.initial;
  in.calibrated = result.rig;
  if (truth) in.truth = *truth;
  in.regions = sel.regions;
  if (!sel.regions.empty()) in.evaluation = EvaluateRigs(scan, motor, sel, rigs, truth, ec);
  in.before = Sample(scan, motor, result.initial);
  in.after = Sample(scan, motor, result.rig);
  for (std::size_t i = 0; recordings.size() > 1 && i < recordings.size(); ++i) {
    const MotorTrajectory m(recordings[i].encoder, result.initial.motor);
    in.recordings.push_back(
        {i < result.recordings.size() ? result.recordings[i].name : recordings[i].name,
         Sample(recordings[i].scan, m, result.initial),
         Sample(recordings[i].scan, m, result.rig)});
  }
  SweepResult sweep;
  StabilityResult stability;
  if (!o.sweep.empty()) {
    sweep = ReadSweepJson(o.sweep);
    in.sweep = &sweep;
  }
  if (!o.stability.empty()) {
    stability = ReadStabilityJson(o.stability);
    in.stability = &stability;
  }
  WriteReport(o.path, in);
}

}  // namespace

void WriteRunReport(const ReportOptions& o,
                    const std::string& command,
                    const std::string& source,
                    const Scan& scan,
                    const EncoderSamples& encoder,
                    const CalibrationResult& result,
                    const Rig* truth) {
  WriteReportOf(o, command, source, {}, scan, encoder, result, truth);
}

void WriteRunReport(const ReportOptions& o,
                    const std::string& command,
                    const std::string& source,
                    const std::vector<Recording>& recordings,
                    const CalibrationResult& result,
                    const Rig* truth) {
  WriteReportOf(o,
                command,
                source,
                recordings,
                recordings.front().scan,
                recordings.front().encoder,
                result,
                truth);
}

// ---------------------------------------------------------------------------------------------
// evaluate
// ---------------------------------------------------------------------------------------------

void AddEvaluate(CLI::App* app, EvaluateOptions* o) {
  CLI::App* c = app->add_subcommand(
      "evaluate", "the plane-fitting error of one or more rigs on the same planar regions");
  o->in.Add(c);
  c->add_option("--rig",
                o->rigs,
                "rig or result YAML; repeat for several (e.g. initial, vanilla, "
                "limo)")
      ->required();
  c->add_option("--label", o->labels, "a name per --rig (default: the file names)");
  c->add_option(
      "--truth", o->truth, "true rig (simulated data): also the errors in roll, pitch, x, y");
  AddRegionsOption(c, &o->regions);
  c->add_option("--save-regions", o->save_regions, "write the regions used (YAML)");
  c->add_option("--csv", o->csv, "write per-region errors as CSV");
  c->add_option("--json", o->json, "write the evaluation as JSON");
  c->add_option("--config", o->config, "parameter YAML (for the input window)");
}

int RunEvaluate(const EvaluateOptions& o) {
  CheckSources(o.in);
  if (!o.labels.empty() && o.labels.size() != o.rigs.size())
    throw Error(ErrorCode::kInvalidConfig, "give one --label per --rig");
  CalibrationConfig config = MethodConfig("limo", o.config);
  config.input = WithOverrides(config.input, o.in);
  std::vector<std::pair<std::string, Rig>> rigs;
  for (std::size_t i = 0; i < o.rigs.size(); ++i) {
    const std::string label =
        o.labels.empty() ? std::filesystem::path(o.rigs[i]).stem().string() : o.labels[i];
    rigs.emplace_back(label, WithOverrides(ReadRig(o.rigs[i]), o.in));
  }
  const MotorModel& m0 = rigs.front().second.motor;
  for (const auto& [label, rig] : rigs) {
    if (rig.motor.sign != m0.sign || rig.motor.units != m0.units ||
        rig.motor.offset_rad != m0.offset_rad || rig.motor.counts_per_rev != m0.counts_per_rev)
      throw Error(ErrorCode::kInvalidInput,
                  "rig '" + label + "' has another motor model (sign, units, offset) than '" +
                      rigs.front().first + "': the rigs must describe the same encoder");
  }
  const std::unique_ptr<Rig> truth = TruthOf(o.truth);
  const LoadedInput in = LoadInput(o.in, rigs.front().second, config.input, StderrIsTerminal());
  const MotorTrajectory motor(in.encoder, m0);
  const EvaluationConfig ec;
  const Rig& reference = truth ? *truth : rigs.back().second;
  const RegionSelection sel = SelectRegions(o.regions, in.scan, motor, reference, ec);
  if (!o.save_regions.empty()) WriteRegions(o.save_regions, sel.regions);
  const std::vector<RigEvaluation> ev = EvaluateRigs(in.scan, motor, sel, rigs, truth.get(), ec);
  std::printf("limo evaluate: %s (%zu points; regions %s in the cloud of '%s')\n",
              in.source.c_str(),
              in.scan.size(),
              o.regions.empty() ? "found" : "read",
              truth ? "truth" : rigs.back().first.c_str());
  PrintEvaluation(ev, sel);
  if (!o.csv.empty()) WriteEvaluationCsv(o.csv, ev);
  if (!o.json.empty()) WriteEvaluationJson(o.json, ev);
  return kExitOk;
}

// ---------------------------------------------------------------------------------------------
// sweep
// ---------------------------------------------------------------------------------------------

void AddSweep(CLI::App* app, SweepOptions* o) {
  CLI::App* c = app->add_subcommand(
      "sweep",
      "voxel size x planarity threshold grid: plane-fitting error and runtime per cell "
      "(the paper's Figs. 4 and 5)");
  AddExperimentInput(c, o);
  c->add_option("--voxels", o->voxels, "voxel sizes [m] (default 0.5 1 1.5 2 2.5 3)")
      ->delimiter(',');
  c->add_option("--planarities", o->planarities, "planarity thresholds (default 0.3 .. 0.9)")
      ->delimiter(',');
  AddRegionsOption(c, &o->regions);
  AddExperimentOutputs(c,
                       o,
                       "base parameter YAML",
                       "write the grid as CSV",
                       "write the grid as JSON (for limo report --sweep)",
                       "also write an HTML report with the heat maps");
}

int RunSweep(const SweepOptions& o) {
  const ExperimentData d = LoadExperiment(o);
  const MotorTrajectory motor(d.in.encoder, d.rig.motor);
  // The regions come from the best cloud available: the truth, or a default calibration.
  const CalibrationResult reference = Calibrate(d.in.scan, d.in.encoder, d.rig, d.config);
  const EvaluationConfig ec;
  const RegionSelection sel =
      SelectRegions(o.regions, d.in.scan, motor, d.truth ? *d.truth : reference.rig, ec);
  SweepConfig sc;
  if (!o.voxels.empty()) sc.voxel_sizes_m = o.voxels;
  if (!o.planarities.empty()) sc.planarities = o.planarities;
  ProgressBar bar("sweep", d.tty);
  SweepResult s = RunSweep(
      d.in.scan, d.in.encoder, d.rig, d.config, sc, sel, d.truth.get(), ec, Progress(&bar));
  bar.Clear();
  StripWallClock(&s);
  if (!o.quiet) {
    std::printf("limo sweep: %s, %zu regions; plane-fitting error [m^2] / runtime [s]\n",
                d.in.source.c_str(),
                sel.regions.size());
    std::printf("  %-10s", "voxel \\ p");
    for (double p : s.planarities) std::printf(" %17.2f", p);
    std::printf("\n");
    for (std::size_t v = 0; v < s.voxel_sizes_m.size(); ++v) {
      std::printf("  %-8.2f m", s.voxel_sizes_m[v]);
      for (std::size_t p = 0; p < s.planarities.size(); ++p) {
        const SweepCell& c = s.at(v, p);
        if (c.ok) {
          std::printf("   %9.3e/%5.2f", c.mse_m2, c.runtime_s);
        } else {
          std::printf(" %17s", "failed");
        }
      }
      std::printf("\n");
    }
  }
  if (!o.csv.empty()) WriteSweepCsv(o.csv, s);
  if (!o.json.empty()) WriteSweepJson(o.json, s);
  if (!o.report.empty()) {
    ReportOptions ro;
    ro.path = o.report;
    ro.regions = o.regions;
    const std::string tmp = o.report + ".sweep.json";
    WriteSweepJson(tmp, s);
    ro.sweep = tmp;
    WriteRunReport(ro, "", d.in.source, d.in.scan, d.in.encoder, reference, d.truth.get());
    std::filesystem::remove(tmp);
  }
  return kExitOk;
}

// ---------------------------------------------------------------------------------------------
// stability
// ---------------------------------------------------------------------------------------------

void AddStability(CLI::App* app, StabilityOptions* o) {
  CLI::App* c =
      app->add_subcommand("stability",
                          "split the scan into consecutive batches and calibrate each alone (the "
                          "paper's Figs. 6 and 7)");
  AddExperimentInput(c, o);
  c->add_option("--batches", o->batches, "number of consecutive batches")->capture_default_str();
  c->add_option("--methods", o->methods, "methods: limo, vanilla, paper")->delimiter(',');
  AddExperimentOutputs(c,
                       o,
                       "parameter YAML applied to every method",
                       "write one row per batch and method as CSV",
                       "write the results as JSON (for limo report --stability)",
                       "also write an HTML report with the stability plots");
}

int RunStability(const StabilityOptions& o) {
  const ExperimentData d = LoadExperiment(o);
  std::vector<std::pair<std::string, CalibrationConfig>> methods;
  for (const std::string& m : o.methods) methods.emplace_back(m, MethodConfig(m, o.config));
  ProgressBar bar("stability", d.tty);
  StabilityResult s = RunStability(
      d.in.scan, d.in.encoder, d.rig, methods, o.batches, d.truth.get(), Progress(&bar));
  bar.Clear();
  StripWallClock(&s);
  if (!o.quiet) {
    std::printf("limo stability: %s, %d batches of about %zu points\n",
                d.in.source.c_str(),
                s.batches,
                d.in.scan.size() / static_cast<std::size_t>(s.batches));
    std::printf("  %-8s %7s %11s %11s %9s %9s %10s\n",
                "method",
                "batches",
                "roll sd",
                "pitch sd",
                "x sd",
                "y sd",
                "runtime");
    for (const MethodSpread& m : s.spread)
      std::printf("  %-8s %7zu %10.4f° %10.4f° %7.2fmm %7.2fmm %9.3fs\n",
                  m.method.c_str(),
                  m.batches,
                  m.roll_std_deg,
                  m.pitch_std_deg,
                  m.x_std_mm,
                  m.y_std_mm,
                  m.mean_runtime_s);
    for (const BatchResult& b : s.results)
      if (!b.ok)
        std::printf("  %s batch %d failed: %s\n", b.method.c_str(), b.batch, b.error.c_str());
  }
  if (!o.csv.empty()) WriteStabilityCsv(o.csv, s);
  if (!o.json.empty()) WriteStabilityJson(o.json, s);
  if (!o.report.empty()) {
    const CalibrationResult whole =
        Calibrate(d.in.scan, d.in.encoder, d.rig, methods.front().second);
    ReportOptions ro;
    ro.path = o.report;
    const std::string tmp = o.report + ".stability.json";
    WriteStabilityJson(tmp, s);
    ro.stability = tmp;
    WriteRunReport(ro, "", d.in.source, d.in.scan, d.in.encoder, whole, d.truth.get());
    std::filesystem::remove(tmp);
  }
  return kExitOk;
}

// ---------------------------------------------------------------------------------------------
// report
// ---------------------------------------------------------------------------------------------

void AddReport(CLI::App* app, ReportCommandOptions* o) {
  CLI::App* c = app->add_subcommand(
      "report", "the HTML report of a saved calibration result (with its data)");
  o->in.Add(c);
  c->add_option("--result", o->result, "result YAML of limo calibrate")->required();
  c->add_option("--truth", o->truth, "true rig (simulated data)");
  c->add_option("--sweep", o->report.sweep, "limo sweep --json output to include");
  c->add_option("--stability", o->report.stability, "limo stability --json output to include");
  AddRegionsOption(c, &o->report.regions);
  c->add_option("--output,-o", o->report.path, "the HTML file")->required();
}

int RunReport(const ReportCommandOptions& o) {
  CheckSources(o.in);
  const CalibrationResult result = ReadResult(o.result);
  CalibrationConfig window;
  window.input = WithOverrides(window.input, o.in);
  const Rig rig = WithOverrides(result.initial, o.in);
  const LoadedInput in = LoadInput(o.in, rig, window.input, StderrIsTerminal());
  const std::unique_ptr<Rig> truth = TruthOf(o.truth);
  WriteRunReport(o.report, "", in.source, in.scan, in.encoder, result, truth.get());
  std::printf("wrote %s\n", o.report.path.c_str());
  return kExitOk;
}

}  // namespace limo::cli
