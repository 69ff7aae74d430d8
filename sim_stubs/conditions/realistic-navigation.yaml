# `realistic` for the navigation only: perception and depth as in `ideal`, so navigation
# and perception can be measured apart.
name: realistic-navigation
description: realistic odometry, stale map and people; ideal perception and depth
odometry:
  linear_scale_sigma: 0.02
  angular_scale_sigma: 0.02
  yaw_rate_noise: 0.01
  slips_per_minute: 0.5
  slip_distance: [0.03, 0.10]
stale_map:
  obstacles: [6, 10]
  obstacle_size: [0.3, 0.6]
  kinds: [box, chair, bag]
  furniture_shift: 0.3
  furniture_rotation: 10
people:
  count: 2
  speed: [0.5, 1.3]
  pause: [0, 5]
