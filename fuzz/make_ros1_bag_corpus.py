#!/usr/bin/python3
"""make_ros1_bag_corpus.py: the seed corpus of fuzz_ros1_bag (fuzz/corpus/ros1_bag/), written by
python3-rosbag (Debian's, the reference writer) so that the seeds are real ROS 1 bags, not netpen's
idea of one: tag detections (apriltag_msgs/ApriltagArrayStamped, TagSLAM's definition), odometry
(nav_msgs/Odometry), an image, camera info, IMU and pressure (sensor_msgs), in uncompressed, bz2 and
lz4 chunks; one closed bag cut short (no index: the reader's linear scan). Run with /usr/bin/python3."""
import os
import sys

import genpy
import genpy.dynamic
import rosbag
from sensor_msgs.msg import CameraInfo, FluidPressure, Image, Imu

HEADER = """uint32 seq
time stamp
string frame_id"""
POINT = "float64 x\nfloat64 y\nfloat64 z"
DEFS = {
    "apriltag_msgs/ApriltagArrayStamped": "Header header\nApriltag[] apriltags\n"
    + "=" * 80 + "\nMSG: std_msgs/Header\n" + HEADER + "\n"
    + "=" * 80 + "\nMSG: apriltag_msgs/Apriltag\nint32 id\nstring family\nint32 hamming\nint32 border\n"
    "int32 bits\ngeometry_msgs/Point center\ngeometry_msgs/Point[4] corners\n"
    + "=" * 80 + "\nMSG: geometry_msgs/Point\n" + POINT + "\n",
    "nav_msgs/Odometry": "Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
    "geometry_msgs/TwistWithCovariance twist\n"
    + "=" * 80 + "\nMSG: std_msgs/Header\n" + HEADER + "\n"
    + "=" * 80 + "\nMSG: geometry_msgs/PoseWithCovariance\ngeometry_msgs/Pose pose\nfloat64[36] covariance\n"
    + "=" * 80 + "\nMSG: geometry_msgs/Pose\ngeometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n"
    + "=" * 80 + "\nMSG: geometry_msgs/Point\n" + POINT + "\n"
    + "=" * 80 + "\nMSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"
    + "=" * 80 + "\nMSG: geometry_msgs/TwistWithCovariance\ngeometry_msgs/Twist twist\nfloat64[36] covariance\n"
    + "=" * 80 + "\nMSG: geometry_msgs/Twist\ngeometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n"
    + "=" * 80 + "\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n",
}
TYPES = {}
for name, text in DEFS.items():
    TYPES.update(genpy.dynamic.generate_dynamic(name, text))


def t(sec):
    return genpy.Time.from_sec(sec)


def tags(k, stamp):
    m = TYPES["apriltag_msgs/ApriltagArrayStamped"]()
    m.header.stamp, m.header.frame_id = stamp, "cam0"
    for i in range(k % 3):
        a = TYPES["apriltag_msgs/Apriltag"]()
        a.id, a.family, a.hamming, a.border, a.bits = i, "36h11", 0, 1, 6
        a.center = TYPES["geometry_msgs/Point"](x=320.0 + i, y=240.0, z=0.0)
        a.corners = [TYPES["geometry_msgs/Point"](x=300.0 + 40 * (c in (1, 2)), y=220.0 + 40 * (c >= 2), z=0.0)
                     for c in range(4)]
        m.apriltags.append(a)
    return m


def odom(k, stamp):
    m = TYPES["nav_msgs/Odometry"]()
    m.header.stamp, m.header.frame_id, m.child_frame_id = stamp, "odom", "camera_pose_frame"
    m.pose.pose.position.x = 0.01 * k
    m.pose.pose.orientation.w = 1.0
    m.pose.covariance = [0.0] * 36
    m.twist.covariance = [0.0] * 36
    return m


def sensors(bag, k, stamp):
    img = Image()
    img.header.stamp, img.header.frame_id = stamp, "cam0"
    img.width, img.height, img.encoding, img.step = 8, 4, "mono8", 8
    img.data = bytes(range(32))
    bag.write("/camera/image_raw", img, stamp)
    info = CameraInfo()
    info.header.stamp, info.width, info.height, info.distortion_model = stamp, 8, 4, "plumb_bob"
    info.K = [4, 0, 4, 0, 4, 2, 0, 0, 1]
    info.D = [0.0] * 5
    info.R = [1, 0, 0, 0, 1, 0, 0, 0, 1]
    info.P = [4, 0, 4, 0, 0, 4, 2, 0, 0, 0, 1, 0]
    bag.write("/camera/camera_info", info, stamp)
    imu = Imu()
    imu.header.stamp = stamp
    imu.orientation.w = 1.0
    imu.linear_acceleration.z = 9.81
    bag.write("/imu/data", imu, stamp)
    p = FluidPressure()
    p.header.stamp, p.fluid_pressure = stamp, 101325.0 + 1000.0 * k
    bag.write("/pressure", p, stamp)


def write(path, compression, what, n=3):
    # Small bags (a few kB: the message definitions are most of it) keep the fuzzer fast.
    with rosbag.Bag(path, "w", compression=compression, chunk_threshold=1024) as bag:
        for k in range(n):
            s = t(1000.0 + 0.25 * k)
            if "tags" in what:
                bag.write("/detector/tags/left", tags(k, s), s)
            if "odom" in what:
                bag.write("/camera/odom/sample", odom(k, t(1000.0 + 0.25 * k - 0.05)), t(1000.0 + 0.25 * k + 0.01))
            if "sensors" in what:
                sensors(bag, k, s)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "corpus", "ros1_bag")
    os.makedirs(out, exist_ok=True)
    for name in os.listdir(out):
        os.remove(os.path.join(out, name))
    for comp in ("none", "bz2", "lz4"):
        write(os.path.join(out, "tags-%s.bag" % comp), comp, ("tags",))
    write(os.path.join(out, "odom-none.bag"), "none", ("odom",))
    write(os.path.join(out, "tags-odom-bz2.bag"), "bz2", ("tags", "odom"), n=2)
    write(os.path.join(out, "sensors-lz4.bag"), "lz4", ("sensors",), n=2)
    full = os.path.join(out, "tags-odom-bz2.bag")
    data = open(full, "rb").read()
    # A bag cut short: its index_pos points past the end, so the reader scans what is left.
    open(os.path.join(out, "truncated.bag"), "wb").write(data[: len(data) * 2 // 3])
    for name in sorted(os.listdir(out)):
        print(name, os.path.getsize(os.path.join(out, name)))


if __name__ == "__main__":
    main()
