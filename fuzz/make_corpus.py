#!/usr/bin/env python3
"""Writes the seed corpus of fuzz/ (fuzz/corpus/<harness>/). Run by hand when an input format
changes; its output is committed, so scripts/fuzz.sh and CI do not need Python."""
import json
import os
import random
import struct
import zlib

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus")
repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def put(harness, name, data):
    d = os.path.join(root, harness)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


# --- JSON codecs: type byte (see fuzz_json.cpp) + the document ------------------------------
pose = {"translation": [1.0, -2.5, 3.0], "rotation": {"x": 0.0, "y": 0.0, "z": 0.7071068, "w": 0.7071068}}
camera = {"width": 16, "height": 12, "fx": 12.0, "fy": 12.0, "cx": 7.5, "cy": 5.5,
          "min_range": 0.2, "max_range": 10.0, "T_B_C": pose}
state = {"uav_id": 1, "stamp_ns": 1000000, "T_W_B": pose, "velocity_W": [0.5, 0.0, -0.1],
         "status": "flying", "plan_id": 7, "waypoint_index": 2, "distance_flown_m": 12.5}
waypoint = {"x": 1.0, "y": 2.0, "z": 3.0, "yaw": 0.5, "capture": True, "hold_s": 0.0}
docs = [
    pose,
    camera,
    {"uav_id": 1, "protocol_version": 1, "camera": camera},
    {"uav_id": 2, "seq": 5, "stamp_ns": 123, "T_W_B": pose,
     "image": {"width": 2, "height": 2, "depth_mm_b64": "6AMAANAH6AM="}},
    state,
    waypoint,
    {"uav_id": 1, "plan_id": 3, "waypoints": [waypoint, dict(waypoint, capture=False, hold_s=2.0)]},
    {"phase": "running", "sim_time_ns": 5000000000, "ises_left": 12, "frames_integrated": 40},
    {"step_id": 9, "sim_time_ns": 900000000, "step_ns": 100000000, "hold_ns": 0,
     "plans": [{"uav_id": 1, "plan_id": 3}, {"uav_id": 2, "plan_id": 4}]},
    {"uav_id": 1, "step_id": 9, "last_frame_seq": 5, "state": state},
]
for i, d in enumerate(docs):
    put("json", "type%02d.json" % i, bytes([i]) + json.dumps(d).encode())
put("json", "base64", bytes([10]) + b"6AMAANAH6AM=")
put("json", "status", bytes([11]) + b"capturing")
put("json", "malformed", bytes([4]) + b'{"uav_id": 1, "status": ')

# --- scenario YAML: the repository's own scenarios --------------------------------------------
scen = os.path.join(repo, "sim_clients", "scenarios")
for name in sorted(os.listdir(scen)):
    if name.endswith(".yaml"):
        with open(os.path.join(scen, name), "rb") as f:
            put("scenario", name, f.read())

# --- PLY: a tetrahedron in every encoding, a quad, a file with extra elements -----------------
verts = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def ply_header(fmt, extra=""):
    return ("ply\nformat %s 1.0\ncomment fuzz seed\nelement vertex 4\nproperty float x\n"
            "property float y\nproperty float z\n%selement face 4\n"
            "property list uchar int vertex_indices\nend_header\n" % (fmt, extra))


ascii_body = "".join("%g %g %g\n" % v for v in verts) + "".join("3 %d %d %d\n" % f for f in faces)
put("ply", "ascii.ply", ply_header("ascii") + ascii_body)
for fmt, e in (("binary_little_endian", "<"), ("binary_big_endian", ">")):
    body = b"".join(struct.pack(e + "3f", *v) for v in verts)
    body += b"".join(struct.pack(e + "B3i", 3, *f) for f in faces)
    put("ply", fmt + ".ply", ply_header(fmt).encode() + body)
put("ply", "quad_extra.ply",
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\n"
    "property double z\nproperty uchar red\nelement face 1\nproperty list uint8 uint32 vertex_index\n"
    "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n"
    "0 0 0 1\n1 0 0 2\n1 1 0 3\n0 1 0 4\n4 0 1 2 3\n0 1\n")

# --- TSPLIB -----------------------------------------------------------------------------------
put("tsplib", "euc2d.tsp", "NAME : seed5\nTYPE : TSP\nCOMMENT : fuzz seed\nDIMENSION : 5\n"
    "EDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 10 0\n3 10 10\n4 0 10\n5 5 5\nEOF\n")
put("tsplib", "geo.tsp", "NAME: g3\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: GEO\n"
    "NODE_COORD_SECTION\n1 38.24 20.42\n2 39.57 26.15\n3 40.56 25.32\nEOF\n")
put("tsplib", "euc3d.tsp", "NAME: c3\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EUC_3D\n"
    "NODE_COORD_SECTION\n1 0 0 0\n2 1 2 3\n3 -1 4 2.5\nEOF\n")
put("tsplib", "att.tsp", "NAME: a4\nTYPE: TSP\nDIMENSION: 4\nEDGE_WEIGHT_TYPE: ATT\n"
    "NODE_COORD_SECTION\n1 6734 1453\n2 2233 10\n3 5530 1424\n4 401 841\nEOF\n")
