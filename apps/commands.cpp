// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "commands.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "input.hpp"
#include "limo/bag/bag.hpp"
#include "limo/core/format.hpp"
#include "limo/core/units.hpp"
#include "limo/io/config_yaml.hpp"
#include "limo/io/export.hpp"
#include "limo/io/files.hpp"
#include "limo/io/result_yaml.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/motor.hpp"

namespace limo::cli {

namespace {

CalibrationConfig BuildConfig(const CalibrateOptions& o) {
  if (o.method != "limo" && o.method != "vanilla")
    throw Error(ErrorCode::kInvalidConfig, "--method must be limo or vanilla, got " + o.method);
  CalibrationConfig c = o.method == "vanilla" ? MakeVanillaConfig() : CalibrationConfig{};
  if (!o.config.empty()) c = LoadConfig(o.config, c);
  if (o.threads >= 0) c.solver.threads = o.threads;
  if (o.seed >= 0) c.seed = static_cast<std::uint64_t>(o.seed);
  if (!o.time_offset.empty()) FromString(o.time_offset, &c.solver.time_offset);
  Validate(c);
  return c;
}

// The truth expressed in the result's gauge (yaw and z of the initial rig).
Extrinsic TruthInGauge(const Extrinsic& truth, const Extrinsic& initial) {
  const Eigen::Matrix3d G = RotZ(initial.yaw_rad - truth.yaw_rad);
  Extrinsic e = Extrinsic::FromRotation(G * truth.Rotation(), G * truth.translation);
  e.translation.z() = initial.translation.z();
  return e;
}

void PrintRow(const char* name,
              double initial,
              double value,
              double sigma,
              const std::string& verdict,
              const double* truth,
              int decimals) {
  std::printf("  %-15s %12.*f %12.*f %10.*f  %-13s",
              name,
              decimals,
              initial,
              decimals,
              value,
              decimals,
              sigma,
              verdict.c_str());
  if (truth) std::printf(" %12.*f %+11.*f", decimals, *truth, decimals, value - *truth);
  std::printf("\n");
}

void PrintResult(const CalibrationResult& r, const Rig* truth_rig) {
  const Extrinsic& e = r.rig.extrinsic;
  const Extrinsic& i = r.initial.extrinsic;
  Extrinsic t;
  if (truth_rig) t = TruthInGauge(truth_rig->extrinsic, i);
  const auto& u = r.uncertainty;
  const auto sd = [&](std::size_t k) { return k < u.stddev.size() ? u.stddev[k] : NAN; };
  const auto vd = [&](std::size_t k) {
    return k < u.verdict.size() ? ToString(u.verdict[k]) : "n/a";
  };
  std::printf("\n  %-15s %12s %12s %10s  %-13s",
              "parameter",
              "initial",
              "calibrated",
              "1-sigma",
              "observability");
  if (truth_rig) std::printf(" %12s %11s", "truth", "error");
  std::printf("\n");
  const double tv[4] = {
      t.roll_rad * kRadToDeg, t.pitch_rad * kRadToDeg, t.translation.x(), t.translation.y()};
  PrintRow("roll [deg]",
           i.roll_rad * kRadToDeg,
           e.roll_rad * kRadToDeg,
           sd(0),
           vd(0),
           truth_rig ? &tv[0] : nullptr,
           4);
  PrintRow("pitch [deg]",
           i.pitch_rad * kRadToDeg,
           e.pitch_rad * kRadToDeg,
           sd(1),
           vd(1),
           truth_rig ? &tv[1] : nullptr,
           4);
  PrintRow(
      "x [m]", i.translation.x(), e.translation.x(), sd(2), vd(2), truth_rig ? &tv[2] : nullptr, 5);
  PrintRow(
      "y [m]", i.translation.y(), e.translation.y(), sd(3), vd(3), truth_rig ? &tv[3] : nullptr, 5);
  if (r.time_offset_estimated) {
    const double tt = truth_rig ? truth_rig->motor.time_offset_s : 0.0;
    PrintRow("time offset [s]",
             r.initial.motor.time_offset_s,
             r.rig.motor.time_offset_s,
             sd(4),
             vd(4),
             truth_rig ? &tt : nullptr,
             5);
  }
  std::printf("  yaw %.4f deg and z %.4f m held at their initial values (gauge freedoms)\n",
              e.yaw_rad * kRadToDeg,
              e.translation.z());
  std::printf("  time offset: %s\n", r.time_offset_note.c_str());
  std::printf("  points %zu used of %zu, primitives %zu of %zu planar, residuals %zu\n",
              r.used_points,
              r.input_points,
              r.selected,
              r.planes,
              r.residuals);
  std::printf("  dropped: %zu out of range, %zu without encoder, %zu too fast, %zu in crop boxes\n",
              r.dropped_range,
              r.dropped_no_encoder,
              r.dropped_speed,
              r.dropped_crop);
  const double moved = r.passes.empty() ? 0.0 : r.passes.back().step_sigmas;
  std::printf(
      "  final-level cost %.6g -> %.6g, %d passes, %d solver iterations, %s (last pass moved "
      "%.2f sigma), %.3f s\n",
      r.initial_cost,
      r.final_cost,
      r.outer_iterations,
      r.solver_iterations,
      r.converged ? "converged" : "NOT converged: stopped at the pass limit",
      moved,
      r.runtime_s);
  if (r.starts.total > 1)
    std::printf(
        "  starts: %d of %d agreed (first level from the initial guess and %d displaced "
        "ones%s), start %d went on\n",
        r.starts.agreed,
        r.starts.total,
        r.starts.total - 1,
        r.starts.confirmed > 0
            ? Format("; %d of them only after the finer levels", r.starts.confirmed).c_str()
            : "",
        r.starts.chosen + 1);
  std::printf("  verdict: %s\n", ToString(r.verdict));
  for (const auto& h : r.hints) std::printf("  hint: %s\n", h.c_str());
  for (const auto& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
}

void WriteDeskewed(const std::string& path,
                   const Scan& scan,
                   const EncoderSamples& encoder,
                   const Rig& rig) {
  const MotorTrajectory motor(encoder, rig.motor);
  WritePointCloud(path, AssembleScan(scan, motor, rig, HUGE_VAL), CloudFormat::kPcdBinary);
}

bool Unconstrained(const CalibrationResult& r) { return r.verdict == Verdict::kDegenerate; }

}  // namespace

int ExitCodeOf(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidConfig:
      return kExitConfig;
    case ErrorCode::kIo:
      return kExitIo;
    case ErrorCode::kParse:
      return kExitParse;
    case ErrorCode::kInvalidInput:
      return kExitInput;
    case ErrorCode::kDegenerate:
      return kExitDegenerate;
    case ErrorCode::kNotConverged:
      return kExitNotConverged;
  }
  return kExitInternal;
}

void AddCalibrate(CLI::App* app, CalibrateOptions* o) {
  CLI::App* c = app->add_subcommand(
      "calibrate",
      "calibrate T_motor_lidar from one scan (a bag, or a point file + encoder CSV), or jointly "
      "from several recordings of the rig (repeat --points/--encoder and --bag)");
  o->in.Add(c);
  c->add_option("--rig", o->rig, "initial rig YAML (extrinsic + motor); a result file works too")
      ->required();
  c->add_option("--output,-o", o->output, "write the calibrated rig and report (YAML)");
  c->add_option("--method", o->method, "limo (default) or vanilla (the paper's baseline)")
      ->check(CLI::IsMember({"limo", "vanilla"}));
  c->add_option("--config", o->config, "parameter YAML (see config/default.yaml)");
  c->add_option("--time-offset", o->time_offset, "estimate the encoder time offset: auto|on|off")
      ->check(CLI::IsMember({"auto", "on", "off"}));
  c->add_option("--truth", o->truth, "true rig YAML: print the error of the result");
  c->add_option("--deskewed", o->deskewed, "write the base-frame cloud under the result (PCD)");
  c->add_option("--report", o->report.path, "write a self-contained HTML report of the run");
  c->add_option(
      "--report-sweep", o->report.sweep, "include a limo sweep --json file in the report");
  c->add_option("--report-stability",
                o->report.stability,
                "include a limo stability --json file in the report");
  c->add_option("--regions",
                o->report.regions,
                "report: plane boxes for the plane-fitting error (default: found automatically)");
  c->add_option("--threads", o->threads, "worker threads (0: all cores)");
  c->add_option("--seed", o->seed, "seed of every random choice");
  c->add_flag("--verbose,-v", o->verbose, "print each stage's counts and time");
  c->add_flag("--quiet,-q", o->quiet, "print nothing but errors");
}

// What each recording of a joint calibration contributes: its share of the information per
// parameter, and the 1-sigma and verdict it would give alone.
void PrintRecordings(const CalibrationResult& r) {
  if (r.recordings.size() < 2) return;
  const Uncertainty& u = r.uncertainty;
  std::printf(
      "\n  what each recording contributes (share of the joint information; 1-sigma "
      "alone):\n  %-28s %9s %7s",
      "recording",
      "points",
      "turn");
  for (const Parameter p : u.parameters) std::printf(" %21s", ToString(p));
  std::printf("\n");
  for (const RecordingReport& rec : r.recordings) {
    std::string name = rec.name;
    if (name.size() > 28) name = "..." + name.substr(name.size() - 25);
    std::printf("  %-28s %9zu %3.0f deg", name.c_str(), rec.used_points, rec.rotation_deg);
    for (std::size_t i = 0; i < u.parameters.size(); ++i) {
      if (i >= rec.information_share.size()) {
        std::printf(" %21s", "n/a");
        continue;
      }
      const double sd = rec.stddev_alone[i];
      const double shown = i < 2 ? sd : sd * 1e3;  // deg; m -> mm, s -> ms
      const char* unit = i < 2 ? "deg" : u.parameters[i] == Parameter::kTimeOffset ? "ms" : "mm";
      std::printf(" %4.0f%% %s",
                  100.0 * rec.information_share[i],
                  std::isfinite(sd) ? Format("%9.4f %-3s", shown, unit).c_str()
                                    : Format("%9s %-3s", "inf", "").c_str());
      std::printf("%c",
                  rec.verdict_alone[i] == ParameterVerdict::kOk     ? ' '
                  : rec.verdict_alone[i] == ParameterVerdict::kWeak ? 'w'
                                                                    : 'u');
    }
    std::printf("\n");
  }
  std::printf("  (w: weak alone, u: unconstrained alone)\n");
}

// --deskewed with several recordings: one file per recording, <stem>-<i><ext>.
std::string DeskewedPath(const std::string& path, std::size_t index, std::size_t count) {
  if (count < 2) return path;
  const std::filesystem::path p(path);
  return (p.parent_path() /
          (p.stem().string() + "-" + std::to_string(index + 1) + p.extension().string()))
      .string();
}

int RunCalibrate(const CalibrateOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<InputOptions> inputs = o.in.Split();
  CalibrationConfig config = BuildConfig(o);
  const InputConfig input_config = config.input;
  config.input = WithOverrides(input_config, inputs.front());
  Validate(config);
  const Rig rig_file = ReadRig(o.rig);
  // The result's rig carries the first recording's stream settings.
  const Rig rig = WithOverrides(rig_file, inputs.front());
  const bool tty = StderrIsTerminal();
  std::vector<Recording> recordings;
  std::string source, details;
  for (const InputOptions& io : inputs) {
    LoadedInput in = LoadInput(
        io, WithOverrides(rig_file, io), WithOverrides(input_config, io), tty && !o.quiet);
    source += (source.empty() ? "" : ", ") + in.source;
    details += (details.empty() ? "" : "\n") + in.details;
    recordings.push_back({std::move(in.scan), std::move(in.encoder), in.source});
  }
  const double load_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (o.verbose) std::cerr << details << " in " << load_s << " s\n";
  LogCallback log;
  if (o.verbose) {
    log = [](const std::string& line) { std::cerr << line << "\n"; };
  } else if (tty && !o.quiet) {
    log = [](const std::string& line) {
      if (line.rfind("level", 0) == 0) std::cerr << "\r" << line << "   " << std::flush;
    };
  }
  CalibrationResult result = Calibrate(recordings, rig, config, log);
  if (tty && !o.quiet && !o.verbose) std::cerr << "\r" << std::string(60, ' ') << "\r";
  std::unique_ptr<Rig> truth;
  if (!o.truth.empty()) truth = std::make_unique<Rig>(ReadRig(o.truth));
  if (!o.quiet) {
    std::printf("limo calibrate (%s): %s\n", config.method.c_str(), source.c_str());
    PrintResult(result, truth.get());
    PrintRecordings(result);
    if (o.verbose) {
      std::printf("  sensitivity (information per residual):");
      for (std::size_t i = 0; i < result.uncertainty.sensitivity.size(); ++i)
        std::printf(" %s %.3g;",
                    ToString(result.uncertainty.parameters[i]),
                    result.uncertainty.sensitivity[i]);
      std::printf("\n");
      std::printf("  stage times:");
      for (const auto& s : result.timings) std::printf(" %s %.3f s;", s.name.c_str(), s.seconds);
      std::printf(" file loading %.3f s\n", load_s);
    }
  }
  StripWallClock(&result);  // --reproducible: the files carry no run times
  if (!o.output.empty()) {
    WriteResult(o.output, result, config);
    if (!o.quiet) std::printf("  wrote %s\n", o.output.c_str());
  }
  for (std::size_t i = 0; !o.deskewed.empty() && i < recordings.size(); ++i)
    WriteDeskewed(DeskewedPath(o.deskewed, i, recordings.size()),
                  recordings[i].scan,
                  recordings[i].encoder,
                  result.rig);
  if (!o.report.path.empty()) {
    WriteRunReport(o.report, "", source, recordings, result, truth.get());
    if (!o.quiet) std::printf("  wrote %s\n", o.report.path.c_str());
  }
  if (Unconstrained(result)) {
    std::cerr << "limo: degenerate: the scene does not constrain every parameter; the result "
                 "says so and must not be used as it is (see the hints above)\n";
    return kExitUnconstrained;
  }
  return kExitOk;
}

void AddSimulate(CLI::App* app, SimulateOptions* o) {
  CLI::App* c = app->add_subcommand("simulate", "write a simulated scan, encoder and true rig");
  c->add_option("--out", o->out, "output directory")->capture_default_str();
  c->add_option("--scene", o->scene, "room | trees | pipes | real | floor | corridor")
      ->capture_default_str();
  c->add_option("--real-scan", o->config.real_scan_path, "scene from a real scan (scene real)");
  c->add_option("--format",
                o->format,
                "pcd-ascii | pcd-binary | pcd-binary-compressed | ply-ascii | ply-binary")
      ->capture_default_str();
  c->add_option("--points", o->config.num_points, "returns to simulate")->capture_default_str();
  c->add_option("--seed", o->config.seed, "scene, truth and noise seed")->capture_default_str();
  CLI::Option* rpm = c->add_option(
      "--speed-rpm", o->speed_rpm, "motor speed [rev/min] (default 24: 1 turn/2.5 s)");
  c->add_option("--speed", o->config.motor_speed_rad_s, "mean motor speed [rad/s]")
      ->capture_default_str()
      ->excludes(rpm);
  c->add_option("--ripple", o->config.speed_ripple, "relative speed ripple amplitude, in [0, 1)")
      ->capture_default_str();
  c->add_option("--ripple-hz", o->config.speed_ripple_hz, "speed ripple frequency [Hz]")
      ->capture_default_str();
  c->add_option("--range-noise", o->config.range_noise_m, "1-sigma range noise [m]")
      ->capture_default_str();
  c->add_option("--angular-noise", o->config.angular_noise_deg, "1-sigma beam noise [deg]")
      ->capture_default_str();
  c->add_option("--outliers", o->config.outlier_fraction, "outlier fraction")
      ->capture_default_str();
  c->add_option("--dust", o->config.dust_fraction, "share of returns on airborne dust, 0.3-4 m")
      ->capture_default_str();
  c->add_option(
       "--multipath", o->config.multipath_fraction, "share of returns lengthened by 0.2-3 m")
      ->capture_default_str();
  c->add_option("--people", o->config.people, "people walking through the scene at 1.2 m/s")
      ->capture_default_str();
  c->add_flag("--robot-body", o->config.robot_body, "a quadruped's body and legs under the motor");
  c->add_option("--encoder-rate", o->config.encoder_rate_hz, "encoder rate [Hz]")
      ->capture_default_str();
  c->add_option("--encoder-counts", o->config.encoder_counts_per_rev, "counts per turn (0: none)")
      ->capture_default_str();
  c->add_option("--encoder-jitter",
                o->config.encoder_jitter_s,
                "encoder sample-time jitter, uniform +- [s] (< 1/4 of the period)")
      ->capture_default_str();
  c->add_flag_function(
      "--encoder-accumulates",
      [o](std::int64_t) { o->config.encoder_wraps = false; },
      "the raw encoder angle accumulates over turns (default: wraps at one turn)");
  c->add_option(
       "--encoder-sign", o->config.motor.sign, "sign of the recorded encoder angle: 1 | -1")
      ->check(CLI::IsMember({1, -1}))
      ->capture_default_str();
  c->add_option_function<double>(
      "--encoder-offset",
      [o](double deg) { o->config.motor.offset_rad = deg * kPi / 180.0; },
      "offset of the recorded encoder angle [deg] (default 0)");
  c->add_option("--time-offset", o->config.encoder_time_offset_s, "true encoder time offset [s]")
      ->capture_default_str();
  c->add_option("--units", o->units, "encoder units written: rad | deg | counts")
      ->capture_default_str();
  c->add_option(
       "--max-angle-offset", o->config.max_angle_offset_deg, "truth roll/pitch offset bound [deg]")
      ->capture_default_str();
  c->add_option(
       "--max-translation-offset", o->config.max_translation_offset_m, "truth x/y offset bound [m]")
      ->capture_default_str();
  c->add_option("--min-angle-offset",
                o->config.min_angle_offset_deg,
                "least truth |roll|, |pitch| offset [deg] (> 0: random sign times a magnitude in "
                "[min, max])")
      ->capture_default_str();
  c->add_option(
       "--min-translation-offset",
       o->config.min_translation_offset_m,
       "least truth |x|, |y| offset [m] (> 0: random sign times a magnitude in [min, max])")
      ->capture_default_str();
  // The nominal rig the truth offsets are drawn around (written as initial.yaml).
  const std::pair<const char*, double*> kNominalAngles[] = {
      {"--nominal-roll", &o->config.nominal.roll_rad},
      {"--nominal-pitch", &o->config.nominal.pitch_rad},
      {"--nominal-yaw", &o->config.nominal.yaw_rad}};
  for (const auto& [name, rad] : kNominalAngles) {
    c->add_option_function<double>(
        name,
        [rad = rad](double deg) { *rad = deg * kPi / 180.0; },
        std::string("nominal ") + (name + 10) + " of the mount [deg] (default " +
            std::to_string(static_cast<int>(std::lround(*rad * 180.0 / kPi))) + ")");
  }
  c->add_option("--nominal-x", o->config.nominal.translation.x(), "nominal x of the mount [m]")
      ->capture_default_str();
  c->add_option("--nominal-y", o->config.nominal.translation.y(), "nominal y of the mount [m]")
      ->capture_default_str();
  c->add_option("--nominal-z", o->config.nominal.translation.z(), "nominal z of the mount [m]")
      ->capture_default_str();
  c->add_option("--vibration-angle",
                o->config.vibration_deg,
                "1-sigma mount vibration in roll/pitch, 20-80 Hz [deg]")
      ->capture_default_str();
  c->add_option("--vibration-translation",
                o->config.vibration_m,
                "1-sigma mount vibration in translation [m]")
      ->capture_default_str();
  // Sensor.
  c->add_option("--point-rate", o->config.point_rate_hz, "LiDAR firing rate [Hz]")
      ->capture_default_str();
  c->add_option("--replay-azimuth-step",
                o->config.replay_azimuth_step_deg,
                "azimuth turn of each replay of the beam table [deg]")
      ->capture_default_str();
  c->add_option(
      "--beam-table", o->config.beam_table_path, "Livox beam table CSV (default: the Mid-360's)");
  c->add_option("--min-range", o->config.min_range_m, "sensor blind zone [m]")
      ->capture_default_str();
  c->add_option("--max-range", o->config.max_range_m, "no return beyond this range [m]")
      ->capture_default_str();
  c->add_option("--start-time", o->config.start_time_s, "absolute time of the first firing [s]")
      ->capture_default_str();
  // Scene.
  c->add_option("--room-length-min", o->config.room_length_min_m, "room scene: least length [m]")
      ->capture_default_str();
  c->add_option("--room-length-max", o->config.room_length_max_m, "room scene: greatest length [m]")
      ->capture_default_str();
  c->add_option("--room-width-min", o->config.room_width_min_m, "room scene: least width [m]")
      ->capture_default_str();
  c->add_option("--room-width-max", o->config.room_width_max_m, "room scene: greatest width [m]")
      ->capture_default_str();
  c->add_option("--room-height-min", o->config.room_height_min_m, "room scene: least height [m]")
      ->capture_default_str();
  c->add_option("--room-height-max", o->config.room_height_max_m, "room scene: greatest height [m]")
      ->capture_default_str();
  c->add_option("--room-sensor-offset",
                o->config.room_sensor_offset_fraction,
                "room scene: how far off the centre the sensor may stand, as a fraction of (half "
                "size - 2.5 m) per axis, in [0, 1]")
      ->capture_default_str();
  c->add_option("--roughness",
                o->config.surface_roughness_m,
                "1-sigma roughness of every surface, along its normal [m] (0: ideal surfaces)")
      ->capture_default_str();
  c->add_option("--roughness-length",
                o->config.surface_roughness_length_m,
                "correlation length of the surface roughness [m]")
      ->capture_default_str();
  c->add_option("--real-min-range",
                o->config.real_min_range_m,
                "scene real: scan points closer than this are dropped [m]")
      ->capture_default_str();
  c->add_option("--real-voxel",
                o->config.real_voxel_m,
                "scene real: one surfel per occupied voxel of this size [m]")
      ->capture_default_str();
  c->add_option("--real-surfel-radius",
                o->config.real_surfel_radius_factor,
                "scene real: surfel disc radius / --real-voxel")
      ->capture_default_str();
  c->add_flag_function(
      "--real-no-floor",
      [o](std::int64_t) { o->config.real_fill_floor = false; },
      "scene real: do not add a floor disc under the sensor");
  c->add_option("--bag",
                o->bag,
                "also write the recording as a bag: .bag ROS 1, .mcap / .db3 one rosbag2 storage "
                "file, any other name a rosbag2 directory (MCAP unless --bag-format says)");
  c->add_option("--bag-format", o->bag_format, "auto | ros1 | mcap | sqlite3 (auto: from the name)")
      ->check(CLI::IsMember({"auto", "ros1", "mcap", "sqlite3"}))
      ->capture_default_str();
  c->add_option(
       "--bag-lidar", o->bag_lidar, "bag LiDAR type: livox (driver2) | livox1 | pointcloud2")
      ->check(CLI::IsMember({"livox", "livox1", "pointcloud2"}))
      ->capture_default_str();
  c->add_option(
       "--bag-motor",
       o->bag_motor,
       "bag motor type: string | jointstate | float64 | float32 | stampedint (sets --units)")
      ->check(CLI::IsMember({"string", "jointstate", "float64", "float32", "stampedint"}))
      ->capture_default_str();
  c->add_flag("--quiet,-q", o->quiet, "print nothing but errors");
}

namespace {

/// The encoder units a bag's motor message type records.
std::string BagUnits(const std::string& motor) {
  if (motor == "string") return "deg";
  if (motor == "stampedint") return "counts";
  return "rad";
}

SimulatedBagOptions BagOptions(const SimulateOptions& o) {
  SimulatedBagOptions b;
  if (o.bag_lidar == "pointcloud2") {
    b.lidar = LidarMessageType::kPointCloud2;
  } else if (o.bag_lidar == "livox1") {
    b.lidar_datatype = "livox_ros_driver/CustomMsg";
  }
  const std::pair<const char*, std::pair<MotorMessageType, const char*>> kMotors[] = {
      {"string", {MotorMessageType::kString, "/rotorpos"}},
      {"jointstate", {MotorMessageType::kJointState, "/joint_states"}},
      {"float64", {MotorMessageType::kFloat64, "/motor/angle"}},
      {"float32", {MotorMessageType::kFloat32, "/motor/angle"}},
      {"stampedint", {MotorMessageType::kStampedInt, "/rotor_encoder"}}};
  for (const auto& [name, spec] : kMotors) {
    if (o.bag_motor == name) {
      b.motor = spec.first;
      b.motor_topic = spec.second;
    }
  }
  if (o.bag_format != "auto") {
    bag::StorageFormat f{};
    bag::StorageFormatFromString(o.bag_format, &f);
    b.format = f;
  }
  return b;
}

struct SimulatedFiles {
  std::string points, encoder, truth, initial;
};

SimulatedFiles WriteSimulation(const SimulateOptions& o) {
  SimulationConfig sc = o.config;
  sc.scene = SceneKindFromString(o.scene);
  if (o.speed_rpm >= 0.0) sc.motor_speed_rad_s = o.speed_rpm * 2.0 * kPi / 60.0;
  std::string units = o.units;
  if (!o.bag.empty()) {
    if (units != "rad" && units != BagUnits(o.bag_motor)) {
      throw Error(ErrorCode::kInvalidConfig,
                  "--units " + units + " conflicts with --bag-motor " + o.bag_motor +
                      ", which records " + BagUnits(o.bag_motor));
    }
    units = BagUnits(o.bag_motor);
  }
  if (units == "deg") {
    sc.motor.units = AngleUnits::kDeg;
  } else if (units == "counts") {
    sc.motor.units = AngleUnits::kCounts;
    sc.motor.counts_per_rev = sc.encoder_counts_per_rev > 0 ? sc.encoder_counts_per_rev : 65536;
  } else if (units != "rad") {
    throw Error(ErrorCode::kInvalidConfig, "--units must be rad, deg or counts");
  }
  const CloudFormat format = CloudFormatFromString(o.format);
  Simulation sim = Simulate(sc);
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) throw Error(ErrorCode::kIo, "cannot create directory " + o.out + ": " + ec.message());
  const bool ply = format == CloudFormat::kPlyAscii || format == CloudFormat::kPlyBinary;
  SimulatedFiles f{o.out + (ply ? "/scan.ply" : "/scan.pcd"),
                   o.out + "/encoder.csv",
                   o.out + "/truth.yaml",
                   o.out + "/initial.yaml"};
  if (!o.bag.empty()) {
    const Rig streams = WriteSimulatedBag(o.bag, sim.scan, sim.encoder, sim.truth, BagOptions(o));
    for (Rig* r : {&sim.truth, &sim.initial}) {
      r->motor_stream = streams.motor_stream;
      r->lidar = streams.lidar;
    }
  }
  WritePointCloud(f.points, sim.scan, format);
  WriteEncoderCsv(f.encoder, sim.encoder);
  WriteRig(f.truth, sim.truth);
  WriteRig(f.initial, sim.initial);
  if (!o.quiet) {
    const Extrinsic& t = sim.truth.extrinsic;
    std::printf("simulated %s scene (seed %llu): %zu points over %.2f s, %zu encoder samples\n",
                o.scene.c_str(),
                static_cast<unsigned long long>(sc.seed),
                sim.scan.size(),
                sim.scan.times.back() - sim.scan.times.front(),
                sim.encoder.size());
    std::printf("  truth: roll %.4f pitch %.4f deg, x %.5f y %.5f m, time offset %.4f s\n",
                t.roll_rad * kRadToDeg,
                t.pitch_rad * kRadToDeg,
                t.translation.x(),
                t.translation.y(),
                sim.truth.motor.time_offset_s);
    std::printf("  wrote %s %s %s %s%s%s\n",
                f.points.c_str(),
                f.encoder.c_str(),
                f.truth.c_str(),
                f.initial.c_str(),
                o.bag.empty() ? "" : " ",
                o.bag.c_str());
  }
  return f;
}

}  // namespace

