"""ApproachToLook: drive to where the target can be checked in the camera's view."""

from __future__ import annotations

import math

import numpy as np

from nava3_bt.behaviours.approach import Approach
from nava3_bt.behaviours.confirm_target import close_limit, shows
from nava3_bt.behaviours.leaf import Status
from nava3_bt.behaviours.project_to_world import detection_point
from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.frames import Pose2D

LOOK_MARGIN = 0.2  # m beyond the nearest distance that shows the target: pose error, a turn
LOOK_LIMIT = 2.5  # m: the farthest look distance searched


def look_distance(
    point: np.ndarray, frame: RGBDFrame, nearest: float, limit: float = LOOK_LIMIT
) -> float | None:
    """The smallest distance from `nearest` up to `limit` (0.05 m steps) at which a camera
    mounted as for `frame`, facing the target, has the world `point` in its image; None
    when none does (an object far below a level camera is cut off close by)."""
    for distance in np.arange(nearest, limit + 1e-9, 0.05):
        # Facing the target from `distance` along -x: only the geometry matters.
        pose = Pose2D(float(point[0]) - float(distance), float(point[1]), 0.0)
        if shows(pose, frame, point):
            return float(distance)
    return None


class ApproachToLook(Approach):
    """Approach to the look distance: the nearest stand-off, at least the usual one, from
    which the camera has the target in its image. A low object (a bag, a box on the floor)
    is below a camera 1 m up from 0.7 m; checked from there it could not be seen at all."""

    READS = ("target_position", "region", "detection")

    def initialise(self) -> None:
        ctx = self.context
        self._look: float | None = None
        self._limit = 0.0  # the farthest a look still counts (ConfirmTarget's close_limit)
        found = detection_point(self.bb.detection)
        if found is not None:
            seen_from = self.bb.detection.view.pose
            point = found[0]
            self._limit = close_limit(math.dist((seen_from.x, seen_from.y), point[:2]))
            self._look = look_distance(point, self.bb.detection.view.frame, ctx.settings.standoff)
        super().initialise()

    def _tiers(self) -> list[tuple[tuple[float, ...], bool]]:
        if self._look is None:
            return []
        d = self._look + LOOK_MARGIN
        # No farther than a look counts (the nearest that shows the target even so: from
        # there it is at least in view), then nearer points in sight: the target may be cut
        # off from there, or not.
        radii = tuple(r for r in (d, d + 0.1, d + 0.2, d + 0.3) if r <= max(d, self._limit))
        nearer = tuple(np.arange(d - 0.1, self.context.settings.standoff - 1e-9, -0.1))
        return [(radii, True), (nearer, True)]

    def _stay(self) -> bool:
        """Whether the robot already stands where a look counts, in sight of the target
        (the scan that found it was taken close by)."""
        pose = self.context.base.pose()
        target = self.bb.target_position
        distance = math.dist((pose.x, pose.y), target)
        return self._look + LOOK_MARGIN <= distance <= self._limit and (
            self.context.planner.line_of_sight((pose.x, pose.y), target, ignore_radius=0.35)
        )

    def _unreached(self, reason: str) -> Status:
        # Not reaching a place to look from is no closed way: the mission goes on to the
        # look and the approach, which note it if it is one.
        return self.fail(reason)

    def update(self) -> Status:
        if self._look is None:
            return self.fail(f"no distance up to {LOOK_LIMIT:g} m shows the target to the camera")
        if self._drive is None and not self._facing and self._stay():
            self._search.cancel()
            self._facing = True  # no drive: turn to face it from here
        return super().update()
