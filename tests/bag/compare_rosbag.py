#!/usr/bin/python3
"""netpen's decode of ROS 1 bags against python3-rosbag's, message by message (a ctest).

compare_rosbag.py BAG_DUMP TAGSLAM_DIR WORK_DIR
  For TagSLAM's test_1, test_7 and test_22 tag_detections.bag.bz2 (test_22 with a T265's nav_msgs/Odometry) (bunzip2'ed into WORK_DIR), the same bags
  rewritten by rosbag with bz2 and lz4 chunks, and a bag of sensor_msgs Image / CompressedImage /
  CameraInfo / Imu / FluidPressure messages that rosbag writes here: every message netpen's bag_dump
  prints must equal rosbag's (receive time, header stamp, ids, corners: netpen corner k = message
  corner 3 - k; image bytes by MD5; every float exactly).
Exit 0 = all equal; 77 = skipped (python3-rosbag or the test data is absent); 1 = a difference.
Test-only: python3-rosbag, python3-roslz4 and python3-sensor-msgs (scripts/install-deps.sh).
"""
import bz2
import hashlib
import json
import math
import os
import subprocess
import sys

try:
    import rosbag
    import rospy
    from sensor_msgs.msg import CameraInfo, CompressedImage, FluidPressure, Image, Imu
except ImportError as e:
    print("SKIP: python3-rosbag / python3-sensor-msgs not importable (%s)" % e)
    sys.exit(77)

dump, tagslam, work = sys.argv[1:4]
if not os.path.isdir(tagslam):
    print("SKIP: %s is absent" % tagslam)
    sys.exit(77)
os.makedirs(work, exist_ok=True)
failures = []


def netpen(bag_path, topics):
    out = subprocess.run([dump, bag_path] + topics, capture_output=True, text=True)
    if out.returncode != 0:
        failures.append("%s: bag_dump failed: %s" % (bag_path, out.stderr))
        return [], []
    lines = [json.loads(l) for l in out.stdout.splitlines()]
    return lines[:-1], lines[-1]["problems"]


def ns(t):
    return t.secs * 1000000000 + t.nsecs


def expected(msg, t, topic):
    e = {"topic": topic, "t_ns": t.to_nsec()}
    if hasattr(msg, "apriltags"):
        e["stamp_ns"] = ns(msg.header.stamp)
        e["tags"] = [{"id": a.id, "hamming": a.hamming,
                      "corners": [[a.corners[3 - k].x, a.corners[3 - k].y] for k in range(4)]} for a in msg.apriltags]
    elif msg._type == "sensor_msgs/Image":
        e.update(stamp_ns=ns(msg.header.stamp), frame_id=msg.header.frame_id, width=msg.width, height=msg.height,
                 step=msg.step, encoding=msg.encoding, format="", data_md5=hashlib.md5(bytes(msg.data)).hexdigest())
    elif msg._type == "sensor_msgs/CompressedImage":
        e.update(stamp_ns=ns(msg.header.stamp), frame_id=msg.header.frame_id, width=0, height=0, step=0, encoding="",
                 format=msg.format, data_md5=hashlib.md5(bytes(msg.data)).hexdigest())
    elif msg._type == "sensor_msgs/CameraInfo":
        e.update(stamp_ns=ns(msg.header.stamp), width=msg.width, height=msg.height,
                 distortion_model=msg.distortion_model, D=list(msg.D), K=list(msg.K), R=list(msg.R), P=list(msg.P))
    elif msg._type == "sensor_msgs/Imu":
        v, a = msg.angular_velocity, msg.linear_acceleration
        e.update(stamp_ns=ns(msg.header.stamp), gyro=[v.x, v.y, v.z], accel=[a.x, a.y, a.z])
    elif msg._type == "sensor_msgs/FluidPressure":
        e.update(stamp_ns=ns(msg.header.stamp), depth_m=(msg.fluid_pressure - 101325.0) / (1025.0 * 9.80665))
    elif msg._type == "nav_msgs/Odometry":
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        n = math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)
        e.update(stamp_ns=ns(msg.header.stamp), frame_id=msg.header.frame_id, child_frame_id=msg.child_frame_id,
                 position=[p.x, p.y, p.z], orientation=[q.x / n, q.y / n, q.z / n, q.w / n],
                 pose_covariance=list(msg.pose.covariance))
    return e


def close(g, r):
    """Equal, but for the unit-quaternion normalisation (netpen's Eigen, rosbag's Python): 1e-15."""
    if g.keys() != r.keys():
        return False
    for k in g:
        if k == "orientation":
            if any(abs(a - b) > 1e-15 for a, b in zip(g[k], r[k])):
                return False
        elif g[k] != r[k]:
            return False
    return True


