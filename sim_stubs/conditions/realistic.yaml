# What a careful lab meets (docs/conditions.md says where each figure comes from).
name: realistic
description: 2 % odometry scale error, 6-10 unmapped obstacles, displaced furniture, 2 people, a pointer as good as published Pointing-VLMs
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
perception:
  max_detection: 0.71          # NaviAfford object-affordance accuracy, 70.8 % (NavA3 Table 4)
  spatial_max_detection: 0.56  # NaviAfford spatial-affordance accuracy, 55.6 %
  half_area: 400               # px: a 20x20 px silhouette is found half as often
  half_distance: 6.0           # m
  confusion_rate: 0.10
  false_positive_rate: 0.10
  pixel_noise: 6.0
depth:
  sigma_at_1m: 0.002
  dropout: 0.02
  flying_pixels: 0.3
