"""GoToWaypoint: plan on the inflated occupancy grid and follow the path, replanning when blocked."""

from __future__ import annotations

from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.mission.context import MissionContext
from nava3_bt.models.interfaces import ExplorationRecord
from nava3_bt.navigation.drive import BaseNavigationDrive, PathDrive


class GoToWaypoint(MissionLeaf):
    READS = ("waypoint", "region")
    WRITES = ("history",)

    def __init__(self, name: str, context: MissionContext) -> None:
        super().__init__(name=name, context=context)
        # One drive for every waypoint: it remembers where a way closed by what the
        # camera saw was given up, so the next waypoints behind it are given up at once.
        self._drive: PathDrive | BaseNavigationDrive | None = None

    def initialise(self) -> None:
        if self._drive is None:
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
            return self.fail(outcome.reason)
        return outcome.status

    def terminate(self, new_status: Status) -> None:
        drive = self._drive
        if drive is not None and new_status == Status.INVALID:
            drive.cancel()  # pre-empted: the base stops here, not later
