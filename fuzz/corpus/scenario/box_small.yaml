# A small, fast scenario for tests: the built-in 4 x 4 x 3 m box on a ground plane.
name: box_small
scene: {builtin: box}
bounds: {min: [-7, -7, 0], max: [7, 7, 6]}
map: {voxel: 0.3, w_th: 0.3, truncation_voxels: 4}
camera: {range: [1.0, 8.0], noise: false, smoothing: false}
uav: {speed: 1.0, collision_radius: 0.5, sensing_time: 0.5, yaw_rate: 90}
planner: {delta_pose: 3.0, d_v: 2.0, d_v_max: 5.0, lambda_tc: 0.3, lambda_ic: 0.03}
uavs:
  - {start: [-5.5, -5.5, 1.5, 45]}
  - {start: [-4.5, -5.5, 1.5, 45]}
  - {start: [-5.5, -4.5, 1.5, 45]}
timeout: 900
