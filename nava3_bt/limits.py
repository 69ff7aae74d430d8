"""The documented ranges of every number a user gives (flags and file fields), in one place.

Each limit keeps a mistake from crashing, hanging or exhausting memory before anything opens;
docs/reliability.md lists them. `within` is the one check, so a flag and a file field that
mean the same thing fail with the same message on the simulated and the robot path.
"""

from __future__ import annotations

import math

from nava3_bt.errors import UserError

# Mission flags (nava3 run, nava3 bench).
RATE_HZ = (1.0, 200.0)  # tick rate
VIEWS = (1, 72)  # views per panoramic scan: 5 degrees apart at most
WAYPOINTS_PER_REGION = (1, 100)
TIMEOUT_S = (0.001, 7 * 24 * 3600.0)  # mission time limit: > 0, at most a week

# YAML documents (worlds, profiles, regions, task and models files).
MAX_DOCUMENT_BYTES = 1024 * 1024  # 50 times the built-in office world
MAX_DOCUMENT_DEPTH = 64  # nesting; a world needs about 6
MAX_DOCUMENT_NODES = 50_000  # nodes after aliases are expanded (a "billion laughs" bomb)

# Worlds: the simulator's maps are dense rasters, so their size is the memory they take.
MAX_WORLD_SIDE_M = 1000.0
MAP_IMAGE_RESOLUTION_M = 0.02  # the top-down images' metres per pixel (sim_stubs/world_map.py)
MAX_MAP_PIXELS = 40_000_000  # about 120 MB of RGB: a 126 m x 126 m floor at 2 cm

# Robot profiles.
MAX_CAMERA_SIDE_PX = 4096

# Model endpoints (models file).
MODEL_TIMEOUT_S = (0.1, 600.0)  # per request; 0 would make every call fail or hang
MODEL_RETRIES = (0, 10)
MODEL_MAX_TOKENS = (1, 32768)
MODEL_TEMPERATURE = (0.0, 2.0)

# Model failures in a mission.
BREAKER_FAILURES = 5  # consecutive failures of one backend before the mission gives up


def within(name: str, value: float, low: float, high: float) -> None:
    """`value` is finite and in [low, high]: else one line naming `name` and the range."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise UserError(f"{name} must be a number from {low:g} to {high:g}, got {value!r}")
    if not (math.isfinite(value) and low <= value <= high):
        raise UserError(f"{name} must be between {low:g} and {high:g}, got {value:g}")
