// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Cross-check of limo's ROS 2 CDR decoders and encoders against the ROS 2 serializer of the
// npm registry (@foxglove/rosmsg2-serialization, definitions parsed by @foxglove/rosmsg).
//   node cdr_reference.js write DIR   writes ref_<type>.cdr: the reference serializer's bytes
//                                      of the messages test_cdr.cpp (NpmReference) expects
//   node cdr_reference.js check DIR   reads limo_<type>.cdr (written there by test_cdr) with the
//                                      reference deserializer, parsing limo's own ros2msg
//                                      schemas limo_<type>.msg
// Exit status 0 when every check passes. test_cdr (NpmReference.*) runs both with the packages
// scripts/test.sh installs from tests/npm/package-lock.json (NODE_PATH=<build>/npm/node_modules).
"use strict";
const fs = require("fs");
const path = require("path");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader, MessageWriter } = require("@foxglove/rosmsg2-serialization");

const SEP = "\n" + "=".repeat(80) + "\n";
const HEADER =
  SEP + "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n" +
  SEP + "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
// The reference definitions, written here from the ROS 2 .msg files (field lines only).
const DEFS = {
  custom_msg:
    "std_msgs/Header header\nuint64 timebase\nuint32 point_num\nuint8 lidar_id\n" +
    "uint8[3] rsvd\nCustomPoint[] points\n" +
    SEP + "MSG: livox_ros_driver2/CustomPoint\nuint32 offset_time\nfloat32 x\nfloat32 y\n" +
    "float32 z\nuint8 reflectivity\nuint8 tag\nuint8 line\n" + HEADER,
  point_cloud2:
    "std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\n" +
    "bool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n" +
    SEP + "MSG: sensor_msgs/PointField\nuint8 INT8=1\nuint8 UINT8=2\nuint8 FLOAT32=7\n" +
    "uint8 FLOAT64=8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count\n" + HEADER,
  joint_state:
    "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n" +
    "float64[] effort\n" + HEADER,
  string: "string data\n",
  float64: "float64 data\n",
  float32: "float32 data\n",
  stamped_int32: "std_msgs/Header header\nint32 data\n" + HEADER,
};

const f32 = Math.fround;
// The values of test_cdr.cpp: SomeLivoxPoints(5), LivoxCloud(6, 1700000000.25), ...
function livoxPoints(n) {
  const pts = [];
  for (let i = 0; i < n; ++i) {
    pts.push({
      offset_time: 1000 * i + 7,
      x: f32(1.0 + 0.25 * i), y: f32(-2.0 + 0.5 * i), z: f32(0.125 * (i + 1)),
      reflectivity: 10 + i, tag: 0x10, line: i % 4,
    });
  }
  return pts;
}
function livoxCloud(n, stamp) {
  const sec = Math.floor(stamp);
  const data = new Uint8Array(26 * n);
  const view = new DataView(data.buffer);
  for (let i = 0; i < n; ++i) {
    const xyzi = [1 + i, 2 - i, 0.5 * i, 7 + i];
    for (let k = 0; k < 4; ++k) view.setFloat32(26 * i + 4 * k, xyzi[k], true);
    data[26 * i + 16] = 0x10;
    data[26 * i + 17] = i % 4;
    view.setFloat64(26 * i + 18, (stamp + 1e-4 * i) * 1e9, true);
  }
  const field = (name, offset, datatype) => ({ name, offset, datatype, count: 1 });
  return {
    header: { stamp: { sec, nanosec: Math.round((stamp - sec) * 1e9) }, frame_id: "livox_frame" },
    height: 1, width: n,
    fields: [field("x", 0, 7), field("y", 4, 7), field("z", 8, 7), field("intensity", 12, 7),
             field("tag", 16, 2), field("line", 17, 2), field("timestamp", 18, 8)],
    is_bigendian: false, point_step: 26, row_step: 26 * n, data, is_dense: true,
  };
}
const MESSAGES = {
  custom_msg: {
    header: { stamp: { sec: 1700000000, nanosec: 123456789 }, frame_id: "livox_frame" },
    timebase: 1700000000123456789n, point_num: 5, lidar_id: 0, rsvd: [0, 0, 0],
    points: livoxPoints(5),
  },
  point_cloud2: livoxCloud(6, 1700000000.25),
  joint_state: {
    header: { stamp: { sec: 1700000000, nanosec: 500000000 }, frame_id: "base" },
    name: ["a", "rotor", "c"], position: [0.1, 2.25, -3.0], velocity: [], effort: [],
  },
  string: { data: "Position:12.5,Speed:3" },
  float64: { data: -0.75 },
  float32: { data: 1.5 },
  stamped_int32: { header: { stamp: { sec: 1650000000, nanosec: 125000000 }, frame_id: "" }, data: -32000 },
};

function same(a, b, where) {
  if (typeof a === "bigint" || typeof b === "bigint") {
    if (BigInt(a) !== BigInt(b)) throw new Error(`${where}: ${a} != ${b}`);
    return;
  }
  if (a instanceof Uint8Array || ArrayBuffer.isView(a)) a = Array.from(a);
  if (b instanceof Uint8Array || ArrayBuffer.isView(b)) b = Array.from(b);
  if (Array.isArray(a) || Array.isArray(b)) {
    if (!Array.isArray(a) || !Array.isArray(b) || a.length !== b.length)
      throw new Error(`${where}: length ${a && a.length} != ${b && b.length}`);
    a.forEach((v, i) => same(v, b[i], `${where}[${i}]`));
    return;
  }
  if (a !== null && typeof a === "object") {
    for (const k of Object.keys(b)) same(a[k], b[k], `${where}.${k}`);
    return;
  }
  if (a !== b) throw new Error(`${where}: ${a} != ${b}`);
}

const [mode, dir] = process.argv.slice(2);
if (!dir || (mode !== "write" && mode !== "check")) {
  console.error("usage: node cdr_reference.js write|check DIR");
  process.exit(2);
}
let failed = 0;
for (const [name, msg] of Object.entries(MESSAGES)) {
  try {
    if (mode === "write") {
      const writer = new MessageWriter(parse(DEFS[name], { ros2: true }));
      fs.writeFileSync(path.join(dir, `ref_${name}.cdr`), writer.writeMessage(msg));
    } else {
      const schema = fs.readFileSync(path.join(dir, `limo_${name}.msg`), "utf8");
      const reader = new MessageReader(parse(schema, { ros2: true }));
      const bytes = fs.readFileSync(path.join(dir, `limo_${name}.cdr`));
      same(reader.readMessage(bytes), msg, name);
      // and the reference definitions read the same bytes the same way
      same(new MessageReader(parse(DEFS[name], { ros2: true })).readMessage(bytes), msg, name);
    }
    console.log(`ok ${mode} ${name}`);
  } catch (e) {
    ++failed;
    console.log(`FAILED ${mode} ${name}: ${e.message}`);
  }
}
process.exit(failed ? 1 : 0);