put("tsplib", "full.atsp", "NAME: br4\nTYPE: ATSP\nDIMENSION: 4\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
    "EDGE_WEIGHT_FORMAT: FULL_MATRIX\nEDGE_WEIGHT_SECTION\n9999 3 5 48\n3 9999 3 48\n"
    "5 3 9999 72\n48 48 74 9999\nEOF\n")
put("tsplib", "upper_row.tsp", "NAME: u4\nTYPE: TSP\nDIMENSION: 4\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
    "EDGE_WEIGHT_FORMAT: UPPER_ROW\nEDGE_WEIGHT_SECTION\n1 2 3\n4 5\n6\nEOF\n")
put("tsplib", "lower_diag.tsp", "NAME: l3\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
    "EDGE_WEIGHT_FORMAT: LOWER_DIAG_ROW\nEDGE_WEIGHT_SECTION\n0 1 0 2 3 0\nEOF\n")
put("tsplib", "seed5.tour", "NAME : seed5.tour\nTYPE : TOUR\nDIMENSION : 5\nTOUR_SECTION\n1\n2\n3\n4\n5\n-1\nEOF\n")

# --- map snapshot: mode byte + snapshot (see fuzz_map_snapshot.cpp) ---------------------------
def fnv1a(b):
    h = 1469598103934665603  # mapping/src/hash.h
    for c in b:
        h ^= c
        h = (h * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


def snapshot(blocks):
    out = b"GSTSDF\0\0" + struct.pack("<II", 1, 8 + 4 + 4 + 8 + 4 + 4 + 4 + 48 + 8)
    out += struct.pack("<difff", 0.3, 4, 1.0e4, 0.3, 0.0)[:8 + 4 + 4 + 4]
    out += struct.pack("<6d", -10, -10, 0, 10, 10, 20)
    out += struct.pack("<Q", len(blocks))
    rnd = random.Random(7)
    for idx in blocks:
        out += struct.pack("<3i", *idx)
        for _ in range(512):
            out += struct.pack("<ff", rnd.uniform(-1.2, 1.2), rnd.choice([0.0, 0.5, 2.0]))
    return out + struct.pack("<Q", fnv1a(out))


put("map_snapshot", "empty_fixed", b"\1" + snapshot([]))
put("map_snapshot", "empty_raw", b"\0" + snapshot([]))
put("map_snapshot", "one_block", b"\1" + snapshot([(0, -1, 2)]))

# --- REST frame upload: flags, u16 meta length, meta, depth (see fuzz_frame_upload.cpp) -----
meta = json.dumps({"seq": 4, "stamp_ns": 1000, "T_W_B": pose}).encode()
rows = [[(1000 + 37 * (u + 16 * v)) % 12000 for u in range(16)] for v in range(12)]


def png16(w, h, pix, bit_depth=16, colour=0):
    raw = b"".join(b"\0" + b"".join(struct.pack(">H", p) for p in row) for row in pix)

    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", w, h, bit_depth, colour, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw, 9))
            + chunk(b"IEND", b""))


def upload(flags, m, depth):
    return bytes([flags]) + struct.pack("<H", len(m)) + m + depth


raw = b"".join(struct.pack("<H", p) for row in rows for p in row)
put("frame_upload", "png", upload(1, meta, png16(16, 12, rows)))
put("frame_upload", "raw", upload(0, meta, raw))
put("frame_upload", "png_wrong_size", upload(1, meta, png16(8, 6, [r[:8] for r in rows[:6]])))
put("frame_upload", "png_huge_header", upload(1, meta, png16(8000, 8000, [[0]])[:33]))
put("frame_upload", "bad_meta", upload(0, b'{"seq": -1}', raw))

# --- DDS samples: FuzzedDataProvider input, any bytes; a few lengths and patterns ------------
rnd = random.Random(23)
for i in range(7):
    n = 64 + 96 * i
    put("dds_sample", "random%d" % i, bytes(rnd.randrange(256) for _ in range(n)) + bytes([i]))
put("dds_sample", "zeros", bytes(512))

# --- ROS 2 wire: type byte (see fuzz_ros2.cpp) + a CDR sample; seeds are the golden fixtures ---
with open(os.path.join(repo, "tests", "protocol", "ros2_golden", "golden.json")) as f:
    golden = {g["type"]: bytes.fromhex(g["hex"]) for g in json.load(f)["fixtures"]}
ros2_types = ["sensor_msgs/Image", "sensor_msgs/CameraInfo", "geometry_msgs/PoseStamped",
              "std_msgs/String", "nav_msgs/Path", "rosgraph_msgs/Clock", "tf2_msgs/TFMessage",
              "visualization_msgs/MarkerArray"]
for i, t in enumerate(ros2_types):
    put("ros2", t.replace("/", "_"), bytes([i]) + golden[t])
status = '{"state":"flying","plan_stamp_ns":5,"waypoint":2,"distance_m":1.5}'.encode() + b"\0"
put("ros2", "status_json", bytes([3, 0, 1, 0, 0]) + struct.pack("<I", len(status)) + status)
