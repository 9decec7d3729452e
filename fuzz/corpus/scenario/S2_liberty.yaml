# Scenario 2 (paper Table I, column 2) on the Statue of Liberty mesh, 60 m tall. The mesh path
# is relative to --scene-dir / GS_SCENE_DIR.
name: S2_liberty
scene: {mesh: liberty_60m.ply, scale: 1.0, up: z}
# The mesh spans x -7.9..7.9, y -9.9..9.9, z 0..60.
bounds: {min: [-15, -17, 0], max: [15, 17, 65]}
map: {voxel: 0.15, w_th: 0.3, truncation_voxels: 4}
camera: {width: 752, height: 434, fx: 376, fy: 376, range: [1.0, 5.0], fov: [90, 60],
         e_d: 0.1, baseline: 0.11, noise: true, smoothing: true}
uav: {speed: 0.5, collision_radius: 1.0, sensing_time: 1.0, yaw_rate: 45}
planner: {delta_pose: 3.6, d_v: 2.5, d_v_max: 5.0, lambda_tc: 0.17, lambda_ic: 0.15,
          replan_fraction: 0.5}
# The statue has no pedestal and no ground in this mesh: its front reaches y = -9.9 near the
# ground, so the UAVs start 2.6-4.1 m in front of it (camera range 1-5 m) and the start-up
# sweep already sees surface; from farther away it sees nothing and the mission ends at once.
# Every pair starts >= 2.5 m apart, the separation every plan keeps (2 x collision radius +
# separation margin): 2 m starts left the pairs at the bare floor, with no margin for a plan
# received a step late, and two UAVs came within 1.80 m (issue 20).
uavs:
  - {start: [0, -12.5, 2, 90]}
  - {start: [3, -12.5, 2, 90]}
  - {start: [-3, -12.5, 2, 90]}
  - {start: [5, -14.5, 2, 90]}
  - {start: [-5, -14.5, 2, 90]}
timeout: 14400