def compare(bag_path):
    with rosbag.Bag(bag_path) as b:
        topics = sorted(b.get_type_and_topic_info().topics.keys())
        ref = [expected(m, t, topic) for topic, m, t in b.read_messages(topics=topics)]
    got, problems = netpen(bag_path, topics)
    if problems:
        failures.append("%s: netpen reports problems: %s" % (bag_path, problems))
    if len(got) != len(ref):
        failures.append("%s: netpen reads %d messages, rosbag %d" % (bag_path, len(got), len(ref)))
    # rosbag orders equal receive times by connection; netpen by file order: compare as sorted lists.
    key = lambda m: (m["t_ns"], m["topic"], json.dumps(m, sort_keys=True))
    got_s, ref_s = sorted(got, key=key), sorted(ref, key=key)
    bad = 0
    for i, (g, r) in enumerate(zip(got_s, ref_s)):
        if not close(g, r):
            bad += 1
            if bad <= 3:
                failures.append("%s: message %d differs:\n  netpen %s\n  rosbag %s" % (bag_path, i, g, r))
    if [m["t_ns"] for m in got] != sorted(m["t_ns"] for m in got):
        failures.append("%s: netpen's messages are not in time order" % bag_path)
    print("%s: %d messages, %d differ" % (bag_path, len(got), bad))
    return len(got)


def rewrite(src, dst, compression):
    with rosbag.Bag(src) as i, rosbag.Bag(dst, "w", compression=compression, chunk_threshold=16 * 1024) as o:
        for topic, raw, t, conn in i.read_messages(raw=True, return_connection_header=True):
            o.write(topic, raw, t, raw=True, connection_header=conn)


def sensor_bag(path, compression):
    with rosbag.Bag(path, "w", compression=compression, chunk_threshold=4096) as o:
        for k in range(20):
            t = rospy.Time(1700000000 + k // 10, (k % 10) * 100000000 + 7)
            im = Image(height=3, width=4, encoding="bgr8" if k % 2 else "mono8", is_bigendian=0)
            im.step = im.width * (3 if k % 2 else 1)
            im.data = bytes((7 * k + j) % 256 for j in range(im.step * im.height))
            im.header.stamp, im.header.frame_id, im.header.seq = t, "cam", k
            o.write("/cam/image_raw", im, t)
            c = CompressedImage(format="png", data=bytes(range(k + 1)))
            c.header.stamp = t
            o.write("/cam/image_raw/compressed", c, t)
            ci = CameraInfo(height=480, width=640, distortion_model="plumb_bob", D=[0.1 * k, -0.2, 1e-3, 0.0, 0.5],
                            K=[500.5 + k, 0, 320.25, 0, 501.0, 240.5, 0, 0, 1], R=[1, 0, 0, 0, 1, 0, 0, 0, 1],
                            P=[500.5, 0, 320.25, 0, 0, 501, 240.5, 0, 0, 0, 1, 0])
            ci.header.stamp = t
            o.write("/cam/camera_info", ci, t + rospy.Duration(0, 1000))
            imu = Imu()
            imu.header.stamp = t + rospy.Duration(0, 500)
            imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z = 0.01 * k, -0.02, 1.0 / 3
            imu.linear_acceleration.x, imu.linear_acceleration.y, imu.linear_acceleration.z = 0.1, 0.2 * k, -9.81
            o.write("/imu", imu, t + rospy.Duration(0, 500))
            p = FluidPressure(fluid_pressure=101325.0 + 1000.0 * k + 0.125, variance=4.0)
            p.header.stamp = t
            o.write("/pressure", p, t + rospy.Duration(0, 250))


total = 0
for case in ("test_1", "test_7", "test_22"):
    src = os.path.join(tagslam, case, "tag_detections.bag.bz2")
    plain = os.path.join(work, case + ".bag")
    with open(src, "rb") as f, open(plain, "wb") as o:
        o.write(bz2.decompress(f.read()))
    total += compare(plain)
    for comp in ("bz2", "lz4"):
        out = os.path.join(work, "%s_%s.bag" % (case, comp))
        rewrite(plain, out, comp)
        total += compare(out)
for comp in ("none", "bz2", "lz4"):
    out = os.path.join(work, "sensors_%s.bag" % comp)
    sensor_bag(out, comp)
    total += compare(out)

for f in failures:
    print("FAIL: " + f)
print("%d messages compared, %d failure(s)" % (total, len(failures)))
sys.exit(1 if failures else 0)
