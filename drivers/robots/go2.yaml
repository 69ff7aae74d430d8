# Unitree Go2 through the sport service; a D435i on the back, looking forward and up.
name: go2
description: Unitree Go2 quadruped, high-level sport control over DDS, RealSense D435i
driver: go2
kinematics: holonomic
footprint_radius: 0.35
height: 0.6
limits:
  {max_linear: 0.8, max_lateral: 0.4, max_angular: 1.2,
   max_linear_accel: 1.0, max_lateral_accel: 1.0, max_angular_accel: 2.5}
dds: {domain_id: 0, network_interface: eth0}
camera:
  driver: realsense
  # Tilted 10 degrees up: from 0.45 m a level camera sees the edge of a counter, not its top.
  mount: {x: 0.2, y: 0.0, height: 0.45, pitch_deg: -10.0}
map_from_odom: [0.0, 0.0, 0.0]