int RunSimulate(const SimulateOptions& o) {
  WriteSimulation(o);
  return kExitOk;
}

void AddDemo(CLI::App* app, DemoOptions* o) {
  CLI::App* c = app->add_subcommand(
      "demo", "simulate a scene, calibrate it from its files and compare with the truth");
  c->add_option("--out", o->out, "working directory")->capture_default_str();
  c->add_option("--scene", o->scene, "room | trees | pipes")->capture_default_str();
  c->add_option("--method", o->method, "limo | vanilla")->capture_default_str();
  c->add_option("--seed", o->seed, "simulation seed")->capture_default_str();
  c->add_option("--points", o->points, "points to simulate")->capture_default_str();
  c->add_flag("--verbose,-v", o->verbose, "print each stage's counts and time");
}

int RunDemo(const DemoOptions& o) {
  SimulateOptions s;
  s.out = o.out;
  s.scene = o.scene;
  s.config.seed = static_cast<std::uint64_t>(o.seed);
  s.config.num_points = o.points;
  const SimulatedFiles f = WriteSimulation(s);
  CalibrateOptions c;
  c.in.points = {f.points};
  c.in.encoders = {f.encoder};
  c.rig = f.initial;
  c.truth = f.truth;
  c.method = o.method;
  c.output = o.out + "/result.yaml";
  c.report.path = o.out + "/report.html";
  c.verbose = o.verbose;
  return RunCalibrate(c);
}

