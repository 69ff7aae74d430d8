"""GoToWaypoint: plan on the inflated occupancy grid and follow the path, replanning when blocked."""

from __future__ import annotations

from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.models.interfaces import ExplorationRecord
from nava3_bt.motion import PathDrive


class GoToWaypoint(MissionLeaf):
    READS = ("waypoint", "region")
    WRITES = ("history",)

    def initialise(self) -> None:
        ctx = self.context
        self._drive = PathDrive(
            base=ctx.base,
            planner=ctx.planner,
            compute=ctx.compute,
            clock=ctx.clock,
            max_replans=ctx.settings.max_replans,
        )
        self._drive.start(self.bb.waypoint)

    def update(self) -> Status:
        outcome = self._drive.poll()
        self.feedback_message = outcome.reason
        if outcome.status == Status.FAILURE:
            region = self.bb.region.label if self.bb.region else ""
            self.bb.history = [
                *self.bb.history,
                ExplorationRecord(region, tuple(self.bb.waypoint), outcome.reason),
            ]
            return self.fail(outcome.reason)
        return outcome.status

    def terminate(self, new_status: Status) -> None:
        drive = getattr(self, "_drive", None)
        if drive is not None and new_status == Status.INVALID:
            drive.cancel()  # pre-empted: the base stops here, not later
