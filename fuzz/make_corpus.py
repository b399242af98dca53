#!/usr/bin/env python3
"""Writes the generated part of netpen's fuzz seed corpus (fuzz/corpus/TARGET/). Run from anywhere:
    python3 fuzz/make_corpus.py
It is deterministic; the files it writes are committed. Config seeds are copies of config/ files, DVL
seeds the Water Linked protocol examples of tests/dvl/waterlinked_examples.hpp (one line each), MAVLink
seeds well-formed frames whose CRC the target repairs (mode byte 0x80), recording seeds small folders in
the fuzz target's "%%"-separated form, and MCAP seeds files written by the same rules as mcap::McapWriter
(a stored chunk, a summary) plus damaged variants."""
import json
import pathlib
import re
import shutil
import struct
import zlib

ROOT = pathlib.Path(__file__).resolve().parent.parent
CORPUS = ROOT / "fuzz" / "corpus"


def out(target, name, data):
    d = CORPUS / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data if isinstance(data, bytes) else data.encode())


def configs():
    out_copy = {
        "ekf_params": ["estimators/ekf.yaml"],
        "scenario": ["scenarios/tank-line.yaml", "scenarios/tank-loop.yaml", "scenarios/sea-cage.yaml"],
    }
    for target, files in out_copy.items():
        for f in files:
            d = CORPUS / target
            d.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(ROOT / "config" / f, d / pathlib.Path(f).name)
    # The scenarios name their onboard profile and world relative to config/scenarios/: the target parses
    # them as config/scenarios/fuzz.yaml, so the same relative paths resolve.


def tag_maps():
    header = ("# netpen tag map (TagSLAM poses.yaml schema). Frame: ENU map (x east, y north, z up);\n"
              "# rotation = rotation vector (rad) of R_ET (tag T in this file's ENU map frame E); *_noise = 1-sigma (m, rad).\n"
              "# quality = netpen extension: observations used and corner reprojection RMS (px).\n")

    def xyz(key, v):
        return (f"            {key}:\n              x: {v[0]}\n              y: {v[1]}\n              z: {v[2]}\n")

    def tag(i):
        return (f"        - id: {i}\n          size: 0.15\n          pose:\n"
                + xyz("position", (0.5 * i, 2.0, -1.0)) + xyz("rotation", (1.2092, 1.2092, 1.2092))
                + xyz("position_noise", (0.001, 0.002, 0.001)) + xyz("rotation_noise", (0.001, 0.001, 0.003))
                + f"          quality:\n            observations: {10 + i}\n            reprojection_rms_px: 0.4\n")
    for n in (1, 3):
        body = "bodies:\n  - map:\n      is_static: true\n      type: simple\n      tags:\n"
        tags = "".join(tag(i) for i in range(n))
        out("tag_map", f"netpen-{n}.yaml", header + body + tags + f"# end of netpen tag map: {n} tags\n")
    # TagSLAM's own form: no netpen header, so no end line; a default size and a body pose.
    out("tag_map", "tagslam-schema-example.yaml",
        "bodies:\n  - rig:\n      is_static: true\n      default_tag_size: 0.2\n"
        "      pose:\n        position: {x: 1, y: 0, z: 0}\n        rotation: {x: 0, y: 0, z: 1.5707963}\n"
        "      tags:\n        - id: 7\n          pose:\n            position: {x: 0, y: 0, z: 0}\n"
        "            rotation: {x: 0, y: 0, z: 0}\n")


def dvl():
    src = (ROOT / "tests" / "dvl" / "waterlinked_examples.hpp").read_text()
    examples = re.findall(r'inline constexpr const char\* (\w+) = R"json\((.*?)\)json";', src, re.S)
    lines = []
    for name, text in examples:
        line = json.dumps(json.loads(text), separators=(",", ":")) + "\n"
        lines.append(line)
        out("dvl", f"{name}.bin", b"\x00" + line.encode())
    out("dvl", "all-pieces.bin", b"\x03" + "".join(lines).encode())
    out("dvl", "short-limit.bin", b"\x41" + "".join(lines).encode())
    out("dvl", "command.bin", b"\x00" + b'{"command":"set_config","parameters":{"speed_of_sound":1480}}\n')


# (msgid, payload length without / with extensions) of messages netpen implements.
MAV = {0: 9, 1: 43, 2: 12, 27: 29, 29: 16, 30: 28, 36: 37, 69: 30, 70: 38, 75: 35, 76: 33, 77: 10,
       102: 117, 111: 18, 116: 24, 137: 16, 253: 54, 331: 232}


def mav_v2(msgid, payload, seq=0, signed=False):
    hdr = bytes([0xFD, len(payload), 0x01 if signed else 0x00, 0, seq, 1, 1,
                 msgid & 0xFF, (msgid >> 8) & 0xFF, msgid >> 16])
    return hdr + payload + b"\0\0" + (bytes(13) if signed else b"")


