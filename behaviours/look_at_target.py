"""LookAtTarget: at the stand-off, a few frames of the target from close by (for ConfirmTarget)."""

from __future__ import annotations

import math

from nava3_bt.behaviours.panoramic_scan import PanoramicScan
from nava3_bt.observations import ScanView

# Headings, from the bearing to the target: a real model asked the same image twice tends
# to answer the same; a slightly turned view is another look.
LOOK_OFFSETS = (0.0, math.radians(12.0), math.radians(-12.0))


class LookAtTarget(PanoramicScan):
    """Turn to face the target and to either side of it, one RGB-D frame each."""

    READS = ("target_position",)
    WRITES = ("close_views",)

    def _plan(self) -> list[float]:
        pose = self.context.base.pose()
        tx, ty = self.bb.target_position
        bearing = math.atan2(ty - pose.y, tx - pose.x)
        self.feedback_message = (
            f"looking at the target from {math.dist((pose.x, pose.y), (tx, ty)):.2f} m"
        )
        return [bearing + offset for offset in LOOK_OFFSETS]

    def _keep(self, views: list[ScanView]) -> None:
        self.bb.close_views = views
