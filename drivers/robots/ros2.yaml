# Any ROS 2 robot: Twist on /cmd_vel, nav_msgs/Odometry on /odom, map -> odom on /tf from
# AMCL or slam_toolbox, a RealSense through realsense-ros. Plain DDS, no rclpy: docs/ros2.md.
name: ros2
description: a ROS 2 base and realsense-ros camera over DDS (cmd_vel, odom, tf), no rclpy
driver: ros2
kinematics: unicycle
footprint_radius: 0.3
height: 1.2
limits: {max_linear: 0.8, max_angular: 1.5, max_linear_accel: 1.0, max_angular_accel: 3.0}
ros2:
  distro: humble
  domain_id: 0            # ROS_DOMAIN_ID
  command_rate_hz: 20
  topics:
    cmd_vel: /cmd_vel
    odom: /odom
    tf: /tf
    color: /camera/camera/color/image_raw
    depth: /camera/camera/aligned_depth_to_color/image_raw
    camera_info: /camera/camera/color/camera_info
    map: {name: /map, qos: {reliability: reliable, durability: transient_local, depth: 1}}
  frames: {map: map, odom: odom, base: base_link}
  publish: false          # the mission on ROS topics (path, markers, views, status)
camera:
  driver: ros2
  mount: {x: 0.0, y: 0.0, height: 1.0, pitch_deg: 10.0}
# AMCL or slam_toolbox publish map -> odom on tf; the driver composes it into its pose.
navigation: {localiser: base}