def mav_v1(msgid, payload, seq=0):
    return bytes([0xFE, len(payload), seq, 1, 1, msgid]) + payload + b"\0\0"


def mavlink():
    stream = b""
    for k, (msgid, n) in enumerate(sorted(MAV.items())):
        payload = bytes((msgid * 7 + i * 13) & 0xFF for i in range(n))
        frame = mav_v2(msgid, payload, seq=k)
        out("mavlink", f"v2-{msgid}.bin", b"\x80" + frame)
        stream += frame
    out("mavlink", "stream.bin", b"\x80" + stream)
    out("mavlink", "stream-pieces.bin", b"\x85" + stream)
    out("mavlink", "v1-heartbeat.bin", b"\x80" + mav_v1(0, bytes(9)))
    out("mavlink", "signed.bin", b"\x80" + mav_v2(0, bytes(9), signed=True))
    out("mavlink", "truncated.bin", b"\x80" + stream[: len(stream) // 2 + 3])
    out("mavlink", "garbage-crc.bin", b"\x00" + stream)


def recording():
    cam = (ROOT / "config" / "cameras" / "sim-640x480.yaml").read_text()
    hdr = ("format: netpen-survey-recording\nversion: 2\ncameras:\n  - cameras/cam0.yaml\n"
           "counts:\n  frames: 2\n  detections: 1\n  imu: 2\n  depth: 1\n  dvl: 1\n"
           "setup:\n  tag_sizes_m: {0: 0.15}\n"
           "  reference_tag: {id: 0, position_m: [1, 2, 3], rpy_deg: [0, 90, 0]}\n"
           "  net: {top_depth_m: 0, bottom_depth_m: 2, polygon_m: [[0, 0], [4, 0], [4, 4]], tag_ids: [0], "
           "tag_offset_m: 0.02}\n")
    frames = "frame,capture_ns,delivery_ns,camera,tags,image\n0,1000,2000,0,1,\n1,3000,4000,0,0,img/1.png\n"
    det_cols = ["frame", "id", "margin", "hamming"] + [f"{p}{i}{a}" for p in "cu" for i in range(4) for a in "xy"]
    dets = ",".join(det_cols) + "\n0,0,55.5,0," + ",".join(str(100 + i) for i in range(16)) + "\n"
    imu = "stamp_ns,gx,gy,gz,ax,ay,az\n1000,0,0,0.01,0,0,-9.81\n2000,0,0,0.01,0,0,-9.81\n"
    depth = "stamp_ns,depth_m\n1500,0.25\n"
    dvlcsv = "stamp_ns,valid,vx,vy,vz\n1500,1,0.1,0,0\n"
    parts = [hdr, cam, frames, dets, imu, depth, dvlcsv]
    out("recording", "full.txt", "".join(p + "%%\n" for p in parts))
    v1 = hdr.replace("version: 2", "version: 1").replace("  dvl: 1\n", "")
    out("recording", "v1.txt", "".join(p + "%%\n" for p in [v1] + parts[1:6]))
    out("recording", "cut.txt", "".join(p + "%%\n" for p in parts[:3]) + dets[:40])


# ---- MCAP (specification format "0"), little-endian records: opcode u8, length u64, content ----
def rec(op, content):
    return struct.pack("<BQ", op, len(content)) + content


def s(text):
    b = text.encode()
    return struct.pack("<I", len(b)) + b


def by(data):
    return struct.pack("<I", len(data)) + data


def mcap_file(chunked=True, summary=True):
    magic = b"\x89MCAP0\r\n"
    schema = rec(0x03, struct.pack("<H", 1) + s("geometry_msgs/msg/Pose") + s("ros2msg") + by(b"float64 x\n"))
    channel = rec(0x04, struct.pack("<HH", 1, 1) + s("/pose") + s("cdr") + struct.pack("<I", 0))
    msgs = [rec(0x05, struct.pack("<HIQQ", 1, i, 10 * i, 10 * i) + bytes([0, 1, 0, 0]) + struct.pack("<d", i))
            for i in range(3)]
    body = magic + rec(0x01, s("ros2") + s("netpen-fuzz-seed"))
    if chunked:
        records = schema + channel + b"".join(msgs)
        chunk_start = len(body)
        chunk = rec(0x06, struct.pack("<QQQI", 0, 20, len(records), zlib.crc32(records) & 0xFFFFFFFF) + s("")
                    + struct.pack("<Q", len(records)) + records)
        body += chunk
        # Message offsets are within the decompressed records: schema, channel, then the messages.
        offsets = b"".join(struct.pack("<QQ", 10 * i, len(schema) + len(channel) + sum(len(m) for m in msgs[:i]))
                           for i in range(3))
        mi_start = len(body)
        body += rec(0x07, struct.pack("<H", 1) + struct.pack("<I", len(offsets)) + offsets)
        mi_end = len(body)
    else:
        body += schema + channel + b"".join(msgs)
    body += rec(0x0F, struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF))  # CRC of everything before
    summary_start = len(body) if summary else 0
    if summary:
        body += schema + channel
        body += rec(0x0B, struct.pack("<QHIIIIQQ", 3, 1, 1, 0, 0, 1 if chunked else 0, 0, 20) + struct.pack("<I", 10)
                    + struct.pack("<HQ", 1, 3))
        if chunked:
            idx = struct.pack("<HQ", 1, mi_start)
            body += rec(0x08, struct.pack("<QQQQ", 0, 20, chunk_start, mi_start - chunk_start) + struct.pack("<I", len(idx))
                        + idx + struct.pack("<Q", mi_end - mi_start) + s("") + struct.pack("<QQ", len(records), len(records)))
    footer_content_no_crc = struct.pack("<QQ", summary_start, 0)
    crc = zlib.crc32(body[summary_start:] + struct.pack("<BQ", 0x02, 20) + footer_content_no_crc) if summary else 0
    body += rec(0x02, footer_content_no_crc + struct.pack("<I", crc & 0xFFFFFFFF if summary else 0))
    return body + magic


def mcap():
    full = mcap_file()
    out("mcap", "chunked.mcap", full)
    out("mcap", "unchunked.mcap", mcap_file(chunked=False, summary=False))
    out("mcap", "truncated.mcap", full[: len(full) * 2 // 3])
    out("mcap", "header-only.mcap", full[:8] + rec(0x01, s("ros2") + s("x")))


def yaml_dict(name, files, extra=()):
    """A libFuzzer dictionary of the keys of some config files, plus YAML's own tokens."""
    keys = set()
    for f in files:
        for m in re.finditer(r"^\s*-?\s*([A-Za-z_][A-Za-z0-9_]*):", (ROOT / f).read_text(), re.M):
            keys.add(m.group(1))
    tokens = [": ", "- ", "[", "]", "{", "}", ", ", "\n", "  ", "---", "...", "&a", "*a", "!!str", "~", "null",
              "true", "false", ".nan", ".inf", "-.inf", "1e308", "-1", "0x10", "# "] + list(extra)
    lines = [f"# libFuzzer dictionary for fuzz_{name}: keys of {', '.join(files)}; written by make_corpus.py"]
    lines += [f'"{k}"' for k in sorted(keys)]
    lines += ['"' + t.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\x0A") + '"' for t in tokens]
    (ROOT / "fuzz" / f"{name}.dict").write_text("\n".join(lines) + "\n")


def dicts():
    yaml_dict("ekf_params", ["config/estimators/ekf.yaml"])
    yaml_dict("scenario", ["config/scenarios/tank-line.yaml", "config/scenarios/sea-cage.yaml",
                           "config/scenarios/tank-loop.yaml"], ["../onboard/tank.yaml", "../worlds/tank.yaml"])
    yaml_dict("tag_map", ["fuzz/corpus/tag_map/netpen-3.yaml", "fuzz/corpus/tag_map/tagslam-schema-example.yaml"], ["# end of netpen tag map: "])
    yaml_dict("recording", ["fuzz/corpus/recording/full.txt"],
              ["%%\n", "netpen-survey-recording", "cameras/cam0.yaml", ",", "\n0,"])
    (ROOT / "fuzz" / "mavlink.dict").write_text(
        "# libFuzzer dictionary for fuzz_mavlink: start bytes, the signed flag, message ids; by make_corpus.py\n"
        + "\n".join(['"\\xFD"', '"\\xFE"', '"\\xFD\\x09\\x00\\x00"', '"\\xFD\\x09\\x01\\x00"']
                    + [f'"\\x{m & 0xFF:02X}\\x{(m >> 8) & 0xFF:02X}\\x00"' for m in sorted(MAV)]) + "\n")
    (ROOT / "fuzz" / "dvl.dict").write_text(
        "# libFuzzer dictionary for fuzz_dvl: the A50's JSON keys and values; by make_corpus.py\n"
        + "\n".join(f'"\\"{k}\\""' for k in ["type", "velocity", "position_local", "response", "vx", "vy", "vz",
                                                "fom", "covariance", "altitude", "velocity_valid", "status", "format",
                                                "transducers", "id", "beam_valid", "distance", "rssi", "nsd",
                                                "time_of_validity", "time_of_transmission", "time", "x", "y", "z",
                                                "std", "roll", "pitch", "yaw", "ts", "success", "error_message",
                                                "response_to", "result", "command", "parameters", "json_v3.1"])
        + '\n"null"\n"true"\n"false"\n"1e999"\n"\\x0A"\n')


if __name__ == "__main__":
    configs()
    tag_maps()
    dvl()
    mavlink()
    recording()
    mcap()
    dicts()
