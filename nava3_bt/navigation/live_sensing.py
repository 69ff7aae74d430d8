"""Active sensing while the mission runs: a decimated depth frame at a fixed rate updates the
live obstacle layer and, for the depth-scan localiser, is matched against the prior map.

Capture, projection, layer update and matching run on the compute workers; the tick only
collects a finished job and submits the next (a TickObserver after every tick). In
lock-step simulation the runner waits for the compute workers before the sim clock moves,
so the results are deterministic; on a robot they arrive when they arrive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from nava3_bt.clock import Clock
from nava3_bt.drivers.camera import Camera
from nava3_bt.frames import Pose2D
from nava3_bt.navigation.depth_points import DepthPoints, depth_points
from nava3_bt.navigation.localisation import (
    DepthScanLocaliser,
    LocalisedBase,
    Match,
    MatchSettings,
    match_scan,
)
from nava3_bt.navigation.obstacle_layer import LayerMarks, ObstacleLayer
from nava3_bt.workers import WorkerCall, WorkerPool

# 5 Hz at a quarter of the colour resolution (160x120 for a D435i at 640x480): enough to
# see a 0.3 m box 3 m ahead in several columns and to match a scan, at ~1/16 of a full
# frame's cost. Panoramic scans keep full-resolution frames.
PERIOD = 0.2  # s
DECIMATION = 4


@dataclass(frozen=True)
class SensingResult:
    points: DepthPoints
    marks: LayerMarks  # the layer's new marks (computed off the tick, swapped in on it)
    match: Match | None
    estimate: Pose2D  # the pose the frame was placed with


class LiveSensing:
    def __init__(
        self,
        *,
        base: LocalisedBase,
        camera: Camera,
        compute: WorkerPool,
        clock: Clock,
        layer: ObstacleLayer,
        period: float = PERIOD,
        decimation: int = DECIMATION,
    ) -> None:
        self.base = base
        self.camera = camera
        self.compute = compute
        self.clock = clock
        self.layer = layer
        self.period = period
        self.decimation = decimation
        self._call: WorkerCall | None = None
        self._next = -np.inf
        self.last: SensingResult | None = None
        self.frames = 0
        self.moves = 0  # times the layer's marks moved with the first fix

    def on_tick(self, tick: int) -> None:
        if self._call is not None:
            if not self._call.done():
                return
            call, self._call = self._call, None
            try:
                result = call.result()
            except Exception:  # a lost frame: the next one comes a period later
                result = None
            if result is not None:
                self.layer.swap(result.marks)
                if result.match is not None:
                    self._accept(result.match)
                self.last = result
                self.frames += 1
        now = self.clock.now()
        if now < self._next:
            return
        self._next = now + self.period
        odometry = self.base.odometry()
        localiser = self.base.localiser
        estimate = localiser.correction.compose(odometry)
        correction = localiser.correction
        # Read on the tick, with the correction: the match must search round the estimate
        # the localiser had when the frame was taken.
        search = localiser.search_settings() if isinstance(localiser, DepthScanLocaliser) else None
        self._call = self.compute.submit(
            "sensing",
            "depth",
            f"decimated depth at ({estimate.x:.2f}, {estimate.y:.2f})",
            self._sense,
            odometry,
            estimate,
            correction,
            now,
            search,
        )

    def _accept(self, match: Match) -> None:
        localiser = self.base.localiser
        was = localiser.correction
        start = isinstance(localiser, DepthScanLocaliser) and not localiser.fixed
        localiser.accept(match)
        if not (start and localiser.fixed):
            return
        # Until its first fix the robot placed what it saw with the start pose it was given,
        # off by just what that fix corrects (its odometry since is as good as ever): the
        # marks move with the fix. Later corrections undo an error of unknown origin (a mark
        # seen before a slip was placed right), and the camera renews what it sees anyway.
        by = localiser.correction.compose(was.inverse())
        before, after = was.compose(match.odometry), localiser.correction.compose(match.odometry)
        # Within twice one match's own error (a start given exactly), the fix says as much of
        # the match as of the start, and a move would only round the marks onto other cells.
        error = localiser.settings
        shifted = before.distance_to(after) > 2.0 * error.measurement_xy
        if shifted or abs(by.yaw) > math.radians(2.0 * error.measurement_yaw):
            self.layer.move(by)
            self.moves += 1

    def _sense(
        self,
        odometry: Pose2D,
        estimate: Pose2D,
        correction: Pose2D,
        now: float,
        search: MatchSettings | None = None,
    ) -> SensingResult:
        frame = self.camera.capture_depth(self.decimation)
        points = depth_points(frame, estimate, band=self.layer.settings.band)
        marks = self.layer.updated(points, now)
        match = None
        localiser = self.base.localiser
        if isinstance(localiser, DepthScanLocaliser):
            match = match_scan(
                localiser.field, _to_base(points.scan, estimate), odometry, correction,
                search or localiser.settings, prior=localiser.accepted > 0,
            )  # fmt: skip
        return SensingResult(points=points, marks=marks, match=match, estimate=estimate)


def _to_base(points: np.ndarray, pose: Pose2D) -> np.ndarray:
    """Map-frame points back into the base frame of `pose`."""
    c, s = np.cos(pose.yaw), np.sin(pose.yaw)
    dx, dy = points[:, 0] - pose.x, points[:, 1] - pose.y
    return np.stack([c * dx + s * dy, -s * dx + c * dy], axis=1)


# What a recording keeps of live sensing (`SensingView`): a scan thinned to this many points
# (its shape, not every column); the layer's cells at most this often, capped.
SCAN_VIEW_POINTS = 60
LAYER_VIEW_PERIOD = 2.0  # s of mission time
LAYER_VIEW_CELLS = 4000


class SensingView:
    """What live sensing saw, as plain lists, when it changed since this reader last asked:
    the virtual scan of each new decimated frame (map frame, at the estimate it was placed
    with) and its match; every LAYER_VIEW_PERIOD the live layer's unmapped cell centres.
    One per consumer (a recording, a rerun log): each sees every change."""

    def __init__(self, sensing: LiveSensing, clock: Clock) -> None:
        self.sensing = sensing
        self.clock = clock
        self._scan: SensingResult | None = None
        self._layer: list = []
        self._layer_at = -math.inf

    def __call__(self) -> dict | None:
        view: dict = {}
        last = self.sensing.last
        if last is not None and last is not self._scan:
            self._scan = last
            scan = last.points.scan
            kept = np.linspace(0, len(scan) - 1, min(len(scan), SCAN_VIEW_POINTS)).round()
            view["scan"] = np.round(scan[kept.astype(np.int64)], 2).tolist()
            if last.match is not None:
                view["match"] = {
                    "quality": round(float(last.match.quality), 2),
                    "accepted": bool(last.match.accepted),
                }
        now = self.clock.now()
        if now - self._layer_at >= LAYER_VIEW_PERIOD:
            self._layer_at = now
            layer = self.sensing.layer
            rows, cols = np.nonzero(layer.marked(now))
            f = layer.frame
            centres = np.stack(
                [
                    f.origin_x + (cols + 0.5) * f.resolution,
                    f.origin_y + (rows + 0.5) * f.resolution,
                ],
                axis=1,
            )[:LAYER_VIEW_CELLS]
            cells = np.round(centres, 2).tolist()
            if cells != self._layer:
                self._layer = cells
                view["layer"] = cells
        return view or None
