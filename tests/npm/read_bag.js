// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// limo's ROS 2 bags read by the reference readers, for tests/test_bag_independent.cpp:
//   node read_bag.js mcap FILE.mcap   @mcap/core's McapIndexedReader (summary CRC, chunk CRCs)
//                                     and McapStreamReader (every record, CRCs), and the data
//                                     section CRC of DataEnd recomputed here
//   node read_bag.js records PREFIX   the messages read_db3.py took out of a .db3
//                                     (PREFIX.records, PREFIX.topics.json)
// Every message is decoded by @foxglove/rosmsg2-serialization's MessageReader from the schema
// text the bag stores (ros2msg), and one line per topic is printed:
//   topic NAME TYPE MESSAGES FIRST_NS LAST_NS POINTS XYZ_FNV MOTOR_SUM FIRST_STAMP_NS LAST_STAMP_NS
// NS: log (receive) times; POINTS: the points of a LiDAR topic that are not (0, 0, 0) and are
// finite; XYZ_FNV: FNV-1a (32 bit, hex) of their float32 x, y, z bytes in message order;
// MOTOR_SUM: the sum, in message order, of a motor topic's values (String "Position:<v>",
// JointState position[0], Float64/Float32 data), "-" otherwise; STAMP: header stamps ("-": none).
// Exit status 0 when the file reads and every message decodes.
"use strict";
const fs = require("fs");
const { parse } = require("@foxglove/rosmsg");
const { MessageReader } = require("@foxglove/rosmsg2-serialization");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");
const { crc32 } = require("@foxglove/crc");

class Fnv {
  constructor() { this.h = 0x811c9dc5; }
  bytes(u8) {
    for (let i = 0; i < u8.length; ++i) this.h = Math.imul(this.h ^ u8[i], 0x01000193) >>> 0;
  }
  hex() { return this.h.toString(16).padStart(8, "0"); }
}

const f32 = new Float32Array(3);
const f32bytes = new Uint8Array(f32.buffer);
const ns = (stamp) => BigInt(stamp.sec) * 1000000000n + BigInt(stamp.nanosec);

class TopicStats {
  constructor(name, type, definition) {
    this.name = name;
    this.type = type;
    this.reader = new MessageReader(parse(definition, { ros2: true }));
    this.messages = 0;
    this.first = null;
    this.last = null;
    this.points = 0;
    this.fnv = new Fnv();
    this.motor = null;
    this.firstStamp = null;
    this.lastStamp = null;
  }
  point(x, y, z) {
    if (x === 0 && y === 0 && z === 0) return;
    if (!Number.isFinite(x) || !Number.isFinite(y) || !Number.isFinite(z)) return;
    f32[0] = x; f32[1] = y; f32[2] = z;
    this.fnv.bytes(f32bytes);
    ++this.points;
  }
  motorValue(v) { this.motor = (this.motor ?? 0) + v; }
  add(logTime, data) {
    const m = this.reader.readMessage(data);
    ++this.messages;
    if (this.first === null) this.first = logTime;
    this.last = logTime;
    if (m.header && m.header.stamp) {
      const s = ns(m.header.stamp);
      if (this.firstStamp === null) this.firstStamp = s;
      this.lastStamp = s;
    }
    const type = this.type.replace("/msg/", "/");
    if (type === "livox_ros_driver2/CustomMsg") {
      for (const p of m.points) this.point(p.x, p.y, p.z);
    } else if (type === "sensor_msgs/PointCloud2") {
      const off = {};
      for (const f of m.fields) off[f.name] = f;
      for (const k of ["x", "y", "z"]) {
        if (!off[k] || off[k].datatype !== 7) throw new Error(`${this.name}: no float32 ${k}`);
      }
      if (m.is_bigendian) throw new Error(`${this.name}: big-endian cloud`);
      const data = m.data;
      const view = new DataView(data.buffer, data.byteOffset, data.byteLength);
      const n = m.width * m.height;
      if (n * m.point_step > data.byteLength) throw new Error(`${this.name}: short cloud data`);
      for (let i = 0; i < n; ++i) {
        const at = i * m.point_step;
        this.point(view.getFloat32(at + off.x.offset, true), view.getFloat32(at + off.y.offset, true),
                   view.getFloat32(at + off.z.offset, true));
      }
    } else if (type === "std_msgs/String") {
      const match = /^Position:([^,]*)/.exec(m.data);
      if (match) this.motorValue(parseFloat(match[1]));
    } else if (type === "sensor_msgs/JointState") {
      if (m.position.length > 0) this.motorValue(m.position[0]);
    } else if (type === "std_msgs/Float64" || type === "std_msgs/Float32") {
      this.motorValue(m.data);
    }
  }
  line() {
    const lidar = this.type.endsWith("CustomMsg") || this.type.endsWith("PointCloud2");
    return ["topic", this.name, this.type, this.messages, this.first ?? "-", this.last ?? "-",
      this.points, lidar ? this.fnv.hex() : "-", this.motor === null ? "-" : String(this.motor),
      this.firstStamp ?? "-", this.lastStamp ?? "-"].join(" ");
  }
}

