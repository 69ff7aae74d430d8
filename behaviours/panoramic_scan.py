"""PanoramicScan: turn on the spot in equal steps over 360 degrees, one RGB-D frame per step
(as many steps as the camera's field of view needs to leave no bearing unseen)."""

from __future__ import annotations

import dataclasses
import math

from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.frames import wrap_angle
from nava3_bt.observations import ScanView
from nava3_bt.panorama import headings, scan_views
from nava3_bt.workers import WorkerCall

TURN_RATE = 0.8  # rad/s
HEADING_TOLERANCE = 0.04  # rad
SETTLE_SECONDS = 0.2  # let the base come to rest before a capture
# s to reach one view's heading: a step takes about a second, so a base that has not turned
# in this long is stuck or ignoring commands (else only the 900 s mission timeout ends it).
TURN_TIMEOUT = 15.0


class PanoramicScan(MissionLeaf):
    WRITES = ("scan",)

    def initialise(self) -> None:
        self._headings = self._plan()
        self._views: list[ScanView] = []
        self._capture: WorkerCall | None = None
        self._capture_pose = None
        self._settle_until: float | None = None
        self._turn_started: float | None = None

    def _plan(self) -> list[float]:
        """The headings to capture at, in order."""
        start = self.context.base.pose().yaw
        count = scan_views(self.context.settings, self.context.camera.intrinsics)
        self.feedback_message = f"scanning {count} views over 360 degrees"
        return headings(start, count)

    def _keep(self, views: list[ScanView]) -> None:
        self.bb.scan = views

    def update(self) -> Status:
        ctx = self.context
        if self._capture is not None:
            if not self._capture.done():
                return Status.RUNNING
            call, self._capture = self._capture, None
            try:
                frame = call.result()
            except Exception as exc:
                return self.fail(f"camera capture failed: {exc}")
            # The frame carries the pose it was taken from, so whoever reads it can place it.
            frame = dataclasses.replace(frame, pose=self._capture_pose)
            self._views.append(ScanView(frame=frame, pose=self._capture_pose))
            if len(self._views) == len(self._headings):
                self._keep(self._views)
                self.feedback_message = f"captured {len(self._views)} views"
                return Status.SUCCESS
        target = self._headings[len(self._views)]
        pose = ctx.base.pose()
        error = wrap_angle(target - pose.yaw)
        if abs(error) > HEADING_TOLERANCE:
            now = ctx.clock.now()
            if self._turn_started is None:
                self._turn_started = now
            elif now - self._turn_started > TURN_TIMEOUT:
                ctx.base.stop()
                return self.fail(
                    f"could not turn to view {len(self._views) + 1}/{len(self._headings)} within"
                    f" {TURN_TIMEOUT:g} s ({math.degrees(error):.0f} degrees still to go)"
                )
            ctx.base.set_velocity(0.0, math.copysign(min(TURN_RATE, 2.0 * abs(error) + 0.1), error))
            self._settle_until = None
            self.feedback_message = f"turning to view {len(self._views) + 1}/{len(self._headings)}"
            return Status.RUNNING
        ctx.base.stop()
        self._turn_started = None
        now = ctx.clock.now()
        if self._settle_until is None:
            self._settle_until = now + SETTLE_SECONDS
        if now < self._settle_until:
            return Status.RUNNING
        self._capture_pose = ctx.base.pose()  # the pose at capture time, for projection
        self._capture = ctx.compute.submit(
            "camera", "capture", f"view {len(self._views) + 1}", ctx.camera.capture
        )
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            if getattr(self, "_capture", None) is not None:
                self._capture.cancel()
            self.context.base.stop()
