# Simulation side: scenes, ray-cast depth camera, UAV kinematics (gs_sim) and the
# ground-truth evaluator (gs_sim_eval, the only library linking PCL). Never links the
# planner or mapping: a simulated UAV knows only what a real one would.
gs_add_library(gs_sim
  SOURCES
    src/triangle_mesh.cpp
    src/mesh_io.cpp
    src/ply_reader.cpp
    src/mesh_primitives.cpp
    src/procedural_scenes.cpp
    src/scenes.cpp
    src/raycast_scene.cpp
    src/depth_camera.cpp
    src/depth_smoothing.cpp
    src/kinematics.cpp
    src/uav_client.cpp
    src/uav_client_ros2.cpp
    src/uav_state_file.cpp
  PUBLIC_LIBS gs_protocol Eigen3::Eigen Threads::Threads
  PRIVATE_LIBS embree assimp::assimp ${OpenCV_LIBS} spdlog::spdlog nlohmann_json::nlohmann_json)
target_include_directories(gs_sim SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

gs_add_library(gs_sim_eval
  SOURCES
    src/eval.cpp
    src/eval_visibility.cpp
    src/eval_export.cpp
  PUBLIC_LIBS gs_sim
  PRIVATE_LIBS ${PCL_LIBRARIES} nlohmann_json::nlohmann_json)
target_include_directories(gs_sim_eval SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(gs_sim_eval PRIVATE ${PCL_DEFINITIONS})

gs_add_executable(gs-eval SOURCES tools/gs_eval_main.cpp
  LIBS gs_sim_eval CLI11::CLI11 nlohmann_json::nlohmann_json)
gs_add_executable(uav-sim SOURCES tools/uav_sim_main.cpp
  LIBS gs_sim ${OpenCV_LIBS} CLI11::CLI11 spdlog::spdlog)
target_include_directories(uav-sim SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
