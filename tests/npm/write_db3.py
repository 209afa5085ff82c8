# SPDX-License-Identifier: Apache-2.0
# Copyright (c) 2026 the limo-calib authors
"""rosbag2 sqlite3 files of the recording write_bags.js serialised, written with python3's sqlite3.

    python3 write_db3.py REC_DIR OUT_DIR

Reads OUT_DIR/<kind>.records (write_bags.js: [u16 topic_id][i64 receive ns][u32 n][n CDR bytes])
and writes
  OUT_DIR/custom_string.db3  the schema of ROS 2 Humble (schema_version 3): topics without
                             type_description_hash, no message_definitions table
  OUT_DIR/cloud_joint.db3    the schema of Jazzy and later (schema_version 4): topics with
                             type_description_hash, message_definitions with the ros2msg texts
                             of REC_DIR/schema_*.msg
Rows are inserted in receive order, as rosbag2 does; `timestamp` is the receive time.
"""
import os
import sqlite3
import struct
import sys

QOS = ("- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  deadline:\n"
       "    sec: 2147483647\n    nsec: 4294967295\n  lifespan:\n    sec: 2147483647\n"
       "    nsec: 4294967295\n  liveliness: 1\n  liveliness_lease_duration:\n"
       "    sec: 2147483647\n    nsec: 4294967295\n  avoid_ros_namespace_conventions: false")

KINDS = {
    "custom_string": ("humble", [("/livox/lidar", "livox_ros_driver2/msg/CustomMsg", None),
                                 ("/motor", "std_msgs/msg/String", None)]),
    "cloud_joint": ("jazzy", [("/livox/lidar", "sensor_msgs/msg/PointCloud2",
                               "schema_point_cloud2.msg"),
                              ("/motor", "sensor_msgs/msg/JointState", "schema_joint_state.msg")]),
}

HUMBLE = """
CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);
CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,metadata TEXT NOT NULL);
CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL);
CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL, data BLOB NOT NULL);
CREATE INDEX timestamp_idx ON messages (timestamp ASC);
INSERT INTO schema VALUES (3, 'humble');
"""

JAZZY = """
CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);
CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,metadata TEXT NOT NULL);
CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL,type_description_hash TEXT NOT NULL);
CREATE TABLE message_definitions(id INTEGER PRIMARY KEY,topic_type TEXT NOT NULL,encoding TEXT NOT NULL,encoded_message_definition TEXT NOT NULL,type_description_hash TEXT NOT NULL);
CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL, data BLOB NOT NULL);
CREATE INDEX timestamp_idx ON messages (timestamp ASC);
INSERT INTO schema VALUES (4, 'jazzy');
"""


def records(path):
    with open(path, "rb") as f:
        data = f.read()
    at = 0
    while at < len(data):
        topic_id, ns, n = struct.unpack_from("<HqI", data, at)
        at += 14
        if at + n > len(data):
            raise ValueError(f"{path}: truncated record")
        yield topic_id, ns, data[at:at + n]
        at += n


def write(rec_dir, out_dir, kind):
    distro, topics = KINDS[kind]
    path = os.path.join(out_dir, kind + ".db3")
    if os.path.exists(path):
        os.remove(path)
    db = sqlite3.connect(path)
    db.executescript(HUMBLE if distro == "humble" else JAZZY)
    for i, (name, type_name, schema) in enumerate(topics, start=1):
        if distro == "humble":
            db.execute("INSERT INTO topics VALUES (?, ?, ?, 'cdr', ?)", (i, name, type_name, QOS))
        else:
            db.execute("INSERT INTO topics VALUES (?, ?, ?, 'cdr', ?, '')",
                       (i, name, type_name, QOS))
            with open(os.path.join(rec_dir, schema), encoding="utf-8") as f:
                text = f.read()
            db.execute("INSERT INTO message_definitions VALUES (?, ?, 'ros2msg', ?, '')",
                       (i, type_name, text))
    db.executemany("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)",
                   records(os.path.join(out_dir, kind + ".records")))
    db.commit()
    count = db.execute("SELECT COUNT(*) FROM messages").fetchone()[0]
    db.close()
    print(f"{path}: {count} messages ({distro} schema)")


def main():
    if len(sys.argv) != 3:
        print("usage: python3 write_db3.py REC_DIR OUT_DIR", file=sys.stderr)
        return 2
    for kind in KINDS:
        write(sys.argv[1], sys.argv[2], kind)
    return 0


if __name__ == "__main__":
    sys.exit(main())
