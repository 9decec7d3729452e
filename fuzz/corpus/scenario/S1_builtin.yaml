# Scenario 1 (paper Table I, column 1) on the built-in procedural power plant: no files needed.
name: S1_builtin
scene: {builtin: powerplant}
# The plant spans x -32.5..32.5, y -28.5..21 (tank included), flues to 30 m.
bounds: {min: [-40, -35, 0], max: [40, 28, 35]}
map: {voxel: 0.3, w_th: 0.3, truncation_voxels: 4}
camera: {width: 752, height: 434, fx: 376, fy: 376, range: [1.6, 8.0], fov: [90, 60],
         e_d: 0.1, baseline: 0.11, noise: true, smoothing: true}
uav: {speed: 0.5, collision_radius: 1.0, sensing_time: 1.0, yaw_rate: 45}
planner: {delta_pose: 4.7, d_v: 2.0, d_v_max: 5.0, lambda_tc: 0.3, lambda_ic: 0.03,
          replan_fraction: 0.5}
# Around a ground station south-west of the plant, facing it (first N are used).
uavs:
  - {start: [-37, -32, 2, 45]}
  - {start: [-35, -32, 2, 45]}
  - {start: [-37, -30, 2, 45]}
  - {start: [-35, -30, 2, 45]}
  - {start: [-33, -32, 2, 45]}
timeout: 7200
