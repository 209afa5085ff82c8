// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// An independent check of limo's ROS 1 <-> ROS 2 CDR transcoder (src/bag/transcode.cpp): the
// same JavaScript objects serialised by Foxglove's ROS 1 writer (@foxglove/rosmsg-serialization)
// and its ROS 2 CDR writer (@foxglove/rosmsg2-serialization), from definitions parsed by
// @foxglove/rosmsg. test_transcode (NpmVectors.*) runs it (tests/npm/npm_run.hpp) with the
// packages scripts/test.sh installs from tests/npm/package-lock.json into <build>/npm:
//
//   NODE_PATH=build/npm/node_modules node tests/npm/transcode.js write DIR
//   (test_transcode converts DIR's vectors and writes its own beside them)
//   NODE_PATH=build/npm/node_modules node tests/npm/transcode.js verify DIR
//
// `write` writes, per case, <name>.type (the ROS 1 type), .ros1.msg / .ros2.msg (the two
// definitions), .ros1 / .cdr (the two serialisations). test_transcode (NpmVectors.*) checks that
// limo converts each into the other byte for byte and writes its own definition texts
// (<name>.limo.ros2.msg from the ROS 1 one, <name>.limo.ros1.msg from the ROS 2 one); `verify`
// checks that Foxglove's parsers read limo's texts, its CDR writer gives the same bytes from them
// and its ROS 1 md5 of limo's ROS 1 text is that of the original.

"use strict";
const fs = require("fs");
const path = require("path");
const { parse, md5 } = require("@foxglove/rosmsg");
const Ros1 = require("@foxglove/rosmsg-serialization");
const Ros2 = require("@foxglove/rosmsg2-serialization");

const SEP = "\n" + "=".repeat(80) + "\n";
const HEADER1 = "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id";
const HEADER2 = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id" + SEP +
    "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec";
const TIME2 = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec";
const VEC3 = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z";
const QUAT = "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w";

const stamp = (sec, nsec) => ({ sec, nsec, nanosec: nsec });
const header = (sec, nsec, frame_id) => ({ seq: 0, stamp: stamp(sec, nsec), frame_id });

const imuBody = "Header header\ngeometry_msgs/Quaternion orientation\n" +
    "float64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\n" +
    "float64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\n" +
    "float64[9] linear_acceleration_covariance";
const allBody = (h, time, dur) =>
    `${h} header\nbool b\nbyte y\nchar c\nint8 i8\nuint8 u8\nint16 i16\nuint16 u16\n` +
    `int32 i32\nuint32 u32\nint64 i64\nuint64 u64\nfloat32 f32\nfloat64 f64\nstring s\n` +
    `${time} t\n${dur} d\nuint8 after_d\nfloat64[] empty_f64\nuint8 after_empty\n` +
    `int16[3] fixed_i16\nstring[] strings\nstring[2] fixed_strings\n${time}[] times\n` +
    `test_pkg/Inner[] inners\ntest_pkg/Inner[2] fixed_inners\ntest_pkg/Nothing nothing\n` +
    `test_pkg/Nothing[] nothings\nuint64[] u64s\nbool[] bools\nuint8 last`;
const inner = "MSG: test_pkg/Inner\nuint8 tag\nfloat64 value\nstring name\nint32[] ids";
const nothing = "MSG: test_pkg/Nothing\n# no fields";
const pointField = "MSG: sensor_msgs/PointField\nuint8 INT8=1\nuint8 FLOAT32=7\nstring name\n" +
    "uint32 offset\nuint8 datatype\nuint32 count";
const cloudBody = "Header header\nuint32 height\nuint32 width\nsensor_msgs/PointField[] fields\n" +
    "bool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense";
const tfBody = "geometry_msgs/TransformStamped[] transforms";
const tsBody = "MSG: geometry_msgs/TransformStamped\nHeader header\nstring child_frame_id\n" +
    "geometry_msgs/Transform transform";
const trBody = "MSG: geometry_msgs/Transform\ngeometry_msgs/Vector3 translation\n" +
    "geometry_msgs/Quaternion rotation";

