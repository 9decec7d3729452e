// The 3D view: world ENU (z up, REP-103), orbit controls, and one layer per thing the mission
// knows — mesh, ISEs, viewpoints, clusters, assigned paths, flown trails, UAVs, bounds.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

THREE.Object3D.DEFAULT_UP.set(0, 0, 1);

// No magenta here: that hue is the ISEs' alone.
const UAV_COLOURS = [0x4fb0ff, 0xff9f43, 0x3ecf8e, 0xa3e635, 0xfeca57, 0x54a0ff, 0xff6b6b, 0x1dd1a1];
export const ISE_COLOUR = 0xff2bd6;  // distinctive so a pixel check can find it

export function uavColour(id) {
  return UAV_COLOURS[((id % UAV_COLOURS.length) + UAV_COLOURS.length) % UAV_COLOURS.length];
}

export function clusterColour(id) {
  // Golden-angle hues: neighbouring cluster ids look different.
  return new THREE.Color().setHSL(((id * 137.508) % 360) / 360, 0.75, 0.58);
}

function disposeTree(obj) {
  obj.traverse((o) => {
    if (o.geometry) o.geometry.dispose();
    if (o.material) o.material.dispose();
  });
}

// Camera frustum of a horizontal camera looking along body +x (the UAV's heading): 90 x 60 deg.
function frustumGeometry(depth, hfovDeg = 90, vfovDeg = 60) {
  const hy = depth * Math.tan(THREE.MathUtils.degToRad(hfovDeg / 2));
  const hz = depth * Math.tan(THREE.MathUtils.degToRad(vfovDeg / 2));
  const c = [[depth, hy, hz], [depth, -hy, hz], [depth, -hy, -hz], [depth, hy, -hz]];
  const v = [];
  for (const p of c) v.push(0, 0, 0, ...p);
  for (let i = 0; i < 4; i++) v.push(...c[i], ...c[(i + 1) % 4]);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(v, 3));
  return g;
}

export class View3D {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(0x0d1117);
    container.appendChild(this.renderer.domElement);

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(55, 1, 0.05, 2000);
    this.camera.position.set(-12, -14, 10);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = true;
    this.controls.addEventListener('change', () => this.requestRender());

