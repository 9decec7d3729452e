# Scenario 2 (paper Table I, column 2) on the built-in procedural statue: no files needed.
name: S2_builtin
scene: {builtin: statue}
# The statue spans x, y -10..10 (pedestal) and z 0..60.
bounds: {min: [-17, -18, 0], max: [17, 17, 65]}
map: {voxel: 0.15, w_th: 0.3, truncation_voxels: 4}
camera: {width: 752, height: 434, fx: 376, fy: 376, range: [1.0, 5.0], fov: [90, 60],
         e_d: 0.1, baseline: 0.11, noise: true, smoothing: true}
uav: {speed: 0.5, collision_radius: 1.0, sensing_time: 1.0, yaw_rate: 45}
planner: {delta_pose: 3.6, d_v: 2.5, d_v_max: 5.0, lambda_tc: 0.17, lambda_ic: 0.15,
          replan_fraction: 0.5}
# Around a ground station south of the pedestal, facing north.
uavs:
  - {start: [0, -15, 2, 90]}
  - {start: [2, -15, 2, 90]}
  - {start: [-2, -15, 2, 90]}
  - {start: [4, -16, 2, 90]}
  - {start: [-4, -16, 2, 90]}
timeout: 7200
