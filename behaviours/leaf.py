"""The base of NavA3 leaves: a py_trees Behaviour with the mission context and its keys."""

from __future__ import annotations

import py_trees

from nava3_bt.blackboard import attach_keys, fail
from nava3_bt.drivers.base import NavigatingBase
from nava3_bt.mission.context import MissionContext
from nava3_bt.navigation.drive import BaseNavigationDrive, PathDrive

Status = py_trees.common.Status


class MissionLeaf(py_trees.behaviour.Behaviour):
    READS: tuple[str, ...] = ()
    WRITES: tuple[str, ...] = ()

    def __init__(self, name: str, context: MissionContext) -> None:
        super().__init__(name=name)
        self.context = context
        self.bb = attach_keys(self, reads=self.READS, writes=(*self.WRITES, "failure_reason"))

    def path_drive(self) -> PathDrive | BaseNavigationDrive:
        """A path follower on this mission's base, planner and workers; or, when the base
        navigates by itself and the settings allow it, the base's own navigation."""
        ctx = self.context
        if isinstance(ctx.base, NavigatingBase) and ctx.settings.use_base_navigation:
            return BaseNavigationDrive(base=ctx.base, clock=ctx.clock)
        return PathDrive(
            base=ctx.base,
            planner=ctx.planner,
            compute=ctx.compute,
            clock=ctx.clock,
            max_replans=ctx.settings.max_replans,
            layer=ctx.layer,
            robot_radius=ctx.robot_radius,
            limits=ctx.base_limits,
        )

    def note_way_closed(self) -> None:
        """Obstacles the map lacks closed the way in the current region: SelectRegion comes
        back to it later instead of counting it searched (needs `region` read and
        `regions_closed` written)."""
        region = self.bb.region
        if region is not None:
            closed = {**self.bb.regions_closed, region.label: self.context.clock.now()}
            self.bb.regions_closed = closed

    def fail(self, reason: str) -> Status:
        self.feedback_message = reason
        return fail(self.bb, reason)
