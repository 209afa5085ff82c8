// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// limo_ros2: the ROS 2 node over DDS (no ROS 2 needed): `limo_ros2 calibrate|assemble|all --rig
// RIG`. Options override the node YAML (--node-config), which overrides the defaults of
// limo/ros2/node.hpp; the calibration reads the same config YAML as `limo calibrate`. Logs to
// stdout (errors and warnings to stderr), line by line; SIGINT / SIGTERM stop it cleanly.
// Exit codes as `limo`: 0 done, 1 internal, 2 usage, 3 invalid config, 4 I/O or DDS, 5 parse,
// 6 invalid input.

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <optional>
#include <string>

#include "limo/core/error.hpp"
#include "limo/io/config_yaml.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/ros2/node.hpp"

namespace {

std::atomic<bool> g_stop{false};

void OnSignal(int /*signal*/) { g_stop.store(true); }

int ExitCodeOf(limo::ErrorCode code) {
  switch (code) {
    case limo::ErrorCode::kInvalidConfig:
      return 3;
    case limo::ErrorCode::kIo:
      return 4;
    case limo::ErrorCode::kParse:
      return 5;
    case limo::ErrorCode::kInvalidInput:
      return 6;
    default:
      return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  using limo::ros2::InputReliability;
  using limo::ros2::NodeRoles;
  std::setvbuf(stdout, nullptr, _IOLBF, BUFSIZ);
  // First: a stop asked for while the node starts up is kept (and stops it once it runs).
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  CLI::App app{
      "limo_ros2: limo-calib's ROS 2 node over DDS (Cyclone DDS; no ROS 2 installation needed). "
      "calibrate: calibrates T_motor_lidar from the live LiDAR and motor topics and publishes it "
      "(limo/calibration latched, /tf_static, limo/status; limo/trigger runs it again). assemble: "
      "the motor-compensated cloud in the base frame per LiDAR frame on limo/points, base -> "
      "motor on /tf. all: both in one participant."};
  app.require_subcommand(1, 1);
  std::string rig_path, node_config_path, config_path, method;
  std::optional<int> domain, lidar_depth, motor_depth, max_points, threads, output_depth;
  std::optional<std::string> ns, name, lidar_topic, motor_topic, lidar_rel, motor_rel, motor_int,
      motor_frame, lidar_frame, output, topic, base_frame, output_rel;
  std::optional<double> min_rotation, encoder_timeout, max_wait, tf_rate;
  double duration_s = 0.0;
  int runs = 0;
  bool no_auto_start = false, no_follow = false, no_lidar_tf = false, quiet = false,
       verbose = false, print_config = false;
  const std::vector<std::string> reliabilities = {"auto", "reliable", "best_effort"};
  for (const char* role : {"calibrate", "assemble", "all"}) {
    CLI::App* sub = app.add_subcommand(role,
                                       std::string(role) == "calibrate" ? "calibrate on site"
                                       : std::string(role) == "assemble"
                                           ? "assemble live"
                                           : "calibrate and assemble (one participant)");
    const bool cal = std::string(role) != "assemble", asm_ = std::string(role) != "calibrate";
    sub->add_option("--rig", rig_path, "rig YAML: the initial guess, motor and streams")
        ->required()
        ->check(CLI::ExistingFile);
    sub->add_option("--node-config",
                    node_config_path,
                    "node YAML (sections node, calibrate, "
                    "assemble; --print-config shows them)")
        ->check(CLI::ExistingFile);
    sub->add_flag("--print-config", print_config, "print the node YAML in effect and exit");
    sub->add_option("--domain", domain, "DDS domain id (default: ROS_DOMAIN_ID, else 0)")
        ->check(CLI::Range(0, 232));
    sub->add_option("--namespace", ns, "namespace of relative topic names (default /)");
    sub->add_option("--name",
                    name,
                    "participant name (default limo_calibrate, limo_assemble, "
                    "limo)");
    sub->add_option("--lidar-topic",
                    lidar_topic,
                    "LiDAR topic (default: the rig's, else "
                    "/livox/lidar)");
    sub->add_option("--motor-topic",
                    motor_topic,
                    "motor topic (default: the rig's, else "
                    "/rotorpos)");
    sub->add_option("--lidar-reliability",
                    lidar_rel,
                    "auto (as the publisher) | reliable | "
                    "best_effort")
        ->check(CLI::IsMember(reliabilities));
    sub->add_option("--motor-reliability", motor_rel, "auto | reliable | best_effort")
        ->check(CLI::IsMember(reliabilities));
    sub->add_option("--lidar-depth", lidar_depth, "LiDAR reader depth [frames]")
        ->check(CLI::PositiveNumber);
    sub->add_option("--motor-depth", motor_depth, "motor reader depth [samples]")
        ->check(CLI::PositiveNumber);
    sub->add_option("--motor-integer",
                    motor_int,
                    "read a motor topic of another type as Header + this integer (int8 .. "
                    "uint64)");
    sub->add_option("--motor-frame", motor_frame, "TF frame of the motor (default motor)");
    sub->add_option("--lidar-frame", lidar_frame, "TF frame of the LiDAR (default lidar)");
    sub->add_option("--duration", duration_s, "[s] stop after this long (0: on SIGINT/SIGTERM)")
        ->check(CLI::NonNegativeNumber);
    sub->add_flag("-q,--quiet", quiet, "errors and warnings only");
    sub->add_flag("-v,--verbose", verbose, "also the calibration's progress");
    if (cal) {
      sub->add_option("--config", config_path, "calibration config YAML (as limo calibrate)")
          ->check(CLI::ExistingFile);
      sub->add_option("--method", method, "limo | vanilla")
          ->check(CLI::IsMember({"limo", "vanilla"}));
      sub->add_option("--max-points",
                      max_points,
                      "points to calibrate on (config "
                      "input.max_points)")
          ->check(CLI::NonNegativeNumber);
      sub->add_option("--min-rotation-deg", min_rotation, "[deg] motor travel needed (360)")
          ->check(CLI::NonNegativeNumber);
      sub->add_option("--encoder-timeout-s", encoder_timeout, "[s] encoder wait (2)")
          ->check(CLI::NonNegativeNumber);
      sub->add_option("--output,-o", output, "result YAML (default limo_result.yaml)");
      sub->add_option("--threads", threads, "solver threads (config solver.threads)");
      sub->add_flag("--no-auto-start", no_auto_start, "calibrate only when triggered");
      sub->add_option("--runs", runs, "exit once this many calibrations have finished (0: never)")
          ->check(CLI::NonNegativeNumber);
    }
    if (asm_) {
      sub->add_option("--topic", topic, "assembled cloud topic (default /limo/points)");
      sub->add_option("--base-frame", base_frame, "frame of the clouds (default base)");
      sub->add_option("--max-wait-s", max_wait, "[s] a frame waits this long for the encoder")
          ->check(CLI::PositiveNumber);
      sub->add_option("--tf-rate-hz", tf_rate, "[Hz] base -> motor rate limit (0: every sample)")
          ->check(CLI::NonNegativeNumber);
      sub->add_option("--output-reliability", output_rel, "limo/points: reliable | best_effort")
          ->check(CLI::IsMember({"reliable", "best_effort"}));
      sub->add_option("--output-depth", output_depth, "limo/points writer depth [frames]")
          ->check(CLI::PositiveNumber);
      sub->add_flag("--no-follow-calibration", no_follow, "keep the rig's calibration");
      sub->add_flag("--no-lidar-tf", no_lidar_tf, "do not publish motor -> lidar on /tf_static");
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;  // usage
  }
  const std::string role_name = app.get_subcommands().front()->get_name();
  NodeRoles roles = NodeRoles::kAll;
  limo::ros2::FromString(role_name, &roles);
  std::mutex log_mutex;
  const limo::ros2::NodeLog log = [&](limo::ros2::NodeLogLevel level, const std::string& line) {
    if (level == limo::ros2::NodeLogLevel::kDebug && !verbose) return;
    if (level == limo::ros2::NodeLogLevel::kInfo && quiet) return;
    std::lock_guard<std::mutex> lock(log_mutex);
    if (level >= limo::ros2::NodeLogLevel::kWarn) {
      std::cerr << (level == limo::ros2::NodeLogLevel::kWarn ? "warning: " : "error: ") << line
                << std::endl;
    } else {
      std::cout << line << std::endl;
    }
  };
  try {
    const limo::Rig rig = limo::ReadRig(rig_path);
    limo::CalibrationConfig calibration =
        method == "vanilla" ? limo::MakeVanillaConfig() : limo::CalibrationConfig{};
    if (!config_path.empty()) calibration = limo::LoadConfig(config_path, calibration);
    if (max_points) calibration.input.max_points = static_cast<std::size_t>(*max_points);
    if (threads) calibration.solver.threads = *threads;
    limo::ros2::NodeConfig config;
    if (!node_config_path.empty()) config = limo::ros2::LoadNodeConfig(node_config_path, config);
    const auto reliability = [](const std::string& s) {
      InputReliability r = InputReliability::kAuto;
      limo::ros2::FromString(s, &r);  // CLI11 checked the name
      return r;
    };
    limo::ros2::NodeSettings& n = config.node;
    if (domain) n.domain_id = *domain;
    if (ns) n.node_namespace = *ns;
    if (name) n.name = *name;
    if (lidar_topic) n.lidar_topic = *lidar_topic;
    if (motor_topic) n.motor_topic = *motor_topic;
    if (lidar_rel) n.lidar_reliability = reliability(*lidar_rel);
    if (motor_rel) n.motor_reliability = reliability(*motor_rel);
    if (lidar_depth) n.lidar_depth = *lidar_depth;
    if (motor_depth) n.motor_depth = *motor_depth;
    if (motor_int) n.motor_integer = *motor_int;
    if (motor_frame) n.motor_frame = *motor_frame;
    if (lidar_frame) n.lidar_frame = *lidar_frame;
    limo::ros2::CalibrateRoleSettings& c = config.calibrate;
    if (min_rotation) c.min_rotation_deg = *min_rotation;
    if (encoder_timeout) c.encoder_timeout_s = *encoder_timeout;
    if (output) c.output = *output;
    if (no_auto_start) c.auto_start = false;
    limo::ros2::AssembleRoleSettings& a = config.assemble;
    if (topic) a.assembler.cloud.topic = *topic;
    if (base_frame) a.assembler.cloud.frame_id = *base_frame;
    if (max_wait) a.assembler.max_wait_s = *max_wait;
    if (tf_rate) a.tf_rate_hz = *tf_rate;
    if (output_rel)
      a.output_qos.reliability = *output_rel == "reliable"
                                     ? limo::ros2::QosProfile::Reliability::kReliable
                                     : limo::ros2::QosProfile::Reliability::kBestEffort;
    if (output_depth) a.output_qos.depth = *output_depth;
    if (no_follow) a.follow_calibration = false;
    if (no_lidar_tf) a.publish_lidar_tf = false;
    limo::ros2::Validate(config);
    if (print_config) {
      std::cout << limo::ros2::DumpNodeConfig(config);
      return 0;
    }
    limo::ros2::Node node(roles, config, rig, calibration, log);
    node.Run(g_stop, duration_s, runs);
    for (const std::string& line : node.Summary()) log(limo::ros2::NodeLogLevel::kInfo, line);
  } catch (const limo::Error& e) {
    std::cerr << "limo_ros2: " << limo::ToString(e.code()) << ": " << e.what() << std::endl;
    return ExitCodeOf(e.code());
  } catch (const std::exception& e) {
    std::cerr << "limo_ros2: internal error: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
