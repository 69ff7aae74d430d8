# The authors' RealMan wheeled robot: the chassis navigates itself through its TCP API.
name: realman-tcp
description: RealMan wheeled robot through the chassis TCP API (own localisation and navigation)
driver: realman-tcp
kinematics: unicycle
footprint_radius: 0.35
height: 1.4
limits: {max_linear: 0.5, max_angular: 1.0, max_linear_accel: 0.8, max_angular_accel: 2.0}
tcp: {host: 192.168.10.10, port: 31001}
camera:
  driver: realsense
  mount: {x: 0.1, y: 0.0, height: 1.1, pitch_deg: 10.0}
# The chassis localises itself on its own map and navigates to goals: use its poses.
navigation: {localiser: base}
