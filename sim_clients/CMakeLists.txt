# Simulation side: scenes, ray-cast depth camera, UAV kinematics (gs_sim) and the
# ground-truth evaluator (gs_sim_eval, the only library linking PCL). Never links the
# planner or mapping: a simulated UAV knows only what a real one would.
gs_add_library(gs_sim
  SOURCES
    src/triangle_mesh.cpp
    src/mesh_io.cpp
    src/mesh_primitives.cpp
    src/procedural_scenes.cpp
    src/scenes.cpp
    src/raycast_scene.cpp
    src/depth_camera.cpp
    src/depth_smoothing.cpp
    src/kinematics.cpp
  PUBLIC_LIBS gs_protocol Eigen3::Eigen Threads::Threads
  PRIVATE_LIBS embree assimp::assimp ${OpenCV_LIBS})
target_include_directories(gs_sim SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

