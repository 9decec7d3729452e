# Planning scale (issue 21): Scenario 1's parameters on a site twice as large, two copies of the
# power plant 75 m apart (powerplant_x2_75m.ply, from --scene-dir / GS_SCENE_DIR), with fleets
# starting from both ends: UAVs 0-2 west of the first plant, 3-5 east of the second.
name: S1_powerplant_x2
scene: {mesh: powerplant_x2_75m.ply, scale: 1.0, up: z}
# The mesh spans x -34.4..105.6, y -19.1..23.3, z 0..31.5; the same margins as S1.
bounds: {min: [-42, -27, 0], max: [113, 31, 36]}
map: {voxel: 0.3, w_th: 0.3, truncation_voxels: 4}
camera: {width: 752, height: 434, fx: 376, fy: 376, range: [1.6, 8.0], fov: [90, 60],
         e_d: 0.1, baseline: 0.11, noise: true, smoothing: true}
uav: {speed: 0.5, collision_radius: 1.0, sensing_time: 1.0, yaw_rate: 45}
planner: {delta_pose: 4.7, d_v: 2.0, d_v_max: 5.0, lambda_tc: 0.3, lambda_ic: 0.03,
          replan_fraction: 0.5}
# As in S1: 4.6 m from the outer walls (x = -34.4 and 105.6), 3 m apart, facing them.
uavs:
  - {start: [-39, -14, 2, 0]}
  - {start: [-39, -11, 2, 0]}
  - {start: [-39, -8, 2, 0]}
  - {start: [110, -14, 2, 3.14159]}
  - {start: [110, -11, 2, 3.14159]}
  - {start: [110, -8, 2, 3.14159]}
timeout: 28800
