# `realistic` with every error doubled.
name: harsh
description: realistic with every error doubled
odometry:
  linear_scale_sigma: 0.04
  angular_scale_sigma: 0.04
  yaw_rate_noise: 0.02
  slips_per_minute: 1.0
  slip_distance: [0.06, 0.20]
stale_map:
  obstacles: [12, 20]
  obstacle_size: [0.3, 0.6]
  kinds: [box, chair, bag]
  furniture_shift: 0.6
  furniture_rotation: 20
people:
  count: 4
  speed: [0.5, 1.3]
  pause: [0, 5]
perception:
  max_detection: 0.42          # miss rate 0.29 doubled
  spatial_max_detection: 0.12  # miss rate 0.44 doubled
  half_area: 800
  half_distance: 3.0
  confusion_rate: 0.20
  false_positive_rate: 0.20
  pixel_noise: 12.0
depth:
  sigma_at_1m: 0.004
  dropout: 0.04
  flying_pixels: 0.6
