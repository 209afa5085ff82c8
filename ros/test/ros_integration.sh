#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Integration test of the ROS1 nodes (ctest ros_nodes_integration): a ROS master on loopback,
# both nodes started by roslaunch (limo.launch), simulated bags played by `rosbag play --clock`
# and the nodes' output recorded by `rosbag record`; check_ros_run.py then compares it with
# `limo calibrate --bag` and `limo assemble --out-bag` on the same bags. Every process started
# here runs in its own process group and is stopped on exit, whatever happens.
#
# Usage: ros_integration.sh <limo> <package path> <check_ros_run.py>
# Environment: LIMO_ROS_TEST_KEEP=1 keeps the work directory (printed) for a look.
set -euo pipefail
limo="$1"
package_path="$2"
checker="$3"
python=/usr/bin/python3  # Debian's: rosbag, rospkg and yaml are its packages
work="$(mktemp -d "${TMPDIR:-/tmp}/limo_ros_test.XXXXXX")"
start=$SECONDS
pg_name=ros_integration
# Process groups, cleanup on exit, spawn / wait_for / stop.
source "$(dirname "${BASH_SOURCE[0]}")/../../tests/tools/process_groups.sh"

# True when the node $2 subscribes to the topic $1 (asks the master).
subscribed() {
  rostopic info "$1" 2>/dev/null | sed -n '/Subscribers:/,$p' | grep -q " $2 "
}

# A ROS master on loopback, on a free port, with its logs in the work directory.
port="$($python -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1
unset ROS_HOSTNAME
export ROS_HOME="$work/ros_home" ROS_LOG_DIR="$work/ros_log"
export ROS_PACKAGE_PATH="$package_path${ROS_PACKAGE_PATH:+:$ROS_PACKAGE_PATH}"
export PYTHONUNBUFFERED=1
spawn "$work/roscore.log" roscore -p "$port"
master_group=$last_pid
wait_for 30 rosparam get /run_id
# Simulated time from `rosbag play --clock`: receive-stamped motor messages then get the bag's
# clock, as `limo calibrate --bag` stamps them with the bag's receive time.
rosparam set /use_sim_time true

# The recorder itself: the `rosbag record` wrapper of Debian 12 (Python 3.11) dies with a
# traceback when it forwards SIGINT (its recorder still closes the bag).
recorder=(rosbag record)
[ -x /usr/lib/rosbag/record ] && recorder=(/usr/lib/rosbag/record)

# One run: simulate a bag, the CLI's results on it, then the nodes on the played bag.
#   $1 name, $2 --bag-lidar, $3 --bag-motor, $4 play rate, $5 points the node calibrates on,
#   $6 "service": call limo/calibrate once the first result is in (a second result on fresh data)
run_case() {
  local name="$1" lidar="$2" motor="$3" rate="$4" points="$5" service="${6:-}"
  local dir="$work/$name"
  local runs=1
  [ "$service" = service ] && runs=2
  mkdir -p "$dir"
  echo "== $name: $lidar LiDAR, $motor motor, played at ${rate}x, calibrating on $points points"
  # 1M points: 5 s at 30 rpm (2.5 turns).
  "$limo" simulate -q --points 1000000 --speed-rpm 30 --out "$dir/sim" --bag "$dir/scan.bag" \
    --bag-lidar "$lidar" --bag-motor "$motor"
  "$limo" calibrate -q --bag "$dir/scan.bag" --rig "$dir/sim/initial.yaml" \
    --max-points "$points" -o "$dir/cli_result.yaml"

  # The nodes (the motor turns 180 deg per 200k points: ask for a little less than that) and the
  # recorder of what they publish.
  spawn "$dir/roslaunch.log" roslaunch --wait limo_calib limo.launch \
    rig:="$dir/sim/initial.yaml" output:="$dir/node_result.yaml" max_points:="$points" \
    min_rotation_deg:=170
  local launch_group=$last_pid
  spawn "$dir/record.log" "${recorder[@]}" -O "$dir/nodes.bag" __name:=limo_test_record \
    /limo/points /limo/calibration /limo/status /tf /tf_static
  local record_group=$last_pid
  wait_for 30 grep -q "limo_calibrate_node: LiDAR" "$dir/roslaunch.log"
  wait_for 30 grep -q "limo_assemble_node: LiDAR" "$dir/roslaunch.log"
  wait_for 30 subscribed /limo/points /limo_test_record
  # Play once every node listens (-d: time for the subscribers to connect after advertising);
  # the clock at 1 kHz (the receive stamps of the String motor are this clock).
  spawn "$dir/play.log" timeout 120 rosbag play -q --clock --hz 1000 -r "$rate" -d 1 \
    --wait-for-subscribers "$dir/scan.bag"
  local play_pid=$last_pid
  wait_for 60 grep -q "calibration 1 written" "$dir/roslaunch.log"
  if [ "$service" = service ]; then
    rosservice call /limo/calibrate | tee "$dir/service.log"
    grep -q "success: True" "$dir/service.log"
  fi
  wait "$play_pid" || { echo "ros_integration: rosbag play failed"; return 1; }
  wait_for 60 grep -q "calibration $runs written" "$dir/roslaunch.log"
  sleep 2  # the last clouds, the result and a status reach the recorder
  stop "$record_group"
  stop "$launch_group"
  # The CLI's assembly with every rig the assembler used: the initial one, then each result.
  $python "$checker" --dir "$dir" --dump-results
  "$limo" assemble -q --bag "$dir/scan.bag" --rig "$dir/sim/initial.yaml" \
    --out-bag "$dir/cli_assembled_0.bag" --no-lidar-copy
  for k in $(seq "$runs"); do
    "$limo" assemble -q --bag "$dir/scan.bag" --rig "$dir/result_$k.yaml" \
      --out-bag "$dir/cli_assembled_$k.bag" --no-lidar-copy
  done
  $python "$checker" --dir "$dir" --motor "$motor" --runs "$runs"
}

# A String motor is stamped on receipt: played at a quarter of real time, the delivery and
# scheduling delays of this machine (milliseconds, under load) shrink fourfold in bag time.
run_case livox_string livox string 0.25 500000
# A JointState motor carries its stamps. 200k points, so that the service's second calibration
# on fresh data fits in the bag.
run_case pointcloud2_jointstate pointcloud2 jointstate 0.5 200000 service
stop "$master_group"
echo "ros_integration: passed in $((SECONDS - start)) s"
