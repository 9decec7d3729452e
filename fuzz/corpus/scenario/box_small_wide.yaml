# box_small in bounds of 800 x 800 x 60 m instead of 14 x 14 x 6 m (issue 21): the same box,
# UAVs and parameters, for measuring that a round costs what the map observed, not the bounds.
# scripts/bounds_scale.sh compares the two.
name: box_small_wide
scene: {builtin: box}
bounds: {min: [-400, -400, 0], max: [400, 400, 60]}
map: {voxel: 0.3, w_th: 0.3, truncation_voxels: 4}
camera: {range: [1.0, 8.0], noise: false, smoothing: false}
uav: {speed: 1.0, collision_radius: 0.5, sensing_time: 0.5, yaw_rate: 90}
planner: {delta_pose: 3.0, d_v: 2.0, d_v_max: 5.0, lambda_tc: 0.3, lambda_ic: 0.03}
uavs:
  - {start: [-5.5, -5.5, 1.5, 45]}
  - {start: [-4.5, -5.5, 1.5, 45]}
  - {start: [-5.5, -4.5, 1.5, 45]}
timeout: 900
