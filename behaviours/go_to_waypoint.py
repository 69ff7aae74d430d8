"""GoToWaypoint: plan on the inflated occupancy grid and follow the path, replanning when blocked."""

from __future__ import annotations

from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.models.interfaces import ExplorationRecord


class GoToWaypoint(MissionLeaf):
    READS = ("waypoint", "region")
    WRITES = ("history", "regions_closed")

    def initialise(self) -> None:
        self._drive = self.path_drive()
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
            if outcome.way_closed:
                self.note_way_closed()
            return self.fail(outcome.reason)
        return outcome.status

    def terminate(self, new_status: Status) -> None:
        drive = getattr(self, "_drive", None)
        if drive is not None and new_status == Status.INVALID:
            drive.cancel()  # pre-empted: the base stops here, not later
