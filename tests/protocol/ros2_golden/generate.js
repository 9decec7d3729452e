// Writes golden.json: one sample of every ROS 2 type gsd speaks, serialized by an independent
// ROS 2 serializer (@foxglove/rosmsg2-serialization with the Humble definitions of
// @foxglove/rosmsg-msgs-common; the fields used are the same in Iron and Jazzy).
// tests/protocol/test_ros2_cdr.cpp builds the same samples in C++ and checks both directions:
// our bytes equal these, and these bytes decode to the C++ sample.
//
// Regenerate (needs network once for npm):
//   cd tests/protocol/ros2_golden && npm install && node generate.js
// Samples are chosen to exercise CDR alignment: odd-length strings before 4- and 8-byte
// fields, uint8 and bool before wider fields, empty and non-empty sequences. Floats are exact
// in float32 so that both sides hold the same value.
"use strict";
const fs = require("fs");
const path = require("path");
const { MessageWriter, MessageReader } = require("@foxglove/rosmsg2-serialization");
const common = require("@foxglove/rosmsg-msgs-common");

const defs = common.ros2humble;

// The type and every type it contains, as the writer needs them (the root first).
function definitionsOf(name) {
  const seen = new Map();
  const visit = (n) => {
    if (seen.has(n)) return;
    const d = defs[n];
    if (!d) throw new Error(`no definition for ${n}`);
    seen.set(n, d);
    for (const f of d.definitions) if (f.isComplex && !f.isConstant) visit(f.type);
  };
  visit(name);
  return [...seen.values()];
}

const header = (sec, nanosec, frame_id) => ({ stamp: { sec, nanosec }, frame_id });
const point = { x: 1.5, y: -2.25, z: 0.001 };
const quaternion = { x: 0, y: 0, z: 0.7071067811865476, w: 0.7071067811865476 };
const pose = { position: point, orientation: quaternion };
const poseStamped = { header: header(12, 250000000, "map"), pose };
const transformStamped = {
  header: header(12, 250000000, "map"),
  child_frame_id: "uav0/base_link",
  transform: { translation: { x: 1, y: 2, z: 3 }, rotation: { x: 0, y: 0, z: 0, w: 1 } },
};
const emptyTexture = { header: header(0, 0, ""), format: "", data: new Uint8Array(0) };
const emptyMeshFile = { filename: "", data: new Uint8Array(0) };
const markerBase = {
  pose: { position: { x: 0, y: 0, z: 0 }, orientation: { x: 0, y: 0, z: 0, w: 1 } },
  lifetime: { sec: 0, nanosec: 0 },
  frame_locked: false,
  texture_resource: "",
  texture: emptyTexture,
  uv_coordinates: [],
  mesh_resource: "",
  mesh_file: emptyMeshFile,
  mesh_use_embedded_materials: false,
};
const trianglesMarker = {
  ...markerBase,
  header: header(30, 0, "map"),
  ns: "mesh",
  id: 3,
  type: 11,
  action: 0,
  scale: { x: 1, y: 1, z: 1 },
  color: { r: 0.75, g: 0.5, b: 0.25, a: 1 },
  points: [
    { x: 0, y: 0, z: 0 },
    { x: 1, y: 0, z: 0 },
    { x: 0, y: 1, z: 0.5 },
  ],
  colors: [],
  text: "",
};
const pointsMarker = {
  ...markerBase,
  header: header(30, 0, "map"),
  ns: "ises",
  id: -1,
  type: 8,
  action: 0,
  scale: { x: 0.25, y: 0.25, z: 0.25 },
  color: { r: 1, g: 0, b: 0, a: 0.5 },
  points: [{ x: -3, y: 4.5, z: 2 }],
  colors: [{ r: 0, g: 1, b: 0, a: 1 }],
  text: "ISE",
};

const samples = [
  ["builtin_interfaces/Time", { sec: -7, nanosec: 123456789 }],
  ["std_msgs/Header", header(1700000000, 500, "map")],
  ["std_msgs/String", { data: '{"phase":"running"}' }],
  ["rosgraph_msgs/Clock", { clock: { sec: 1896, nanosec: 200000000 } }],
  ["geometry_msgs/Point", point],
  ["geometry_msgs/Quaternion", quaternion],
  ["geometry_msgs/Pose", pose],
  ["geometry_msgs/PoseStamped", poseStamped],
  ["geometry_msgs/TransformStamped", transformStamped],
  [
    "tf2_msgs/TFMessage",
    {
      transforms: [
        transformStamped,
        { ...transformStamped, child_frame_id: "uav12/base_link", header: header(13, 1, "map") },
      ],
    },
  ],
  [
    "sensor_msgs/Image",
    {
      header: header(5, 100, "uav0/camera"),
      height: 2,
      width: 3,
      encoding: "16UC1",
      is_bigendian: 0,
      step: 6,
      data: new Uint8Array([1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]),
    },
  ],
  [
    "sensor_msgs/CameraInfo",
    {
      header: header(5, 100, "uav0/camera"),
      height: 480,
      width: 640,
      distortion_model: "plumb_bob",
      d: [0, 0, 0, 0, 0],
      k: [525, 0, 319.5, 0, 525, 239.5, 0, 0, 1],
      r: [1, 0, 0, 0, 1, 0, 0, 0, 1],
      p: [525, 0, 319.5, 0, 0, 525, 239.5, 0, 0, 0, 1, 0],
      binning_x: 0,
      binning_y: 0,
      roi: { x_offset: 0, y_offset: 0, height: 0, width: 0, do_rectify: false },
    },
  ],
  [
    "nav_msgs/Path",
    {
      header: header(40, 0, "map"),
      poses: [poseStamped, { ...poseStamped, header: header(41, 0, "map:capture") }],
    },
  ],
  ["visualization_msgs/Marker", pointsMarker],
  ["visualization_msgs/MarkerArray", { markers: [trianglesMarker, pointsMarker] }],
];

const fixtures = samples.map(([type, message]) => {
  const definitions = definitionsOf(type);
  const bytes = new MessageWriter(definitions).writeMessage(message);
  // The independent reader must give the sample back, or the fixture means nothing.
  const back = new MessageReader(definitions).readMessage(bytes);
  if (canonical(back) !== canonical(message)) {
    throw new Error(`${type}: round trip differs`);
  }
  return { type, hex: Buffer.from(bytes).toString("hex") };
});

// JSON with typed arrays as plain arrays and keys sorted (the reader returns fields in
// definition order).
function canonical(value) {
  const plain = (v) => {
    if (ArrayBuffer.isView(v)) return Array.from(v);
    if (Array.isArray(v)) return v.map(plain);
    if (v && typeof v === "object") {
      return Object.fromEntries(Object.keys(v).sort().map((k) => [k, plain(v[k])]));
    }
    return v;
  };
  return JSON.stringify(plain(value));
}

const pkg = (name) =>
  JSON.parse(fs.readFileSync(require.resolve(`${name}/package.json`), "utf8")).version;
const out = {
  generator: "tests/protocol/ros2_golden/generate.js",
  serializer: `@foxglove/rosmsg2-serialization ${pkg("@foxglove/rosmsg2-serialization")}`,
  definitions: `@foxglove/rosmsg-msgs-common ${pkg("@foxglove/rosmsg-msgs-common")} (ros2humble)`,
  fixtures,
};
fs.writeFileSync(path.join(__dirname, "golden.json"), JSON.stringify(out, null, 1) + "\n");
console.log(`wrote ${fixtures.length} fixtures to golden.json`);
