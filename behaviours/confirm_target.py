"""ConfirmTarget: ask the Pointing-VLM again from close by before the mission ends there.

A detection from across a room is the weakest claim the search acts on: a small far object,
a similar object taken for it ("mug" for "cup"), or a point on nothing. From where
ApproachToLook brought the robot the target fills more of the view, so the pointer is asked
again in LookAtTarget's frames; the mission ends only where it points at the same place
again, and the target is placed where that close look points (`target_position`, for the
Approach after it): from nearer, with the pose of now, the depth and the pose are better
than the scan's from across the room (bal-10 under realistic-navigation: the washing
machine placed from 4 m lay 0.4 m short of its face, and the robot stopped 1.07 m from it,
the close look pointing at the face itself). Where at least two readable replies say "not
visible" or point elsewhere and none confirms, the place is rejected (`rejected_targets`:
PointTarget drops later detections there) and the search goes on. Frames that are no close
look (the target out of the image, or no nearer than the scan that found it: `close_limit`)
and unreadable replies confirm nothing and reject nothing: the approach stands, as it would
without the check.
"""

from __future__ import annotations

import math

import numpy as np

from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.behaviours.project_to_world import (
    detection_point,
    project_detection,
    robust_depth,
    world_point,
)
from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.frames import Pose2D, project_to_pixel, transform_points, world_from_base
from nava3_bt.models.point_parsing import parse_points
from nava3_bt.observations import Detection, RejectedTarget, ScanView
from nava3_bt.workers import WorkerCall

IMAGE_MARGIN = 20  # px: a target this near the image border is too cut off to check
# m: farther, a look is no closer than the scan that found the target (the pointer is no
# surer from there), whatever the scan's distance.
CLOSE_LOOK = 3.5
# A look is closer than the scan's when it is this much nearer the target, or at most
# CLOSE_ENOUGH m away (a target found from 1.5 m is checked from there).
NEARER_BY = 0.3
CLOSE_ENOUGH = 1.5
# Readable replies against the target (not visible, pointed elsewhere) that reject it: one
# may be a miss (a small cup from 1.5 m is missed about half the time by a NaviAfford-like
# pointer), two in a row from close by rarely are.
REJECTING_REPLIES = 2


def close_limit(found_from: float) -> float:
    """The farthest (m) a look at a target found from `found_from` m away still counts."""
    return min(CLOSE_LOOK, max(CLOSE_ENOUGH, found_from - NEARER_BY))


def shows(pose: Pose2D, frame: RGBDFrame, point: np.ndarray) -> bool:
    """Whether the world point lies inside the image of a frame taken from `pose` (not
    behind the camera, not at the edge)."""
    camera_from_world = np.linalg.inv(world_from_base(pose) @ frame.base_from_camera)
    pixel = project_to_pixel(transform_points(camera_from_world, point), frame.intrinsics)
    if pixel is None:
        return False
    k = frame.intrinsics
    u, v = pixel
    return (
        IMAGE_MARGIN <= u < k.width - IMAGE_MARGIN and IMAGE_MARGIN <= v < k.height - IMAGE_MARGIN
    )


def rejected_near(
    rejected: list[RejectedTarget], query: str, position: tuple[float, float], distance: float
) -> bool:
    """Whether a place already rejected for this query lies within `distance` of `position`."""
    return any(r.query == query and math.dist(r.position, position) <= distance for r in rejected)


