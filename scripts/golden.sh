#!/usr/bin/env bash
# Calibration results on the benchmark scenes, written reproducibly (no run times), so that two
# builds can be compared byte for byte: a refactoring must leave every file identical.
#   scripts/golden.sh <limo binary> <output dir>      then: diff -r <dir a> <dir b>
# Scenes: room, trees, pipes, real (a real scan), corridor and floor (weak/degenerate), the room
# with speed ripple and a true time offset, the room as a ROS1 bag; methods limo, paper, vanilla.
set -euo pipefail
limo="$(realpath "$1")"
out="$2"
root="$(cd "$(dirname "$0")/.." && pwd)"
mkdir -p "$out"
out="$(realpath "$out")"
sim="$(mktemp -d "${TMPDIR:-/tmp}/limo-golden.XXXXXX")"
trap 'rm -rf "$sim"' EXIT
run() {  # run <name> <calibrate args...>
  local name="$1"
  shift
  local rc=0
  "$limo" --reproducible calibrate "$@" --output "$out/$name.yaml" --quiet --threads 2 \
    >"$out/$name.log" 2>&1 || rc=$?
  echo "exit $rc" >>"$out/$name.log"
  echo "golden: $name (exit $rc)"
}
for scene in room trees pipes real corridor floor; do
  extra=()
  [[ $scene == real ]] && extra=(--real-scan "$root/data/real/pjlab_factory_room_pandar64_1.pcd")
  "$limo" --reproducible simulate --scene "$scene" --out "$sim/$scene" --seed 7 --quiet "${extra[@]}"
  run "$scene-limo" --points "$sim/$scene/scan.pcd" --encoder "$sim/$scene/encoder.csv" \
    --rig "$sim/$scene/initial.yaml"
done
s="$sim/room"
run room-paper --points "$s/scan.pcd" --encoder "$s/encoder.csv" --rig "$s/initial.yaml" \
  --config "$root/config/paper.yaml" --deskewed "$out/room-paper-deskewed.pcd"
run room-vanilla --points "$s/scan.pcd" --encoder "$s/encoder.csv" --rig "$s/initial.yaml" \
  --method vanilla
"$limo" --reproducible simulate --scene room --out "$sim/ripple" --seed 8 --ripple 0.3 \
  --time-offset 0.015 --quiet
run room-ripple --points "$sim/ripple/scan.pcd" --encoder "$sim/ripple/encoder.csv" \
  --rig "$sim/ripple/initial.yaml"
if "$limo" --reproducible simulate --scene room --out "$sim/bag" --seed 9 --points 300000 \
  --bag "$sim/bag/scan.bag" --quiet 2>/dev/null; then
  run room-bag --bag "$sim/bag/scan.bag" --rig "$sim/bag/initial.yaml"
fi
