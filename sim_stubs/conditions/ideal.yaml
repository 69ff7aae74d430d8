# Today's simulator: the world is the map, odometry is exact, the pointer reads the truth.
name: ideal
description: the world equals the robot's map; exact odometry; perfect simulated perception