    this.scene.add(new THREE.HemisphereLight(0xdfe8ff, 0x2a2f36, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(0.4, -0.6, 1);
    this.scene.add(sun);

    this.layers = {};
    for (const name of ['mesh', 'ises', 'viewpoints', 'clusters', 'paths', 'trails', 'bounds', 'uavs', 'grid']) {
      const g = new THREE.Group();
      g.name = name;
      this.layers[name] = g;
      this.scene.add(g);
    }
    this.meshMaterial = new THREE.MeshStandardMaterial({
      color: 0xb8c2cc, roughness: 0.85, metalness: 0.0, side: THREE.DoubleSide,
    });
    this.uavs = new Map();      // id -> {group}
    this.trails = new Map();    // id -> {points: [], line}
    this.fitted = false;
    this.stats = { triangles: 0, ises: 0, viewpoints: 0, clusters: 0 };

    this.dirty = true;
    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
    const loop = () => {
      requestAnimationFrame(loop);
      const moved = this.controls.update();
      if (moved || this.dirty) {
        this.dirty = false;
        this.renderer.render(this.scene, this.camera);
      }
    };
    loop();
  }

  requestRender() {
    this.dirty = true;
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.requestRender();
  }

  setVisible(layer, on) {
    this.layers[layer].visible = on;
    this.requestRender();
  }

  replace(layer, obj) {
    const g = this.layers[layer];
    for (const c of [...g.children]) {
      g.remove(c);
      disposeTree(c);
    }
    if (obj) g.add(obj);
    this.requestRender();
  }

  setBounds(min, max) {
    const box = new THREE.Box3(new THREE.Vector3(...min), new THREE.Vector3(...max));
    const key = JSON.stringify([min, max]);
    if (key === this.boundsKey) return;
    this.boundsKey = key;
    this.replace('bounds', new THREE.Box3Helper(box, 0x6c7a89));
    // Ground grid at the bottom of the volume, 1 m cells.
    const size = box.getSize(new THREE.Vector3());
    const n = Math.ceil(Math.max(size.x, size.y));
    const grid = new THREE.GridHelper(n, n, 0x2c3440, 0x1f262f);
    grid.rotation.x = Math.PI / 2;
    const centre = box.getCenter(new THREE.Vector3());
    grid.position.set(centre.x, centre.y, min[2]);
    this.replace('grid', grid);
    if (!this.fitted) {
      this.fitted = true;
      const r = size.length() / 2;
      this.controls.target.copy(centre);
      this.camera.position.set(centre.x - 1.1 * r, centre.y - 1.6 * r, centre.z + 1.2 * r);
      this.camera.near = Math.max(0.01, r / 500);
      this.camera.far = r * 20;
      this.camera.updateProjectionMatrix();
      this.controls.update();
    }
    this.requestRender();
  }

  setMesh(ply) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(ply.positions, 3));
    if (ply.normals) g.setAttribute('normal', new THREE.BufferAttribute(ply.normals, 3));
    g.setIndex(new THREE.BufferAttribute(ply.indices, 1));
    if (!ply.normals) g.computeVertexNormals();
    this.replace('mesh', new THREE.Mesh(g, this.meshMaterial.clone()));
    this.stats.triangles = ply.indices.length / 3;
  }

  setIses(centres, voxel) {
    const pos = new Float32Array(centres.length * 3);
    centres.forEach((c, i) => pos.set(c, 3 * i));
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    const m = new THREE.PointsMaterial({ color: ISE_COLOUR, size: Math.max(0.12, voxel * 0.9), sizeAttenuation: true });
    this.replace('ises', centres.length ? new THREE.Points(g, m) : null);
    this.stats.ises = centres.length;
  }

  // viewpoints: [{position, yaw, cluster}], clusters: [{id, viewpoints: [index]}]
  setViewpoints(viewpoints, clusters) {
    const arrows = [];
    for (const v of viewpoints) {
      const [x, y, z] = v.position;
      arrows.push(x, y, z, x + 0.6 * Math.cos(v.yaw), y + 0.6 * Math.sin(v.yaw), z);
    }
    const vg = new THREE.BufferGeometry();
    vg.setAttribute('position', new THREE.Float32BufferAttribute(arrows, 3));
    const vp = new THREE.Group();
    vp.add(new THREE.LineSegments(vg, new THREE.LineBasicMaterial({ color: 0xe8edf2 })));
    const pg = new THREE.BufferGeometry();
    pg.setAttribute('position', new THREE.Float32BufferAttribute(viewpoints.flatMap((v) => v.position), 3));
    vp.add(new THREE.Points(pg, new THREE.PointsMaterial({ color: 0xe8edf2, size: 0.22 })));
    this.replace('viewpoints', viewpoints.length ? vp : null);

    // Clusters: members coloured by cluster, joined to the cluster's centroid.
    const cl = new THREE.Group();
    const pts = [];
    const cols = [];
    const spokes = [];
    const spokeCols = [];
    for (const c of clusters) {
      const members = c.viewpoints.map((i) => viewpoints[i]).filter(Boolean);
      if (!members.length) continue;
      const col = clusterColour(c.id);
      const ctr = [0, 1, 2].map((k) => members.reduce((s, m) => s + m.position[k], 0) / members.length);
      for (const m of members) {
        pts.push(...m.position);
        cols.push(col.r, col.g, col.b);
        spokes.push(...ctr, ...m.position);
        spokeCols.push(col.r, col.g, col.b, col.r, col.g, col.b);
      }
    }
    if (pts.length) {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
      g.setAttribute('color', new THREE.Float32BufferAttribute(cols, 3));
      cl.add(new THREE.Points(g, new THREE.PointsMaterial({ size: 0.45, vertexColors: true })));
      const sg = new THREE.BufferGeometry();
      sg.setAttribute('position', new THREE.Float32BufferAttribute(spokes, 3));
      sg.setAttribute('color', new THREE.Float32BufferAttribute(spokeCols, 3));
      cl.add(new THREE.LineSegments(sg, new THREE.LineBasicMaterial({ vertexColors: true, transparent: true, opacity: 0.7 })));
    }
    this.replace('clusters', pts.length ? cl : null);
    this.stats.viewpoints = viewpoints.length;
    this.stats.clusters = clusters.length;
  }

  // plans: {uavId: [[x,y,z], ...]} — the assigned path from each UAV's current position.
  setPaths(plans, positions) {
    const group = new THREE.Group();
    for (const [id, wps] of Object.entries(plans)) {
      if (!wps.length) continue;
      const pts = [];
      const here = positions.get(Number(id));
      if (here) pts.push(new THREE.Vector3(...here));
      for (const w of wps) pts.push(new THREE.Vector3(...w));
      const g = new THREE.BufferGeometry().setFromPoints(pts);
      group.add(new THREE.Line(g, new THREE.LineDashedMaterial({ color: uavColour(Number(id)), dashSize: 0.4, gapSize: 0.2 })));
      group.children[group.children.length - 1].computeLineDistances();
      const wg = new THREE.BufferGeometry().setFromPoints(pts.slice(here ? 1 : 0));
      group.add(new THREE.Points(wg, new THREE.PointsMaterial({ color: uavColour(Number(id)), size: 0.2 })));
    }
    this.replace('paths', group.children.length ? group : null);
  }

  // One UAV's pose: translation [x,y,z], rotation {x,y,z,w} (T_W_B).
  setUav(id, translation, rotation, lost) {
    let u = this.uavs.get(id);
    if (!u) {
      const colour = uavColour(id);
      const group = new THREE.Group();
      const mat = new THREE.MeshStandardMaterial({ color: colour, roughness: 0.5 });
      const body = new THREE.Mesh(new THREE.SphereGeometry(0.22, 16, 12), mat);
      const nose = new THREE.Mesh(new THREE.ConeGeometry(0.14, 0.5, 12), mat.clone());
      nose.rotation.z = -Math.PI / 2;  // cone axis +y -> +x (heading)
      nose.position.x = 0.35;
      const frustum = new THREE.LineSegments(frustumGeometry(1.6), new THREE.LineBasicMaterial({ color: colour }));
      group.add(body, nose, frustum);
      this.layers.uavs.add(group);
      u = { group, mat };
      this.uavs.set(id, u);
    }
    u.group.position.set(...translation);
    u.group.quaternion.set(rotation.x, rotation.y, rotation.z, rotation.w);
    u.mat.opacity = lost ? 0.35 : 1;
    u.mat.transparent = lost;
    this.addTrailPoint(id, translation);
    this.requestRender();
  }

  addTrailPoint(id, p) {
    let t = this.trails.get(id);
    if (!t) {
      t = { points: [], line: null };
      this.trails.set(id, t);
    }
    const last = t.points[t.points.length - 1];
    if (last && Math.hypot(p[0] - last[0], p[1] - last[1], p[2] - last[2]) < 0.05) return;
    t.points.push([...p]);
    if (t.line) {
      this.layers.trails.remove(t.line);
      disposeTree(t.line);
    }
    if (t.points.length < 2) return;
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(t.points.flat(), 3));
    t.line = new THREE.Line(g, new THREE.LineBasicMaterial({ color: uavColour(id) }));
    this.layers.trails.add(t.line);
  }

  // A new mission (sim time went back): forget the history drawn from the old one.
  resetHistory() {
    for (const t of this.trails.values()) if (t.line) disposeTree(t.line);
    this.layers.trails.clear();
    this.trails.clear();
    for (const u of this.uavs.values()) disposeTree(u.group);
    this.layers.uavs.clear();
    this.uavs.clear();
    for (const name of ['mesh', 'ises', 'viewpoints', 'clusters', 'paths']) this.replace(name, null);
    this.stats = { triangles: 0, ises: 0, viewpoints: 0, clusters: 0 };
    this.requestRender();
  }
}
