"""ROS 2 over plain DDS (cyclonedds), without rclpy: messages, topics and QoS, bags."""
