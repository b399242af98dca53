#!/usr/bin/python3
"""to_ros1_bag.py DUMP OUT.bag: a ROS 1 bag (python3-rosbag, lz4 chunks) of the messages that
tests/bag/test_replay_bag.cpp lists in DUMP/messages.txt, one a line:
  image LOG_NS STAMP_NS WIDTH HEIGHT FILE          mono8 pixels in DUMP/FILE
  info LOG_NS STAMP_NS WIDTH HEIGHT MODEL K0..K8 D...
  imu LOG_NS STAMP_NS GX GY GZ AX AY AZ
  pressure LOG_NS STAMP_NS PA
on /camera/image_raw, /camera/camera_info, /imu/data and /pressure (sensor_msgs' ROS 1 definitions)."""
import os
import sys

import genpy
import rosbag
from sensor_msgs.msg import CameraInfo, FluidPressure, Image, Imu


def stamp(ns):
    return genpy.Time(int(ns) // 1000000000, int(ns) % 1000000000)


def main():
    dump, out = sys.argv[1], sys.argv[2]
    with rosbag.Bag(out, "w", compression="lz4", chunk_threshold=262144) as bag:
        for line in open(os.path.join(dump, "messages.txt")):
            f = line.split()
            kind, log, st = f[0], stamp(f[1]), stamp(f[2])
            if kind == "image":
                m = Image()
                m.header.stamp, m.header.frame_id = st, "camera0"
                m.width, m.height = int(f[3]), int(f[4])
                m.encoding, m.step = "mono8", int(f[3])
                m.data = open(os.path.join(dump, f[5]), "rb").read()
                bag.write("/camera/image_raw", m, log)
            elif kind == "info":
                m = CameraInfo()
                m.header.stamp, m.header.frame_id = st, "camera0"
                m.width, m.height, m.distortion_model = int(f[3]), int(f[4]), f[5]
                m.K = [float(x) for x in f[6:15]]
                m.D = [float(x) for x in f[15:]]
                m.R = [1, 0, 0, 0, 1, 0, 0, 0, 1]
                m.P = [m.K[0], 0, m.K[2], 0, 0, m.K[4], m.K[5], 0, 0, 0, 1, 0]
                bag.write("/camera/camera_info", m, log)
            elif kind == "imu":
                m = Imu()
                m.header.stamp, m.header.frame_id = st, "imu"
                m.orientation_covariance[0] = -1
                v = [float(x) for x in f[3:9]]
                m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = v[0:3]
                m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = v[3:6]
                bag.write("/imu/data", m, log)
            elif kind == "pressure":
                m = FluidPressure()
                m.header.stamp, m.header.frame_id = st, "depth"
                m.fluid_pressure = float(f[3])
                bag.write("/pressure", m, log)
            else:
                raise SystemExit("unknown kind " + kind)


if __name__ == "__main__":
    main()
