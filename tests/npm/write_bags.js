// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// ROS 2 bags of one recording written by independent writers, for tests/test_bag_independent.cpp:
// the MCAP reference implementation (@mcap/core's McapWriter) and the ROS 2 CDR serializer of the
// npm registry (@foxglove/rosmsg2-serialization, definitions parsed by @foxglove/rosmsg).
//
//   node write_bags.js REC_DIR OUT_DIR
//
// REC_DIR (written by the C++ test, plain text, exact):
//   frames.csv   receive_ns,stamp_ns,first,count     one LiDAR message: points [first, first+count)
//   points.csv   x,y,z,intensity,line,t_ns           float32 coordinates (%.9g), absolute ns
//   motor.csv    receive_ns,stamp_ns,rad,deg_text    one motor sample; deg_text goes verbatim into
//                                                    the String "Position:<deg_text>,Speed:0"
//   schema_<name>.msg                                the ros2msg schema texts rosbag2 would store
// OUT_DIR gets, for each recording kind (custom_string: livox_ros_driver2/msg/CustomMsg +
// std_msgs/msg/String; cloud_joint: sensor_msgs/msg/PointCloud2 in the Livox layout +
// sensor_msgs/msg/JointState):
//   <kind>_zstd.mcap, <kind>_lz4.mcap, <kind>_none.mcap   chunked, summary and indexes
//   <kind>_unchunked.mcap                                 no chunks, summary and indexes
//   <kind>_nosummary.mcap                                 chunks (zstd), no summary, no indexes
//   <kind>_truncated.mcap                                 the zstd file cut in the middle
//   <kind>.records                                        the CDR messages for write_db3.py:
//                                                         [u16 topic_id][i64 ns][u32 n][n bytes]
//   manifest.json   per file: the messages a reader gets (for the truncated files: what the
//                   reference stream reader recovers before the cut)
// Exit status 0 when every file was written and checked.
"use strict";
const fs = require("fs");
const path = require("path");
const { parse } = require("@foxglove/rosmsg");
const { MessageWriter } = require("@foxglove/rosmsg2-serialization");
const { McapWriter, McapStreamReader } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");
const zstd = require("@foxglove/wasm-zstd");
const lz4js = require("lz4js");

const LIDAR_TOPIC = "/livox/lidar";
const MOTOR_TOPIC = "/motor";
const QOS =
  "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  deadline:\n    sec: 2147483647\n" +
  "    nsec: 4294967295\n  lifespan:\n    sec: 2147483647\n    nsec: 4294967295\n  liveliness: 1\n" +
  "  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n" +
  "  avoid_ros_namespace_conventions: false";

// The definitions written here from the ROS 2 .msg files (field lines only): the schema texts of
// REC_DIR must serialise every message to the same bytes.
const SEP = "\n" + "=".repeat(80) + "\n";
const HEADER =
  SEP + "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n" +
  SEP + "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
const OWN_DEFS = {
  "livox_ros_driver2/msg/CustomMsg":
    "std_msgs/Header header\nuint64 timebase\nuint32 point_num\nuint8 lidar_id\n" +
    "uint8[3] rsvd\nCustomPoint[] points\n" +
    SEP + "MSG: livox_ros_driver2/CustomPoint\nuint32 offset_time\nfloat32 x\nfloat32 y\n" +
    "float32 z\nuint8 reflectivity\nuint8 tag\nuint8 line\n" + HEADER,
  "sensor_msgs/msg/PointCloud2":
    "std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\n" +
    "bool is_bigendian\nuint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n" +
    SEP + "MSG: sensor_msgs/PointField\nuint8 INT8=1\nuint8 UINT8=2\nuint8 FLOAT32=7\n" +
    "uint8 FLOAT64=8\nstring name\nuint32 offset\nuint8 datatype\nuint32 count\n" + HEADER,
  "sensor_msgs/msg/JointState":
    "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\n" +
    "float64[] effort\n" + HEADER,
  "std_msgs/msg/String": "string data\n",
};
const SCHEMA_FILES = {
  "livox_ros_driver2/msg/CustomMsg": "schema_custom_msg.msg",
  "sensor_msgs/msg/PointCloud2": "schema_point_cloud2.msg",
  "sensor_msgs/msg/JointState": "schema_joint_state.msg",
  "std_msgs/msg/String": "schema_string.msg",
};

function readCsv(file) {
  const lines = fs.readFileSync(file, "utf8").split("\n").filter((l) => l.length > 0);
  return lines.slice(1).map((l) => l.split(","));
}

