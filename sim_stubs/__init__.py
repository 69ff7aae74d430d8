"""The simulator: worlds, RGB-D rendering, a kinematic base, the sim drivers and the
protocol-level peers that let the real drivers run against it.

Everything here is SIMULATION: perception built on it (instance masks, rendered images)
is simulated perception and is labelled as such wherever it is reported.
"""
