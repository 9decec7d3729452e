#include "gs/sim/scenes.h"

#include <cmath>

#include "gs/sim/mesh_io.h"

namespace gs::sim {

protocol::Status applySceneTransform(TriangleMesh& mesh, const protocol::SceneSpec& spec) {
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  switch (spec.up) {
    case 'z':
      break;
    case 'y':  // (x, y, z) -> (x, -z, y): +y becomes +z, still right-handed
      R << 1, 0, 0, 0, 0, -1, 0, 1, 0;
      break;
    case 'x':  // cyclic (x, y, z) -> (y, z, x): +x becomes +z
      R << 0, 1, 0, 0, 0, 1, 1, 0, 0;
      break;
    default:
      return protocol::makeError("scene.up",
                                 std::string("must be x, y or z, got '") + spec.up + "'");
  }
  Eigen::Affine3f T = Eigen::Affine3f::Identity();
  T.linear() = R;
  mesh.transform(T);

  const Eigen::AlignedBox3f box = mesh.bounds();
  if (box.isEmpty()) return protocol::makeError("scene", "mesh is empty");
  float s = static_cast<float>(spec.scale);
  if (spec.fit) {
    const Eigen::Vector3f ext = box.sizes();
    float best = std::numeric_limits<float>::infinity();
    for (int k = 0; k < 3; ++k) {
      const float want = static_cast<float>((*spec.fit)[k]);
      if (want < 0.f) return protocol::makeError("scene.fit", "entries must be >= 0");
      if (want > 0.f && ext[k] > 0.f) best = std::min(best, want / ext[k]);
    }
    if (!std::isfinite(best)) {
      return protocol::makeError("scene.fit", "needs a positive entry on an axis the mesh spans");
    }
    s = best;
  }
  if (!(s > 0.f) || !std::isfinite(s)) return protocol::makeError("scene.scale", "must be > 0");
  T = Eigen::Affine3f::Identity();
  T.linear() *= s;
  mesh.transform(T);

  const Eigen::AlignedBox3f scaled = mesh.bounds();
  Eigen::Vector3f shift = spec.translation.cast<float>();
  if (spec.center_xy) shift.head<2>() -= scaled.center().head<2>();
  if (spec.ground_to_zero) shift.z() -= scaled.min().z();
  for (auto& v : mesh.vertices) v += shift;
  return std::nullopt;
}

protocol::Result<TriangleMesh> loadScene(const protocol::SceneSpec& spec,
                                         const std::filesystem::path& base_dir) {
  const bool has_builtin = !spec.builtin.empty();
  const bool has_mesh = !spec.mesh.empty();
  if (has_builtin == has_mesh) {
    return protocol::makeError("scene", "exactly one of scene.builtin and scene.mesh is needed");
  }
  TriangleMesh mesh;
  protocol::SceneSpec spec_used = spec;
  if (has_builtin) {
    auto built = builtinScene(spec.builtin);
    if (!built) return built.error();
    mesh = std::move(built).value();
  } else {
    std::filesystem::path p = spec.mesh;
    if (p.is_relative() && !base_dir.empty()) p = base_dir / p;
    MeshFileInfo info;
    auto loaded = loadMesh(p, &info);
    if (!loaded) return protocol::Error{"scene.mesh", loaded.error().reason};
    mesh = std::move(loaded).value();
    if (info.has_up_axis) {
      if (spec.up != 'z') {
        return protocol::makeError("scene.up",
                                   "this file declares its own up axis (Collada); leave up: z");
      }
    }
  }
  if (auto err = applySceneTransform(mesh, spec_used)) return *err;
  return mesh;
}

protocol::Result<TriangleMesh> loadScene(const protocol::Scenario& scenario,
                                         const std::filesystem::path& scene_dir) {
  if (!scenario.scene.mesh.empty()) {
    auto path = protocol::resolveMeshPath(scenario, scene_dir);
    if (!path) return path.error();
    protocol::SceneSpec spec = scenario.scene;
    spec.mesh = path->string();
    return loadScene(spec, {});
  }
  return loadScene(scenario.scene, scenario.file_dir);
}

}  // namespace gs::sim