function loadRecording(dir) {
  const frames = readCsv(path.join(dir, "frames.csv")).map((r) => ({
    receive: BigInt(r[0]), stamp: BigInt(r[1]), first: Number(r[2]), count: Number(r[3]),
  }));
  const points = readCsv(path.join(dir, "points.csv")).map((r) => ({
    x: Math.fround(parseFloat(r[0])), y: Math.fround(parseFloat(r[1])),
    z: Math.fround(parseFloat(r[2])), intensity: Number(r[3]), line: Number(r[4]),
    t: BigInt(r[5]),
  }));
  const motor = readCsv(path.join(dir, "motor.csv")).map((r) => ({
    receive: BigInt(r[0]), stamp: BigInt(r[1]), rad: parseFloat(r[2]), deg_text: r[3],
  }));
  const schemas = {};
  for (const [type, file] of Object.entries(SCHEMA_FILES)) {
    schemas[type] = fs.readFileSync(path.join(dir, file), "utf8");
  }
  return { frames, points, motor, schemas };
}

const SEC = 1000000000n;
const stampOf = (ns) => ({ sec: Number(ns / SEC), nanosec: Number(ns % SEC) });

// The JavaScript objects of one kind's messages, in receive order (ties: LiDAR first).
function messagesOf(kind, rec) {
  const out = [];
  for (const f of rec.frames) {
    const pts = rec.points.slice(f.first, f.first + f.count);
    const header = { stamp: stampOf(f.stamp), frame_id: "livox_frame" };
    let msg;
    if (kind === "custom_string") {
      msg = {
        header, timebase: f.stamp, point_num: pts.length, lidar_id: 0, rsvd: [0, 0, 0],
        points: pts.map((p) => ({
          offset_time: Number(p.t - f.stamp), x: p.x, y: p.y, z: p.z,
          reflectivity: p.intensity, tag: 0x10, line: p.line,
        })),
      };
    } else {
      // livox_ros_driver2's PointCloud2 (xfer_format 0): 26 bytes, timestamp float64 absolute ns
      const data = new Uint8Array(26 * pts.length);
      const view = new DataView(data.buffer);
      pts.forEach((p, i) => {
        view.setFloat32(26 * i, p.x, true);
        view.setFloat32(26 * i + 4, p.y, true);
        view.setFloat32(26 * i + 8, p.z, true);
        view.setFloat32(26 * i + 12, p.intensity, true);
        data[26 * i + 16] = 0x10;
        data[26 * i + 17] = p.line;
        view.setFloat64(26 * i + 18, Number(p.t), true);
      });
      const field = (name, offset, datatype) => ({ name, offset, datatype, count: 1 });
      msg = {
        header, height: 1, width: pts.length,
        fields: [field("x", 0, 7), field("y", 4, 7), field("z", 8, 7), field("intensity", 12, 7),
                 field("tag", 16, 2), field("line", 17, 2), field("timestamp", 18, 8)],
        is_bigendian: false, point_step: 26, row_step: 26 * pts.length, data, is_dense: true,
      };
    }
    out.push({ topic: LIDAR_TOPIC, time: f.receive, msg });
  }
  for (const m of rec.motor) {
    const msg = kind === "custom_string"
      ? { data: `Position:${m.deg_text},Speed:0` }
      : { header: { stamp: stampOf(m.stamp), frame_id: "" }, name: ["motor_joint"],
          position: [m.rad], velocity: [], effort: [] };
    out.push({ topic: MOTOR_TOPIC, time: m.receive, msg });
  }
  // stable: LiDAR before motor at equal times, each stream in its own order
  out.sort((a, b) => (a.time < b.time ? -1 : a.time > b.time ? 1 : 0));
  return out;
}

const TYPES = {
  custom_string: { [LIDAR_TOPIC]: "livox_ros_driver2/msg/CustomMsg",
                   [MOTOR_TOPIC]: "std_msgs/msg/String" },
  cloud_joint: { [LIDAR_TOPIC]: "sensor_msgs/msg/PointCloud2",
                 [MOTOR_TOPIC]: "sensor_msgs/msg/JointState" },
};

// Serialises every message with the schema text of REC_DIR, checked against our own definition.
function serialise(kind, rec) {
  const writers = {}, own = {};
  for (const [topic, type] of Object.entries(TYPES[kind])) {
    writers[topic] = new MessageWriter(parse(rec.schemas[type], { ros2: true }));
    own[topic] = new MessageWriter(parse(OWN_DEFS[type], { ros2: true }));
  }
  return messagesOf(kind, rec).map((m) => {
    const bytes = writers[m.topic].writeMessage(m.msg);
    const check = own[m.topic].writeMessage(m.msg);
    if (Buffer.compare(Buffer.from(bytes), Buffer.from(check)) !== 0) {
      throw new Error(`${kind} ${m.topic}: the schema text and the .msg definition disagree`);
    }
    return { topic: m.topic, time: m.time, data: bytes };
  });
}

class MemoryWritable {
  constructor() { this.parts = []; this.size = 0n; }
  async write(buffer) { this.parts.push(Buffer.from(buffer)); this.size += BigInt(buffer.byteLength); }
  position() { return this.size; }
  bytes() { return Buffer.concat(this.parts); }
}

const COMPRESSORS = {
  zstd: (data) => ({ compression: "zstd", compressedData: zstd.compress(data, 3) }),
  lz4: (data) => ({ compression: "lz4", compressedData: Uint8Array.from(lz4js.compress(data)) }),
  none: (data) => ({ compression: "", compressedData: data }),
};

