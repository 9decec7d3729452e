// Built-in scenes: enough structure to exercise the planner and the evaluator the way the
// paper's scenes do (occlusions, thin parts, narrow passages, tall features), no files needed.
#include <cmath>
#include <numbers>

#include "gs/sim/mesh_primitives.h"
#include "gs/sim/scenes.h"

namespace gs::sim {
namespace {

using Eigen::Vector2f;
using Eigen::Vector3f;
constexpr float kPi = std::numbers::pi_v<float>;

TriangleMesh ground(float half_x, float half_y) {
  return makeGroundPlane(Vector2f(-half_x, -half_y), Vector2f(half_x, half_y), 0.f, 8, 8);
}

// Open truss girder between two points: two chords and diagonal struts.
void addTruss(TriangleMesh& m, const Vector3f& a, const Vector3f& b, float depth, int bays) {
  const Vector3f up(0, 0, depth);
  m.append(makeBeam(a, b, 0.1f));
  m.append(makeBeam(a + up, b + up, 0.1f));
  for (int i = 0; i <= bays; ++i) {
    const Vector3f p = a + (b - a) * (static_cast<float>(i) / bays);
    m.append(makeBeam(p, p + up, 0.08f));
    if (i < bays) {
      const Vector3f q = a + (b - a) * (static_cast<float>(i + 1) / bays);
      m.append(makeBeam(p, q + up, 0.06f));
    }
  }
}

TriangleMesh powerplant() {
  TriangleMesh m = ground(45.f, 32.f);
  // Turbine hall: the tallest block, the 15 m of the paper's 65 x 42 x 15 m box.
  m.append(makeBox(Vector3f(-32.5f, -21.f, 0.f), Vector3f(2.f, -2.f, 15.f)));
  // Annex with a gable roof, separated from the hall by a 3 m passage.
  m.append(makeBox(Vector3f(-32.5f, 1.f, 0.f), Vector3f(-4.f, 21.f, 9.f)));
  m.append(makeGableRoof(Vector3f(-32.5f, 1.f, 9.f), Vector2f(-4.f, 21.f), 13.f));
  // Boiler house carrying the flues; a 6 m yard between it and the hall.
  m.append(makeBox(Vector3f(8.f, -21.f, 0.f), Vector3f(32.5f, 8.f, 14.f)));
  // Low workshop in the north-east corner, a 2.5 m slot from the boiler house.
  m.append(makeBox(Vector3f(12.f, 10.5f, 0.f), Vector3f(32.5f, 21.f, 6.f)));
  // Five flues above the boiler house roof, all the same height.
  for (int i = 0; i < 5; ++i) {
    const float y = -17.f + 5.5f * i;
    m.append(makeCylinder(Vector3f(20.f, y, 14.f), 1.6f, 16.f, 24));
  }
  // Pipe rack across the yard between hall and boiler house.
  for (int i = 0; i < 3; ++i) {
    const float y = -12.f + 0.9f * i;
    m.append(makeTube(Vector3f(2.f, y, 6.f), Vector3f(8.f, y, 6.f), 0.35f, 12));
  }
  for (float x : {3.5f, 6.5f}) {
    m.append(makeBeam(Vector3f(x, -12.5f, 0.f), Vector3f(x, -12.5f, 6.f), 0.12f));
    m.append(makeBeam(Vector3f(x, -10.f, 0.f), Vector3f(x, -10.f, 6.f), 0.12f));
  }
  // A long overhead pipe along the passage between hall and annex.
  m.append(makeTube(Vector3f(-30.f, -0.5f, 7.5f), Vector3f(-6.f, -0.5f, 7.5f), 0.3f, 12));
  // Thin gantries: trusses bridging hall roof to boiler-house roof and hall to annex.
  addTruss(m, Vector3f(2.f, -5.f, 13.f), Vector3f(8.f, -5.f, 13.f), 1.0f, 4);
  addTruss(m, Vector3f(-15.f, -2.f, 10.f), Vector3f(-15.f, 1.f, 10.f), 0.8f, 2);
  // Walkway with handrails on the boiler-house roof.
  m.append(makeBox(Vector3f(12.f, -20.f, 14.f), Vector3f(13.f, 6.f, 14.2f)));
  for (float x : {12.f, 13.f}) {
    m.append(makeBeam(Vector3f(x, -20.f, 15.1f), Vector3f(x, 6.f, 15.1f), 0.04f));
  }
  // Storage tank in front of the hall.
  m.append(makeCylinder(Vector3f(-20.f, -26.f, 0.f), 2.5f, 7.f, 32));
  return m;
}

// Body cross-section radius with robe folds, as a function of height fraction t in [0, 1].
TriangleMesh drapedBody(const Vector3f& base, float height, int rings_n, int seg) {
  std::vector<std::vector<Vector3f>> rings;
  TriangleMesh m;
  std::vector<int> start(rings_n + 1);
  for (int r = 0; r <= rings_n; ++r) {
    const float t = static_cast<float>(r) / rings_n;
    const float radius = 4.2f - 2.4f * t + 0.5f * std::sin(t * kPi * 1.5f);
    start[r] = static_cast<int>(m.vertices.size());
    for (int s = 0; s < seg; ++s) {
      const float a = 2.f * kPi * s / seg;
      const float folds = 1.f + 0.07f * std::sin(9.f * a + 3.f * t) * (1.f - 0.6f * t);
      const float rr = radius * folds;
      m.vertices.emplace_back(base.x() + rr * std::cos(a), base.y() + 0.85f * rr * std::sin(a),
                              base.z() + t * height);
    }
  }
  for (int r = 0; r < rings_n; ++r) {
    for (int s = 0; s < seg; ++s) {
      const int a = start[r] + s, b = start[r] + (s + 1) % seg;
      const int c = start[r + 1] + s, d = start[r + 1] + (s + 1) % seg;
      m.faces.emplace_back(a, b, d);
      m.faces.emplace_back(a, d, c);
    }
  }
  // Caps: the bottom sits on the pedestal, the top under the shoulders.
  const int cb = static_cast<int>(m.vertices.size());
  m.vertices.push_back(base);
  const int ct = cb + 1;
  m.vertices.push_back(base + Vector3f(0, 0, height));
  for (int s = 0; s < seg; ++s) {
    m.faces.emplace_back(cb, start[0] + (s + 1) % seg, start[0] + s);
    m.faces.emplace_back(ct, start[rings_n] + s, start[rings_n] + (s + 1) % seg);
  }
  return m;
}

TriangleMesh statue() {
  TriangleMesh m = ground(16.f, 16.f);
  // Stepped pedestal: 20 m square at the base.
  m.append(makeBox(Vector3f(-10.f, -10.f, 0.f), Vector3f(10.f, 10.f, 3.f)));
  m.append(makeBox(Vector3f(-8.f, -8.f, 3.f), Vector3f(8.f, 8.f, 8.f)));
  m.append(makeBox(Vector3f(-6.f, -6.f, 8.f), Vector3f(6.f, 6.f, 18.f)));
  m.append(makeBox(Vector3f(-4.5f, -4.5f, 18.f), Vector3f(4.5f, 4.5f, 20.f)));
  // Draped body, shoulders, head.
  m.append(drapedBody(Vector3f(0.f, 0.f, 20.f), 25.f, 24, 48));
  m.append(makeEllipsoid(Vector3f(0.f, 0.f, 45.f), Vector3f(2.6f, 2.0f, 1.4f), 10, 32));
  m.append(makeEllipsoid(Vector3f(0.f, 0.f, 47.6f), Vector3f(1.3f, 1.4f, 1.7f), 12, 24));
  // Crown: seven sharp spikes radiating from the head.
  for (int i = 0; i < 7; ++i) {
    const float a = kPi * (0.15f + 0.7f * i / 6.f);
    const Vector3f dir(std::cos(a) * 0.9f, -std::sin(a) * 0.9f, 0.45f);
    const Vector3f root(0.f, 0.f, 48.6f);
    const Vector3f tip = root + 3.f * dir.normalized();
    m.append(makeTube(root, root + 0.1f * (tip - root), 0.18f, 6));
    TriangleMesh spike = makeFrustum(Vector3f::Zero(), 0.18f, 0.f, 1.f, 6, true);
    // Align the unit z spike with root->tip.
    const Vector3f axis = tip - root;
    Eigen::Affine3f T = Eigen::Affine3f::Identity();
    T.translate(root);
    T.rotate(Eigen::Quaternionf::FromTwoVectors(Vector3f::UnitZ(), axis.normalized()));
    T.scale(Vector3f(1.f, 1.f, axis.norm()));
    spike.transform(T);
    m.append(spike);
  }
  // Raised right arm with the torch; the left arm holds a tablet against the body.
  const Vector3f shoulder(2.2f, 0.f, 45.f), hand(3.2f, -0.4f, 55.f);
  m.append(makeTube(shoulder, hand, 0.65f, 16));
  m.append(makeFrustum(hand, 0.35f, 0.7f, 2.2f, 16));
  m.append(makeFrustum(hand + Vector3f(0, 0, 2.2f), 0.9f, 0.9f, 0.3f, 16));
  m.append(makeFrustum(hand + Vector3f(0, 0, 2.5f), 0.6f, 0.f, 2.5f, 12));
  m.append(makeBox(Vector3f(-3.8f, -1.8f, 36.f), Vector3f(-2.6f, 0.8f, 40.f)));
  return m;
}

TriangleMesh boxScene() {
  TriangleMesh m = ground(8.f, 8.f);
  m.append(makeBox(Vector3f(-2.f, -2.f, 0.f), Vector3f(2.f, 2.f, 3.f)));
  return m;
}

TriangleMesh cylinderScene() {
  TriangleMesh m = ground(8.f, 8.f);
  m.append(makeCylinder(Vector3f::Zero(), 2.f, 5.f, 48));
  return m;
}

TriangleMesh courtyard() {
  TriangleMesh m = ground(12.f, 12.f);
  const float h = 4.f, t = 0.5f;
  m.append(makeBox(Vector3f(-6.f, -6.f, 0.f), Vector3f(6.f, -6.f + t, h)));        // south
  m.append(makeBox(Vector3f(-6.f, 6.f - t, 0.f), Vector3f(6.f, 6.f, h)));          // north
  m.append(makeBox(Vector3f(6.f - t, -6.f + t, 0.f), Vector3f(6.f, 6.f - t, h)));  // east
  // West wall with a 3 m gate.
  m.append(makeBox(Vector3f(-6.f, -6.f + t, 0.f), Vector3f(-6.f + t, -1.5f, h)));
  m.append(makeBox(Vector3f(-6.f, 1.5f, 0.f), Vector3f(-6.f + t, 6.f - t, h)));
  return m;
}

}  // namespace

std::vector<std::string> builtinSceneNames() {
  return {"powerplant", "statue", "box", "cylinder", "courtyard"};
}

protocol::Result<TriangleMesh> builtinScene(const std::string& name) {
  TriangleMesh m;
  if (name == "powerplant") {
    m = powerplant();
  } else if (name == "statue") {
    m = statue();
  } else if (name == "box") {
    m = boxScene();
  } else if (name == "cylinder") {
    m = cylinderScene();
  } else if (name == "courtyard") {
    m = courtyard();
  } else {
    std::string names;
    for (const auto& n : builtinSceneNames()) names += (names.empty() ? "" : ", ") + n;
    return protocol::makeError("scene.builtin",
                               "unknown scene '" + name + "' (known: " + names + ")");
  }
  m.removeDegenerate();
  return m;
}

}  // namespace gs::sim
