"""Pure-pursuit path following for unicycle and holonomic bases."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

from nava3_bt.frames import Pose2D, wrap_angle

Point2 = tuple[float, float]


@dataclass(frozen=True)
class FollowerSettings:
    lookahead: float = 0.3  # m: short, so corners are not cut into furniture
    max_linear: float = 0.6  # m/s
    max_angular: float = 1.2  # rad/s
    goal_tolerance: float = 0.15  # m
    turn_in_place_angle: float = 0.9  # rad: turn on the spot when the path is this far off


@dataclass(frozen=True)
class VelocityCommand:
    linear: float
    angular: float
    lateral: float = 0.0


class PurePursuit:
    """Steers toward a point `lookahead` ahead on the path; slows down for turns and the goal."""

    def __init__(self, path: list[Point2], settings: FollowerSettings | None = None) -> None:
        if not path:
            raise ValueError("an empty path cannot be followed")
        self.path = path
        self.settings = settings or FollowerSettings()
        self._index = 0

    @property
    def index(self) -> int:
        """The path point being steered for: those before it are behind the robot."""
        return self._index

    def remaining(self, pose: Pose2D) -> float:
        points = [(pose.x, pose.y), *self.path[self._index :]]
        return sum(math.dist(a, b) for a, b in itertools.pairwise(points))

    def done(self, pose: Pose2D) -> bool:
        return math.dist((pose.x, pose.y), self.path[-1]) <= self.settings.goal_tolerance

    def command(self, pose: Pose2D) -> VelocityCommand:
        s = self.settings
        here = (pose.x, pose.y)
        # Advance past points already reached, then find the lookahead point.
        while (
            self._index < len(self.path) - 1
            and math.dist(here, self.path[self._index]) < s.lookahead
        ):
            self._index += 1
        target = self.path[self._index]
        heading_error = wrap_angle(math.atan2(target[1] - pose.y, target[0] - pose.x) - pose.yaw)
        distance_to_goal = math.dist(here, self.path[-1])
        if abs(heading_error) > s.turn_in_place_angle:
            return VelocityCommand(0.0, math.copysign(s.max_angular, heading_error))
        linear = min(s.max_linear, 0.8 * distance_to_goal + 0.05) * max(
            0.2, math.cos(heading_error)
        )
        curvature = 2.0 * math.sin(heading_error) / max(math.dist(here, target), 1e-3)
        angular = max(-s.max_angular, min(s.max_angular, linear * curvature + 0.8 * heading_error))
        return VelocityCommand(linear, angular)


def turn_towards(
    pose: Pose2D, target: Point2, max_angular: float = 1.0, tolerance: float = 0.05
) -> float | None:
    """Angular velocity that turns the base to face target, or None once it faces it."""
    error = wrap_angle(math.atan2(target[1] - pose.y, target[0] - pose.x) - pose.yaw)
    if abs(error) <= tolerance:
        return None
    return max(-max_angular, min(max_angular, 1.5 * error))
