# Scenario 1 (paper Table I, column 1) on the Gazebo power plant, 65 m wide, from the start that
# exposed issue 20: five UAVs on the plant's south side (y = -23.5 m, 4.4 m from its wall), 2 m
# apart, facing north. The mesh path is
# relative to --scene-dir / GS_SCENE_DIR (the meshes are never copied into the repository).
name: S1_powerplant_south
scene: {mesh: powerplant_65m.ply, scale: 1.0, up: z}
# The mesh spans x -34.4..30.6, y -19.1..23.3, z 0..31.5 (the stacks rise above the 15.7 m
# building); 6-8 m of margin so the far sides can be seen from inside the bounds.
bounds: {min: [-42, -27, 0], max: [38, 31, 36]}
map: {voxel: 0.3, w_th: 0.3, truncation_voxels: 4}
camera: {width: 752, height: 434, fx: 376, fy: 376, range: [1.6, 8.0], fov: [90, 60],
         e_d: 0.1, baseline: 0.11, noise: true, smoothing: true}
uav: {speed: 0.5, collision_radius: 1.0, sensing_time: 1.0, yaw_rate: 45}
planner: {delta_pose: 4.7, d_v: 2.0, d_v_max: 5.0, lambda_tc: 0.3, lambda_ic: 0.03,
          replan_fraction: 0.5}
uavs:
  - {start: [-28, -23.5, 2, 90]}
  - {start: [-26, -23.5, 2, 90]}
  - {start: [-24, -23.5, 2, 90]}
  - {start: [-22, -23.5, 2, 90]}
  - {start: [-20, -23.5, 2, 90]}
timeout: 14400
