#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Writes a ROS1 bag as a Livox rig records it, with Python's rosbag (Debian python3-rosbag):
livox_ros_driver/CustomMsg on /livox/lidar (types built at run time by genpy from the driver's
.msg text, which gives the driver's MD5) and std_msgs/String "Position:<deg>,..." on /rotorpos.

Run with Debian's own interpreter (/usr/bin/python3): a Python from another prefix does not see
Debian's ROS packages.

    write_livox_bag.py OUT.bag EXPECTED.csv [MOTOR_SECONDS]

EXPECTED.csv lists every valid point written: x,y,z,t (t = header.stamp + offset_time).
Points with x = y = z = 0 are written too (no-return placeholders) and are not in the CSV.
MOTOR_SECONDS (default 1.2) is how long the motor stream runs from 0.1 s before the first point:
below 1.1 it stops before the LiDAR does.
"""
import math
import sys

import genpy
import genpy.dynamic
import rosbag
import rospy
from std_msgs.msg import String

CUSTOM_MSG = """# Livox publish pointcloud msg format.
Header header             # ROS standard message header
uint64 timebase          # The time of first point
uint32 point_num      # Total number of pointclouds
uint8  lidar_id         # Lidar device id number
uint8[3]  rsvd          # Reserved use
CustomPoint[] points    # Pointcloud data
================================================================================
MSG: std_msgs/Header
uint32 seq
time stamp
string frame_id
================================================================================
MSG: livox_ros_driver/CustomPoint
uint32 offset_time      # offset time relative to the base time
float32 x               # X axis, unit:m
float32 y               # Y axis, unit:m
float32 z               # Z axis, unit:m
uint8 reflectivity      # reflectivity, 0~255
uint8 tag               # livox tag
uint8 line              # laser number in lidar
"""

EXPECTED_MD5 = "e4d6829bdfe657cb6c21a746c86b21a6"


def main(out_bag, expected_csv, motor_seconds):
    types = genpy.dynamic.generate_dynamic("livox_ros_driver/CustomMsg", CUSTOM_MSG)
    CustomMsg = types["livox_ros_driver/CustomMsg"]
    CustomPoint = types["livox_ros_driver/CustomPoint"]
    if CustomMsg._md5sum != EXPECTED_MD5:
        sys.exit("genpy gave MD5 %s, expected %s" % (CustomMsg._md5sum, EXPECTED_MD5))
    t0_ns = 1700000000 * 10**9 + 250000000
    frame_ns = 100 * 10**6  # 10 Hz
    points_per_frame = 200
    rows = []
    with rosbag.Bag(out_bag, "w") as bag:
        # motor: 0.1 turn/s counter-clockwise as the published rig reports it (degrees, negated
        # by the rig file's sign: -1), 200 Hz, from 0.1 s before the first point to 0.1 s after
        for k in range(-20, int(round(motor_seconds * 200)) - 20):
            t_ns = t0_ns + k * 5 * 10**6
            deg = -36.0 * (t_ns - t0_ns) * 1e-9
            msg = String(data="Position:%.6f,Velocity:-36.0" % deg)
            bag.write("/rotorpos", msg, rospy.Time(nsecs=t_ns))
        for f in range(10):
            base_ns = t0_ns + f * frame_ns
            m = CustomMsg()
            m.header.seq = f
            m.header.stamp = rospy.Time(nsecs=base_ns)
            m.header.frame_id = "livox_frame"
            m.timebase = base_ns
            m.lidar_id = 0
            m.rsvd = [0, 0, 0]
            for i in range(points_per_frame):
                p = CustomPoint()
                p.offset_time = i * (frame_ns // points_per_frame)
                if i % 50 == 7:  # no return
                    p.x = p.y = p.z = 0.0
                else:
                    a = 2.0 * math.pi * i / points_per_frame
                    p.x = float(3.0 * math.cos(a))
                    p.y = float(3.0 * math.sin(a))
                    p.z = float(0.1 * f - 0.5)
                    # the float32 value the bag stores
                    xf, yf, zf = (genpy.message.struct.unpack("<f", genpy.message.struct.pack("<f", v))[0]
                                  for v in (p.x, p.y, p.z))
                    rows.append((xf, yf, zf, (base_ns + p.offset_time) * 1e-9))
                p.reflectivity = 100
                p.tag = 0x10
                p.line = i % 4
                m.points.append(p)
            m.point_num = len(m.points)
            bag.write("/livox/lidar", m, rospy.Time(nsecs=base_ns + frame_ns))
    with open(expected_csv, "w") as out:
        out.write("x,y,z,t\n")
        for r in rows:
            out.write("%.9g,%.9g,%.9g,%.9f\n" % r)


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]) if len(sys.argv) == 4 else 1.2)
