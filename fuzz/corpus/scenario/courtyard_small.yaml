# A small scenario with a walled yard entered through a 3 m gate (occlusion, narrow opening).
name: courtyard_small
scene: {builtin: courtyard}
bounds: {min: [-10, -10, 0], max: [10, 10, 7]}
map: {voxel: 0.3}
camera: {range: [1.0, 8.0]}
uav: {speed: 1.0, collision_radius: 0.5, sensing_time: 0.5}
planner: {delta_pose: 3.0}
uavs:
  - {start: [-8.5, -8.5, 2, 45]}
  - {start: [-7.5, -8.5, 2, 45]}
timeout: 1800