const cases = [
  {
    name: "imu", type: "sensor_msgs/Imu",
    ros1: [imuBody, HEADER1, QUAT, VEC3].join(SEP),
    ros2: [imuBody.replace("Header header", "std_msgs/Header header"), HEADER2, QUAT, VEC3]
        .join(SEP),
    msg: {
      header: header(1700000000, 123456789, "imu_link"),
      orientation: { x: 0.1, y: -0.2, z: 0.3, w: 0.9 },
      orientation_covariance: [0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08],
      angular_velocity: { x: 1.5, y: 0, z: -2.5 },
      angular_velocity_covariance: [1, 2, 3, 4, 5, 6, 7, 8, 9],
      linear_acceleration: { x: 0, y: 9.81, z: 0.5 },
      linear_acceleration_covariance: [9, 8, 7, 6, 5, 4, 3, 2, 1],
    },
  },
  {
    name: "alltypes", type: "test_pkg/AllTypes",
    ros1: [allBody("Header", "time", "duration"), HEADER1, inner, nothing].join(SEP),
    ros2: [allBody("std_msgs/Header", "builtin_interfaces/Time", "builtin_interfaces/Duration"),
      HEADER2, "MSG: builtin_interfaces/Duration\nint32 sec\nuint32 nanosec", inner, nothing]
        .join(SEP),
    msg: {
      header: header(5, 6, "a"), b: true, y: 200, c: 65, i8: -5, u8: 250, i16: -1234, u16: 54321,
      i32: -123456789, u32: 3123456789, i64: -1234567890123n, u64: 12345678901234567n,
      f32: 1.5, f64: -2.25, s: "hello", t: stamp(7, 8), d: { sec: 9, nsec: 10, nanosec: 10 },
      after_d: 1, empty_f64: [], after_empty: 2, fixed_i16: [1, -2, 3], strings: ["", "x", "yz"],
      fixed_strings: ["p", "qq"], times: [stamp(1, 2), stamp(3, 4)],
      inners: [{ tag: 1, value: 0.5, name: "n1", ids: [1, 2, 3] },
        { tag: 2, value: 1.5, name: "", ids: [] }],
      fixed_inners: [{ tag: 3, value: 2.5, name: "abc", ids: [7] },
        { tag: 4, value: 3.5, name: "abcd", ids: [] }],
      nothing: {}, nothings: [{}, {}, {}], u64s: [1n, 2n], bools: [true, false, true], last: 99,
    },
  },
  {
    name: "pointcloud2", type: "sensor_msgs/PointCloud2",
    ros1: [cloudBody, HEADER1, pointField].join(SEP),
    ros2: [cloudBody.replace("Header header", "std_msgs/Header header"), HEADER2, pointField]
        .join(SEP),
    msg: {
      header: header(1700000001, 5, "livox_frame"), height: 1, width: 3,
      fields: ["x", "y", "z", "intensity"].map((name, i) =>
        ({ name, offset: 4 * i, datatype: 7, count: 1 })),
      is_bigendian: false, point_step: 16, row_step: 48,
      data: Uint8Array.from({ length: 48 }, (_, i) => (i * 7 + 3) & 255), is_dense: true,
    },
  },
  {
    name: "tfmessage", type: "tf2_msgs/TFMessage",
    ros1: [tfBody, tsBody, HEADER1, trBody, VEC3, QUAT].join(SEP),
    ros2: [tfBody, tsBody.replace("Header header", "std_msgs/Header header"), HEADER2, trBody,
      VEC3, QUAT].join(SEP),
    msg: {
      transforms: [0, 1].map((i) => ({
        header: header(100 + i, 7 * i, "map"), child_frame_id: "base_link_" + i,
        transform: { translation: { x: i, y: 0, z: 0 }, rotation: { x: 0, y: 0, z: -0.5 * i, w: 1 } },
      })),
    },
  },
];

const [mode, dir] = process.argv.slice(2);
if (!dir || (mode !== "write" && mode !== "verify")) {
  console.error("usage: node transcode.js write|verify DIR");
  process.exit(2);
}
let failures = 0;
const check = (ok, what) => {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures += 1;
};
const equal = (a, b) => Buffer.compare(Buffer.from(a), Buffer.from(b)) === 0;
fs.mkdirSync(dir, { recursive: true });
for (const c of cases) {
  const base = path.join(dir, c.name);
  const cdr = new Ros2.MessageWriter(parse(c.ros2, { ros2: true })).writeMessage(c.msg);
  const ros1 = new Ros1.MessageWriter(parse(c.ros1)).writeMessage(c.msg);
  if (mode === "write") {
    fs.writeFileSync(base + ".type", c.type);
    fs.writeFileSync(base + ".ros1.msg", c.ros1);
    fs.writeFileSync(base + ".ros2.msg", c.ros2);
    fs.writeFileSync(base + ".ros1", ros1);
    fs.writeFileSync(base + ".cdr", cdr);
    console.log(`${c.name}: ROS 1 ${ros1.length} bytes, CDR ${cdr.length} bytes, md5 ` +
                md5(parse(c.ros1)));
    continue;
  }
  // verify: limo's definition texts, read by Foxglove's parsers.
  const limo2 = fs.readFileSync(base + ".limo.ros2.msg", "utf8");
  const limo1 = fs.readFileSync(base + ".limo.ros1.msg", "utf8");
  check(equal(new Ros2.MessageWriter(parse(limo2, { ros2: true })).writeMessage(c.msg), cdr),
        `${c.name}: CDR from limo's ROS 2 definition equals CDR from the hand-written one`);
  check(equal(new Ros1.MessageWriter(parse(limo1)).writeMessage(c.msg), ros1),
        `${c.name}: ROS 1 from limo's ROS 1 definition equals ROS 1 from the hand-written one`);
  check(md5(parse(limo1)) === md5(parse(c.ros1)), `${c.name}: ROS 1 md5 of limo's definition`);
  const reader = new Ros2.MessageReader(parse(c.ros2, { ros2: true }));
  const json = (bytes) => JSON.stringify(reader.readMessage(bytes),
                                         (k, v) => (typeof v === "bigint" ? v.toString() : v));
  check(json(fs.readFileSync(base + ".limo.cdr")) === json(cdr),
        `${c.name}: Foxglove's CDR reader reads the same values from limo's CDR`);
}
if (mode === "verify") {
  console.log(`${cases.length * 4 - failures} passed, ${failures} failed`);
  process.exit(failures === 0 ? 0 : 1);
}
