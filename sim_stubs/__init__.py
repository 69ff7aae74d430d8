"""Simulated office worlds, RGB-D rendering, a kinematic base and the sim drivers.

Everything here is SIMULATION: perception built on it (instance masks, rendered images)
is simulated perception and is labelled as such wherever it is reported.
"""
