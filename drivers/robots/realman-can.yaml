# RealMan wheeled robot on an AgileX-protocol (V2) CAN chassis, D435i on the mast.
name: realman-can
description: RealMan wheeled base over CAN (AgileX UGV protocol V2), RealSense D435i
driver: realman-can
kinematics: unicycle
footprint_radius: 0.35
height: 1.4
track_width: 0.55
limits: {max_linear: 0.6, max_angular: 1.2, max_linear_accel: 0.8, max_angular_accel: 2.0}
# python-can Bus keywords; leave empty to use python-can's own config (~/.canrc, CAN_* env).
can: {interface: socketcan, channel: can0}
camera:
  driver: realsense
  width: 640
  height: 480
  fps: 30
  mount: {x: 0.1, y: 0.0, height: 1.1, pitch_deg: 10.0}
# Where odometry starts in the map frame (x m, y m, yaw deg): where the robot is switched on.
map_from_odom: [0.0, 0.0, 0.0]
