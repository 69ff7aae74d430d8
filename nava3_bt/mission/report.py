"""What a mission reports, in simulation and on a robot alike.

The ground-truth fields (navigation error, line of sight, the goal instance) exist only in
simulation: on a robot nothing knows where the target really is, so the report says what
the tree did, not whether it was right, and `as_dict()` leaves those fields out.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from nava3_bt.frames import Pose2D

GROUND_TRUTH_FIELDS = (
    "navigation_error_m",
    "line_of_sight",
    "target_instance",
    "target_instance_source",
    "conditions",
    "contacts",
    "pose_error_mean_m",
    "pose_error_p95_m",
    "pose_error_final_m",
)


def pose_list(pose: Pose2D) -> list[float]:
    """A pose as reports print it: metres to the millimetre, yaw in degrees."""
    return [round(pose.x, 3), round(pose.y, 3), round(math.degrees(pose.yaw), 1)]


@dataclass
class MissionReport:
    success: bool
    outcome: str  # the runner's: success | failure | interrupted
    failure_reason: str
    instruction: str
    world: str  # the simulated world's name, or the MAPDIR on a robot
    variant: str
    robot: str
    driver: str
    simulated: bool
    target_object: str | None
    query: str | None
    rationale: str
    target_position: list[float] | None  # the pointed target, projected to the map
    regions_visited: list[str]
    start: list[float]
    final_pose: list[float]  # the truth in simulation, the base's estimate on a robot
    path_length_m: float
    ticks: int
    tick_p50_ms: float
    tick_p99_ms: float
    tick_max_ms: float
    wall_time_s: float
    mission_time_s: float
    model_calls: int
    perception: str
    # Ground truth, simulation only.
    navigation_error_m: float | None = None
    line_of_sight: bool | None = None
    target_instance: str | None = None
    target_instance_source: str | None = None
    conditions: str | None = None  # the simulated real-world conditions (docs/conditions.md)
    contacts: int | None = None  # touches of anything: each one a collision
    pose_error_mean_m: float | None = None  # the robot's pose estimate against the truth
    pose_error_p95_m: float | None = None
    pose_error_final_m: float | None = None
    # Pointing replies by what they came to: points, refused (said not visible), unreadable,
    # inconsistent (dropped by the scan's agreement check); presence checks: present, absent,
    # unclear. Every refusal and verification, counted.
    perception_checks: dict[str, int] | None = None
    # The global policy's ranked target candidates (target_object: the one searched last).
    candidates: list[str] | None = None

    def as_dict(self) -> dict[str, Any]:
        data = asdict(self)
        if not self.simulated:
            for name in GROUND_TRUTH_FIELDS:
                data.pop(name)
        return data