async function writeMcap(kind, rec, messages, variant) {
  const w = new MemoryWritable();
  const chunked = variant !== "unchunked";
  const summary = variant !== "nosummary";
  const writer = new McapWriter({
    writable: w,
    useChunks: chunked,
    chunkSize: 64 * 1024,
    compressChunk: chunked ? COMPRESSORS[variant === "nosummary" ? "zstd" : variant] : undefined,
    useStatistics: summary, useSummaryOffsets: summary, useChunkIndex: summary,
    useMessageIndex: summary, useAttachmentIndex: summary, useMetadataIndex: summary,
    repeatSchemas: summary, repeatChannels: summary,
  });
  await writer.start({ profile: "ros2", library: "limo test: @mcap/core McapWriter" });
  const channels = {};
  for (const [topic, type] of Object.entries(TYPES[kind])) {
    const schemaId = await writer.registerSchema({
      name: type, encoding: "ros2msg", data: Buffer.from(rec.schemas[type], "utf8"),
    });
    channels[topic] = await writer.registerChannel({
      topic, schemaId, messageEncoding: "cdr",
      metadata: new Map([["offered_qos_profiles", QOS]]),
    });
  }
  let sequence = 0;
  for (const m of messages) {
    await writer.addMessage({
      channelId: channels[m.topic], sequence: sequence++, logTime: m.time, publishTime: m.time,
      data: m.data,
    });
  }
  await writer.end();
  return w.bytes();
}

// What the reference stream reader gets from `bytes` (possibly cut): messages per topic, in order.
async function streamRead(bytes, handlers) {
  const reader = new McapStreamReader({ decompressHandlers: handlers, validateCrcs: true });
  reader.append(bytes);
  const topics = new Map();
  const got = {};
  let record;
  for (;;) {
    try {
      record = reader.nextRecord();
    } catch (e) {
      break;  // the cut: an incomplete record
    }
    if (record === undefined) break;
    if (record.type === "Channel") topics.set(record.id, record.topic);
    if (record.type === "Message") {
      const t = topics.get(record.channelId);
      (got[t] ??= []).push(record.logTime.toString());
    }
  }
  return got;
}

function writeRecords(file, messages) {
  const parts = [];
  for (const m of messages) {
    const head = Buffer.alloc(14);
    head.writeUInt16LE(m.topic === LIDAR_TOPIC ? 1 : 2, 0);
    head.writeBigInt64LE(m.time, 2);
    head.writeUInt32LE(m.data.byteLength, 10);
    parts.push(head, Buffer.from(m.data));
  }
  fs.writeFileSync(file, Buffer.concat(parts));
}

async function main() {
  const [recDir, outDir] = process.argv.slice(2);
  if (!recDir || !outDir) {
    console.error("usage: node write_bags.js REC_DIR OUT_DIR");
    process.exit(2);
  }
  await zstd.isLoaded;
  const handlers = await loadDecompressHandlers();
  const rec = loadRecording(recDir);
  fs.mkdirSync(outDir, { recursive: true });
  const manifest = {};
  for (const kind of Object.keys(TYPES)) {
    const messages = serialise(kind, rec);
    const counts = {};
    for (const m of messages) counts[m.topic] = (counts[m.topic] ?? 0) + 1;
    for (const variant of ["zstd", "lz4", "none", "unchunked", "nosummary"]) {
      const bytes = await writeMcap(kind, rec, messages, variant);
      const name = `${kind}_${variant}.mcap`;
      fs.writeFileSync(path.join(outDir, name), bytes);
      // the reference reader reads every message back
      const got = await streamRead(bytes, handlers);
      for (const [topic, n] of Object.entries(counts)) {
        if ((got[topic] ?? []).length !== n) {
          throw new Error(`${name}: the reference reader reads ${got[topic]?.length} of ${n}`);
        }
      }
      manifest[name] = counts;
      console.log(`${name}: ${bytes.length} bytes, ${messages.length} messages`);
      if (variant === "zstd") {
        // an interrupted recording: the file cut in the middle of the data section
        const cut = bytes.subarray(0, Math.floor(bytes.length * 0.6));
        const tname = `${kind}_truncated.mcap`;
        fs.writeFileSync(path.join(outDir, tname), cut);
        const part = await streamRead(cut, handlers);
        manifest[tname] = Object.fromEntries(
          Object.entries(part).map(([topic, times]) => [topic, times.length]));
        manifest[tname + ".last_ns"] = Object.fromEntries(
          Object.entries(part).map(([topic, times]) => [topic, times[times.length - 1]]));
        console.log(`${tname}: ${cut.length} bytes, readable ${JSON.stringify(manifest[tname])}`);
      }
    }
    writeRecords(path.join(outDir, `${kind}.records`), messages);
  }
  fs.writeFileSync(path.join(outDir, "manifest.json"), JSON.stringify(manifest, null, 1));
}

main().catch((e) => {
  console.error(`write_bags.js: ${e.stack || e}`);
  process.exit(1);
});