void AddConfig(CLI::App* app, ConfigOptions* o) {
  CLI::App* c = app->add_subcommand("config", "print the default parameters as YAML");
  c->add_option("--method", o->method, "limo | vanilla")->capture_default_str();
}

int RunConfig(const ConfigOptions& o) {
  std::cout << DumpConfig(o.method == "vanilla" ? MakeVanillaConfig() : CalibrationConfig{});
  return kExitOk;
}

void AddExport(CLI::App* app, ExportOptions* o) {
  CLI::App* c =
      app->add_subcommand("export",
                          "the calibrated motor -> lidar transform as a URDF joint, a xacro macro, "
                          "static_transform_publisher lines (ROS 1 and ROS 2) or JSON");
  c->add_option("file", o->file, "a result file (limo calibrate --output) or a rig file")
      ->required();
  c->add_option("--as", o->as, "urdf | xacro | static-tf | json")
      ->required()
      ->check(CLI::IsMember({"urdf", "xacro", "static-tf", "json"}));
  c->add_option("--parent", o->parent, "parent link / frame")->capture_default_str();
  c->add_option("--child", o->child, "child link / frame")->capture_default_str();
  c->add_option("--name", o->name, "joint name (urdf, xacro)")->capture_default_str();
  c->add_option("-o,--output", o->output, "write to this file (default: stdout)");
}

int RunExport(const ExportOptions& o) {
  limo::ExportFormat format = limo::ExportFormat::kUrdf;
  if (!FromString(o.as, &format))
    throw Error(ErrorCode::kInvalidInput, "--as must be urdf, xacro, static-tf or json");
  limo::ExportOptions e;
  e.parent = o.parent;
  e.child = o.child;
  e.joint_name = o.name;
  const std::string text = ExportFile(o.file, format, e);
  if (o.output.empty()) {
    std::cout << text;
  } else {
    WriteFileAtomic(o.output, text);
  }
  return kExitOk;
}

}  // namespace limo::cli