class ConfirmTarget(MissionLeaf):
    """Point again in each close view, in turn, until one points where the target was."""

    READS = ("goal", "detection", "target_position", "close_views", "rejected_targets")
    WRITES = ("rejected_targets", "target_position")

    def initialise(self) -> None:
        found = detection_point(self.bb.detection)
        # The target's height comes from the detection (its x, y are ProjectToWorld's).
        height = float(found[0][2]) if found is not None else 0.5
        self._point = np.array([*self.bb.target_position, height])
        seen_from = self.bb.detection.view.pose
        self._found_from = math.dist((seen_from.x, seen_from.y), self._point[:2])
        self._index = 0
        self._call: WorkerCall | None = None
        self._counts = {"said not visible": 0, "pointed elsewhere": 0, "unreadable": 0}
        self._unseen = 0  # views that are no close look at the target

    def update(self) -> Status:
        views = self.bb.close_views
        if self._call is None:
            while self._index < len(views) and not self._can_show(views[self._index]):
                self._index += 1
                self._unseen += 1
            if self._index >= len(views):
                return self._verdict(len(views))
            ctx = self.context
            query = self.bb.goal.query
            frame = views[self._index].frame
            self._call = ctx.models.submit(
                ctx.pointer.name, "point", query, ctx.pointer.point, frame, query
            )
            self.feedback_message = f"checking the {query} close by, view {self._index + 1}"
            return Status.RUNNING
        if not self._call.done():
            return Status.RUNNING
        call, self._call = self._call, None
        view = views[self._index]
        self._index += 1
        k = view.frame.intrinsics
        pointer = self.context.pointer
        breaker = self.context.breaker("pointer", pointer.name)
        try:
            parsed = parse_points(call.result(), k.width, k.height, pointer.convention)
        except Exception as exc:  # unreadable text, or the backend itself failed
            call.record.outcome = "unreadable"
            self._counts["unreadable"] += 1
            if breaker.failure(str(exc) or type(exc).__name__):
                self.context.abort_reason = breaker.message
                return self.fail(breaker.message)
            return Status.RUNNING
        breaker.success()
        if not parsed.points:
            call.record.outcome = "refused"
            self._counts["said not visible"] += 1
            return Status.RUNNING
        near = self._near_target(view, parsed.points)
        if near:
            call.record.outcome = "confirmed"
            close = Detection(view, self._index - 1, near, self.bb.goal.query, call.record.reply)
            placed = project_detection(close)
            if placed is not None:
                self.bb.target_position = placed[:2]
            self.feedback_message = f"{self.bb.goal.target_object} confirmed close by"
            return Status.SUCCESS
        call.record.outcome = "elsewhere"
        self._counts["pointed elsewhere"] += 1
        return Status.RUNNING

    def _can_show(self, view: ScanView) -> bool:
        """Whether the view is a close look at the target: clearly nearer than the scan that
        found it (a robot whose way to a look pose was closed looks from where it stands,
        and a small cup the pointer found once from 2 m it may well miss three times from
        there: mrb-06 under `realistic` rejected the very cup it was sent for) and with the
        target in the image."""
        near = close_limit(self._found_from)
        here = math.dist((view.pose.x, view.pose.y), self._point[:2])
        return here <= near and shows(view.pose, view.frame, self._point)

    def _near_target(
        self, view: ScanView, points: tuple[tuple[float, float], ...]
    ) -> tuple[tuple[float, float], ...]:
        """The pointed pixels that lie within the consistency distance of the target, in x
        and y (any one confirms, not their mean: a large table is pointed at all over)."""
        target = self._point[:2]
        distance = self.context.settings.consistency_distance
        near = []
        for u, v in points:
            depth = robust_depth(view.frame.depth, u, v, window=2)
            if depth is None:
                continue
            point = world_point(view, u, v, depth)
            if math.dist(point[:2], target) <= distance:
                near.append((u, v))
        return tuple(near)

    def _verdict(self, views: int) -> Status:
        counts = {what: n for what, n in self._counts.items() if n}
        if self._unseen:
            counts["out of view or too far"] = self._unseen
        notes = ", ".join(f"{n} {what}" for what, n in counts.items())
        target = self.bb.goal.target_object
        against = self._counts["said not visible"] + self._counts["pointed elsewhere"]
        if against < REJECTING_REPLIES:
            # Too little spoke against it: the approach stands.
            self.feedback_message = f"{target} not checkable close by ({notes}); kept"
            return Status.SUCCESS
        x, y = (float(c) for c in self._point[:2])
        why = f"{target} not confirmed close by at ({x:.2f}, {y:.2f}) in {views} views ({notes})"
        rejection = RejectedTarget(self.bb.goal.query, (x, y), why)
        self.bb.rejected_targets = [*self.bb.rejected_targets, rejection]
        return self.fail(why)

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and getattr(self, "_call", None) is not None:
            self._call.cancel()
            self._call = None
