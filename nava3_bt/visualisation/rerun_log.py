"""`nava3 run --rerun FILE.rrd`: poses, camera frames, pointed pixels and the map as a rerun
recording (rerun-sdk, extra `.[rerun]`), for people who debug in rerun's viewer."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from nava3_bt.blackboard import mission_value
from nava3_bt.errors import UserError
from nava3_bt.mission.assembly import perception_note
from nava3_bt.visualisation.run_report import LAYER_COLOUR, scan_colour


class RerunLogger:
    def __init__(self, path: Path, *, mission) -> None:
        try:
            import rerun as rr
        except ImportError:
            raise UserError("--rerun needs rerun-sdk: pip install .[rerun]") from None
        self.rr = rr
        self.path = path
        self.context = mission.context
        self._stream = rr.RecordingStream("nava3_run")
        self._stream.save(str(path))
        self._trajectory: list[list[float]] = []
        self._last_scan = None
        self._last_detection = None
        self._sensing = mission.sensing_view()  # None: the base navigates by itself
        frame = mission.map.image_frame
        self._stream.log("map/annotated", rr.Image(mission.map.annotated), static=True)
        # What pointed, beside everything it pointed at: a simulated run must read as one.
        self._stream.log(
            "perception", rr.TextDocument(perception_note(mission.context.pointer)), static=True
        )
        self._map_frame = frame

    def on_tick(self, tick: int) -> None:
        rr, stream = self.rr, self._stream
        stream.set_time("mission_time", duration=self.context.clock.now())
        pose = self.context.base.pose()
        if (
            not self._trajectory
            or np.hypot(*(np.subtract(self._trajectory[-1][:2], (pose.x, pose.y)))) > 0.05
        ):
            self._trajectory.append([pose.x, pose.y, 0.0])
            stream.log("world/robot", rr.Points3D([[pose.x, pose.y, 0.0]], radii=0.15))
            stream.log("world/trajectory", rr.LineStrips3D([self._trajectory]))
        scan = mission_value("scan")
        if scan is not None and scan is not self._last_scan:
            self._last_scan = scan
            for index, view in enumerate(scan):
                stream.log(f"camera/view_{index}", rr.Image(view.frame.rgb))
                stream.log(
                    f"camera/view_{index}/depth",
                    rr.DepthImage(np.nan_to_num(view.frame.depth), meter=1.0),
                )
        detection = mission_value("detection")
        if detection is not None and detection is not self._last_detection:
            self._last_detection = detection
            stream.log(
                f"camera/view_{detection.view_index}/points",
                rr.Points2D(list(detection.points), radii=5.0),
            )
        target = mission_value("target_position")
        if target is not None:
            stream.log("world/target", rr.Points3D([[target[0], target[1], 0.0]], radii=0.2))
        view = self._sensing() if self._sensing is not None else None
        if view:
            self._log_sensing(view)

    def _log_sensing(self, view: dict) -> None:
        """The virtual scan where it was placed (teal: match accepted, grey: rejected, blue:
        not matched), the match quality over time and the live layer's unmapped cells."""
        rr, stream = self.rr, self._stream
        if "scan" in view:
            match = view.get("match")
            points = [[x, y, 0.3] for x, y in view["scan"]]
            stream.log(
                "world/virtual_scan", rr.Points3D(points, radii=0.03, colors=scan_colour(match))
            )
            if match is not None:
                stream.log("navigation/match_quality", rr.Scalars(match["quality"]))
        if "layer" in view:
            cells = [[x, y, 0.05] for x, y in view["layer"]]
            stream.log("world/live_layer", rr.Points3D(cells, radii=0.025, colors=LAYER_COLOUR))
        correction = self.context.base.localiser.correction
        stream.log(
            "navigation/correction_m", rr.Scalars(float(np.hypot(correction.x, correction.y)))
        )

    def finish(self) -> None:
        self._stream.flush()