async function readMcap(file) {
  const bytes = fs.readFileSync(file);
  const handlers = await loadDecompressHandlers();
  // every record, CRCs validated (chunks, and the data section CRC below); the messages
  const stream = new McapStreamReader({ decompressHandlers: handlers, validateCrcs: true });
  stream.append(bytes);
  let records = 0, dataEnd = null, footer = false;
  const streamed = [];
  for (let r; (r = stream.nextRecord()) !== undefined;) {
    ++records;
    if (r.type === "DataEnd") dataEnd = r;
    if (r.type === "Footer") footer = true;
    if (r.type === "Message") streamed.push(r);
  }
  if (!stream.done() || !footer || dataEnd === null) {
    throw new Error(`${file}: the stream reader did not reach the footer`);
  }
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  };
  // the summary (its CRC validated) and, for a chunked file, the messages through the indexes
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers: handlers });
  if (reader.header.profile !== "ros2") throw new Error(`${file}: profile ${reader.header.profile}`);
  if (dataEnd.dataSectionCrc !== 0) {
    const crc = crc32(bytes.subarray(0, Number(reader.dataEndOffset)));
    if (crc !== dataEnd.dataSectionCrc) throw new Error(`${file}: data section CRC ${crc}`);
  }
  const stats = new Map();
  for (const [id, ch] of reader.channelsById) {
    const schema = reader.schemasById.get(ch.schemaId);
    if (!schema || schema.encoding !== "ros2msg" || ch.messageEncoding !== "cdr") {
      throw new Error(`${file}: ${ch.topic} is not ros2msg/cdr`);
    }
    stats.set(id, new TopicStats(ch.topic, schema.name, new TextDecoder().decode(schema.data)));
  }
  if (reader.chunkIndexes.length > 0) {
    let i = 0;
    for await (const m of reader.readMessages({ validateCrcs: true })) {
      const s = streamed[i++];
      if (!s || s.channelId !== m.channelId || s.logTime !== m.logTime ||
          Buffer.compare(Buffer.from(s.data), Buffer.from(m.data)) !== 0) {
        throw new Error(`${file}: message ${i - 1} differs between the indexed and stream reads`);
      }
    }
    if (i !== streamed.length) throw new Error(`${file}: the indexes hold ${i} messages`);
  }
  const stat = reader.statistics;
  if (stat && Number(stat.messageCount) !== streamed.length) {
    throw new Error(`${file}: Statistics say ${stat.messageCount} messages, ${streamed.length} read`);
  }
  let last = -1n;
  for (const m of streamed) {
    if (m.logTime < last) throw new Error(`${file}: messages out of log-time order`);
    last = m.logTime;
    const s = stats.get(m.channelId);
    if (!s) throw new Error(`${file}: a message on channel ${m.channelId}, not in the summary`);
    s.add(m.logTime, m.data);
  }
  console.log(`mcap ${records} records, ${reader.chunkIndexes.length} chunks, compression ` +
              `${[...new Set(reader.chunkIndexes.map((c) => c.compression || "none"))].join(",") || "-"}`);
  return [...stats.values()];
}

function readRecords(prefix) {
  const topics = JSON.parse(fs.readFileSync(prefix + ".topics.json", "utf8"));
  const stats = new Map();
  for (const t of topics) stats.set(t.id, new TopicStats(t.name, t.type, t.definition));
  const data = fs.readFileSync(prefix + ".records");
  for (let at = 0; at < data.length;) {
    const id = data.readUInt16LE(at);
    const time = data.readBigInt64LE(at + 2);
    const n = data.readUInt32LE(at + 10);
    at += 14;
    stats.get(id).add(time, data.subarray(at, at + n));
    at += n;
  }
  return [...stats.values()];
}

async function main() {
  const [mode, file] = process.argv.slice(2);
  if (!file || (mode !== "mcap" && mode !== "records")) {
    console.error("usage: node read_bag.js mcap FILE | records PREFIX");
    process.exit(2);
  }
  const stats = mode === "mcap" ? await readMcap(file) : readRecords(file);
  stats.sort((a, b) => (a.name < b.name ? -1 : a.name > b.name ? 1 : 0));
  for (const s of stats) console.log(s.line());
}

main().catch((e) => {
  console.error(`read_bag.js: ${e.stack || e}`);
  process.exit(1);
});
