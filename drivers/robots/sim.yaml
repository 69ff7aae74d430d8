# The bundled simulator's robot: a wheeled base with a D435i-like camera, no hardware.
name: sim
description: simulated wheeled base (lock-step kinematic simulator, SIMULATED perception)
driver: sim
kinematics: unicycle
footprint_radius: 0.3
height: 1.2
limits: {max_linear: 0.8, max_angular: 1.5, max_linear_accel: 1.0, max_angular_accel: 3.0}
camera:
  driver: sim
  mount: {x: 0.0, y: 0.0, height: 1.0, pitch_deg: 10.0}
