#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Checks one run of ros_integration.sh: what the nodes published (recorded in nodes.bag)
against what the CLI computes from the same bag.

- limo_calibrate_node: its first result (on /limo/calibration, latched) equals
  `limo calibrate --bag` on the same window (cli_result.yaml) within the calibration's accuracy;
  with --runs 2 the service limo/calibrate ran it again on fresh data; the result file is the
  last result, /tf_static holds its motor -> lidar, /limo/status reports it.
- limo_assemble_node: every frame of /limo/points is in frame `base` with the fields of
  `limo assemble --out-bag`, and its points are those `limo assemble` computes with the initial
  rig (cli_assembled_0.bag) or, once a result was published, with that result
  (cli_assembled_<k>.bag), point by point.
  Motor messages with a header (JointState) give the CLI's stamps exactly: x y z must agree to
  float rounding. A String motor is stamped on receipt (rosbag play's 1 kHz clock, not the bag's
  receive time): z and the distance from the spin axis must agree to float rounding, the angle
  about the axis within the clock's resolution.
- /tf: base -> motor, rotations about z only.

Run with Debian's python3 (rosbag, yaml). Exit code 0 when everything holds. --dump-results
writes the published results to result_<k>.yaml first (for `limo assemble --rig`).
"""
import argparse
import math
import re
import struct
import sys

import rosbag
import yaml

FAILURES = []


def check(ok, what):
    print(("  ok    " if ok else "  FAIL  ") + what)
    if not ok:
        FAILURES.append(what)


def read_extrinsic(path):
    with open(path) as f:
        doc = yaml.safe_load(f)
    return doc["extrinsic"], doc["motor"]


def quaternion_of(e):
    """R = Rz(yaw) Ry(pitch) Rx(roll) as (x, y, z, w)."""
    r, p, y = (math.radians(e[k]) for k in ("roll_deg", "pitch_deg", "yaw_deg"))
    cr, sr = math.cos(r / 2), math.sin(r / 2)
    cp, sp = math.cos(p / 2), math.sin(p / 2)
    cy, sy = math.cos(y / 2), math.sin(y / 2)
    return (sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy)


def clouds(path, topic="/limo/points"):
    """Header stamp -> (recorded time, message) of every PointCloud2 on `topic`."""
    out = {}
    with rosbag.Bag(path) as bag:
        for _, msg, t in bag.read_messages(topics=[topic]):
            out[msg.header.stamp.to_nsec()] = (t.to_sec(), msg)
    return out


def fields_of(msg):
    return [(f.name, f.offset, f.datatype, f.count) for f in msg.fields]


def compare(node, ref, exact_xyz):
    """Point by point. Returns None when they match, else the first difference; and the
    largest |azimuth difference| [rad]."""
    if node.width != ref.width:
        return "%d points, expected %d" % (node.width, ref.width), 0.0
    if fields_of(node) != fields_of(ref) or node.point_step != ref.point_step:
        return "fields differ", 0.0
    worst_azimuth = 0.0
    a = struct.iter_unpack("<fffffH", node.data)
    b = struct.iter_unpack("<fffffH", ref.data)
    for i, (p, q) in enumerate(zip(a, b)):
        if p[3:] != q[3:]:
            return "point %d: intensity/time/ring %s, expected %s" % (i, p[3:], q[3:]), 0.0
        tol = lambda v: 1e-5 + 1e-6 * abs(v)  # float rounding of a metres-scale coordinate
        if exact_xyz:
            if any(abs(p[c] - q[c]) > tol(q[c]) for c in range(3)):
                return "point %d: %s, expected %s" % (i, p[:3], q[:3]), 0.0
            continue
        # A rotation about the spin axis only: z and the radius stay, the azimuth moves.
        rp, rq = math.hypot(p[0], p[1]), math.hypot(q[0], q[1])
        if abs(p[2] - q[2]) > tol(q[2]) or abs(rp - rq) > tol(rq):
            return "point %d: z/radius %s, expected %s" % (i, (p[2], rp), (q[2], rq)), 0.0
        if rq > 0.5:
            d = math.atan2(p[1], p[0]) - math.atan2(q[1], q[0])
            d = (d + math.pi) % (2 * math.pi) - math.pi
            worst_azimuth = max(worst_azimuth, abs(d))
    return None, worst_azimuth


def published_results(d):
    """(recorded time, YAML text) of each result on /limo/calibration, in order."""
    with rosbag.Bag(d + "/nodes.bag") as bag:
        return [(t.to_sec(), m.data) for _, m, t in bag.read_messages(["/limo/calibration"])]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", required=True)
    ap.add_argument("--motor", help="the simulated bag's motor type")
    ap.add_argument("--runs", type=int, default=1, help="calibrations the node should have run")
    ap.add_argument("--dump-results", action="store_true",
                    help="only write each published result to result_<k>.yaml")
    args = ap.parse_args()
    d = args.dir
    results = published_results(d)
    if args.dump_results:
        for k, (_, text) in enumerate(results, 1):
            with open("%s/result_%d.yaml" % (d, k), "w") as f:
                f.write(text)
        return 0
    header_stamps = args.motor != "string"

    # ---- limo_calibrate_node against `limo calibrate --bag`
    check(len(results) == args.runs,
          "%d result(s) on /limo/calibration (latched), expected %d" % (len(results), args.runs))
    if not results:
        return 1
    cli, _ = read_extrinsic(d + "/cli_result.yaml")
    node, _ = read_extrinsic(d + "/result_1.yaml")
    # Receive-stamped motor: the clock differs a little (a noise-level change of the data);
    # header stamps: the same data, the same result.
    tol_deg, tol_m = (1e-6, 1e-8) if header_stamps else (0.01, 0.0005)
    diffs = {k: node[k] - cli[k] for k in ("roll_deg", "pitch_deg", "x_m", "y_m")}
    print("  calibration: node - cli: " +
          ", ".join("%s %+.2e" % (k, v) for k, v in diffs.items()))
    check(all(abs(diffs[k]) <= tol_deg for k in ("roll_deg", "pitch_deg")) and
          all(abs(diffs[k]) <= tol_m for k in ("x_m", "y_m")),
          "first calibration within %g deg / %g m of limo calibrate --bag" % (tol_deg, tol_m))
    if args.runs > 1:
        # The service's run, on fresh data: another result, as good.
        again, _ = read_extrinsic("%s/result_%d.yaml" % (d, args.runs))
        moved = {k: again[k] - node[k] for k in ("roll_deg", "pitch_deg", "x_m", "y_m")}
        print("  recalibration on fresh data - first: " +
              ", ".join("%s %+.2e" % (k, v) for k, v in moved.items()))
        check(any(v != 0.0 for v in moved.values()) and
              all(abs(moved[k]) <= 0.02 for k in ("roll_deg", "pitch_deg")) and
              all(abs(moved[k]) <= 0.001 for k in ("x_m", "y_m")),
              "limo/calibrate re-ran on fresh data: a new result within 0.02 deg / 1 mm")
    last_yaml = results[-1][1]
    with open(d + "/node_result.yaml") as f:
        check(f.read() == last_yaml, "the result file is the last published result")
    last_rig, _ = read_extrinsic("%s/result_%d.yaml" % (d, len(results)))

    with rosbag.Bag(d + "/nodes.bag") as bag:
        statics = [tf for _, m, _ in bag.read_messages(["/tf_static"]) for tf in m.transforms]
        dynamics = [tf for _, m, _ in bag.read_messages(["/tf"]) for tf in m.transforms]
        statuses = [m for _, m, _ in bag.read_messages(["/limo/status"])]
    lidar_tf = [tf for tf in statics if tf.header.frame_id == "motor" and
                tf.child_frame_id == "lidar"]
    if lidar_tf:
        q = lidar_tf[-1].transform.rotation
        t = lidar_tf[-1].transform.translation
        qe = quaternion_of(last_rig)
        same = sum(a * b for a, b in zip((q.x, q.y, q.z, q.w), qe))
        check(abs(abs(same) - 1.0) < 1e-9 and abs(t.x - last_rig["x_m"]) < 1e-9 and
              abs(t.y - last_rig["y_m"]) < 1e-9 and abs(t.z - last_rig["z_m"]) < 1e-9,
              "/tf_static motor -> lidar is the last result")
    else:
        check(False, "/tf_static motor -> lidar is the last result")
    base_motor = [tf for tf in dynamics if tf.header.frame_id == "base" and
                  tf.child_frame_id == "motor"]
    check(len(base_motor) > 100 and
          all(abs(tf.transform.rotation.x) < 1e-12 and abs(tf.transform.rotation.y) < 1e-12 and
              tf.transform.translation.x == 0.0 for tf in base_motor),
          "/tf base -> motor: %d transforms, rotations about z" % len(base_motor))
    last = {kv.key: kv.value for kv in statuses[-1].status[0].values} if statuses else {}
    published_verdict = yaml.safe_load(results[-1][1])["calibration"]["verdict"]
    check(last.get("verdict") == published_verdict and last.get("runs") == str(args.runs) and
          abs(float(last.get("roll_deg", "nan")) - last_rig["roll_deg"]) < 1e-5 and
          "sigma_roll_deg" in last,
          "/limo/status reports the result, its 1-sigma and verdict (%s, the result's %s)" %
          (last.get("verdict"), published_verdict))

    # ---- limo_assemble_node against `limo assemble --out-bag` with each rig in turn
    live = clouds(d + "/nodes.bag")
    refs = [clouds("%s/cli_assembled_%d.bag" % (d, k)) for k in range(len(results) + 1)]
    # Every frame but possibly the bag's last (its points end after the encoder's last sample:
    # the node waits for the encoder, `limo assemble` writes the covered part).
    missing = sorted(set(refs[0]) - set(live))
    check(set(live) <= set(refs[0]) and (not missing or missing == [max(refs[0])]),
          "%d of %d frames published" % (len(live), len(refs[0])))
    used = [0] * len(refs)
    worst_azimuth = 0.0
    current = 0  # the rig in use: the initial one, then each result
    in_order = up_to_date = True
    for stamp in sorted(live):
        recorded, msg = live[stamp]
        if msg.header.frame_id != "base":
            check(False, "frame_id %s, expected base" % msg.header.frame_id)
            break
        matched = None
        for k in [current] + [j for j in range(len(refs)) if j != current]:
            if stamp not in refs[k]:
                continue
            problem, azimuth = compare(msg, refs[k][stamp][1], header_stamps)
            if problem is None:
                matched = k
                worst_azimuth = max(worst_azimuth, azimuth)
                break
        if matched is None:
            problem, _ = compare(msg, refs[current][stamp][1], header_stamps) \
                if stamp in refs[current] else ("no such frame", 0.0)
            check(False, "frame at %.3f s matches no rig (%s)" % (stamp * 1e-9, problem))
            break
        in_order = in_order and matched >= current
        current = matched
        used[matched] += 1
        # well after a result was published, a frame must use it (or a later one)
        newest = max([0] + [k + 1 for k, (t, _) in enumerate(results) if recorded > t + 1.0])
        up_to_date = up_to_date and matched >= newest
    check(sum(used) == len(live),
          "every frame matches limo assemble point by point: %s" %
          ", then ".join("%d with %s" % (n, "the initial rig" if k == 0 else "result %d" % k)
                         for k, n in enumerate(used)))
    check(in_order and up_to_date, "the assembler took up each result as it was published")
    if not header_stamps:
        # 1 ms of the play clock at 30 rpm is 3.1 mrad; allow a few of its ticks.
        check(worst_azimuth < 0.02,
              "receive-stamped motor: largest angle difference about the spin axis %.4f deg" %
              math.degrees(worst_azimuth))

    # ---- the assembler's latency, as it logged it (periodically, and at shutdown)
    with open(d + "/roslaunch.log", errors="replace") as f:
        stats = [l.strip() for l in f if "assembled" in l and "per frame" in l]
    if stats:
        print("  latency: " + re.sub(r"\x1b\[[0-9;]*m", "", stats[-1][stats[-1].index("assembled"):]))
    check(bool(stats) and "final" in stats[-1], "the assembler logged its per-frame latency")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
