# SPDX-License-Identifier: Apache-2.0
# Copyright (c) 2026 the limo-calib authors
"""A rosbag2 sqlite3 file (limo's) read with python3's sqlite3, for tests/test_bag_independent.cpp.

    python3 read_db3.py FILE.db3 PREFIX

Checks the rosbag2 tables (schema, topics, messages, message_definitions), that every message
belongs to a topic, starts with a little-endian CDR encapsulation header (00 01 00 00) and that
rows are in receive-time order, then prints one line per topic
    db3 NAME TYPE SERIALIZATION_FORMAT MESSAGES FIRST_NS LAST_NS
and writes the messages for `node read_bag.js records PREFIX`: PREFIX.records
([u16 topic id][i64 timestamp][u32 n][n bytes], in id order) and PREFIX.topics.json (id, name,
type, the ros2msg definition). Exit status 0 when everything checks.
"""
import json
import sqlite3
import struct
import sys


def main():
    if len(sys.argv) != 3:
        print("usage: python3 read_db3.py FILE.db3 PREFIX", file=sys.stderr)
        return 2
    path, prefix = sys.argv[1], sys.argv[2]
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    tables = {r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
    for t in ("schema", "topics", "messages", "message_definitions"):
        if t not in tables:
            raise SystemExit(f"{path}: no table {t}")
    version = db.execute("SELECT schema_version FROM schema").fetchone()[0]
    print(f"schema_version {version}")
    definitions = {}
    for type_name, encoding, text in db.execute(
            "SELECT topic_type, encoding, encoded_message_definition FROM message_definitions"):
        if encoding != "ros2msg":
            raise SystemExit(f"{path}: {type_name} definition encoded as {encoding}")
        definitions[type_name] = text
    topics = []
    for tid, name, type_name, fmt in db.execute(
            "SELECT id, name, type, serialization_format FROM topics ORDER BY id"):
        if type_name not in definitions:
            raise SystemExit(f"{path}: no message definition for {type_name}")
        topics.append({"id": tid, "name": name, "type": type_name, "format": fmt,
                       "definition": definitions[type_name], "messages": 0,
                       "first": None, "last": None})
    by_id = {t["id"]: t for t in topics}
    last = None
    parts = []
    for tid, stamp, data in db.execute(
            "SELECT topic_id, timestamp, data FROM messages ORDER BY id"):
        t = by_id.get(tid)
        if t is None:
            raise SystemExit(f"{path}: a message of unknown topic id {tid}")
        if bytes(data[:4]) != b"\x00\x01\x00\x00":
            raise SystemExit(f"{path}: {t['name']}: not little-endian CDR: {bytes(data[:4])!r}")
        if last is not None and stamp < last:
            raise SystemExit(f"{path}: rows out of timestamp order")
        last = stamp
        t["messages"] += 1
        if t["first"] is None:
            t["first"] = stamp
        t["last"] = stamp
        parts.append(struct.pack("<HqI", tid, stamp, len(data)))
        parts.append(bytes(data))
    db.close()
    with open(prefix + ".records", "wb") as f:
        f.write(b"".join(parts))
    with open(prefix + ".topics.json", "w", encoding="utf-8") as f:
        json.dump([{k: t[k] for k in ("id", "name", "type", "definition")} for t in topics], f)
    for t in sorted(topics, key=lambda t: t["name"]):
        print(f"db3 {t['name']} {t['type']} {t['format']} {t['messages']} {t['first']} {t['last']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
