#pragma once
// Scenes: built-in procedural scenes and mesh files, transformed as the scenario says.

#include <filesystem>
#include <string>
#include <vector>

#include "gs/protocol/result.h"
#include "gs/protocol/scenario.h"
#include "gs/sim/triangle_mesh.h"

namespace gs::sim {

// Names accepted by builtinScene: powerplant, statue, box, cylinder, courtyard.
std::vector<std::string> builtinSceneNames();
// A procedural scene, z up, metres, standing on z = 0.
//  powerplant: ~65 x 42 x 15 m plant (halls with roofs, five flues to 30 m, gantries, pipes,
//              narrow passages) on a ground plane; centred at x = y = 0.
//  statue:     20 x 20 x 60 m (stepped pedestal, draped body, raised arm with torch, crown).
//  box:        4 x 4 x 3 m box centred at x = y = 0 on a 16 x 16 m ground plane.
//  cylinder:   radius 2 m, 5 m tall, on a 16 x 16 m ground plane.
//  courtyard:  12 x 12 m yard walled 4 m high with a 3 m gate, on a 24 x 24 m ground plane.
protocol::Result<TriangleMesh> builtinScene(const std::string& name);

// Applies, in this order: up axis -> z (`up`), then `fit` (uniform scale so the bounding box
// fits inside the box; zero entries are ignored) or else `scale`, then `center_xy` and
// `ground_to_zero`, then `translation`.
protocol::Status applySceneTransform(TriangleMesh& mesh, const protocol::SceneSpec& spec);

// The scenario's scene: built-in or mesh file (resolved with protocol::resolveMeshPath
// against `scene_dir`), with the transform applied. Collada files have their declared unit
// and up axis honoured by the loader; `up` then must be 'z' (the file's own axis is used).
protocol::Result<TriangleMesh> loadScene(const protocol::Scenario& scenario,
                                         const std::filesystem::path& scene_dir = {});
// Same for a bare SceneSpec, with `mesh` resolved relative to `base_dir` if not absolute.
protocol::Result<TriangleMesh> loadScene(const protocol::SceneSpec& spec,
                                         const std::filesystem::path& base_dir);

}  // namespace gs::sim
