"""The base of NavA3 leaves: a py_trees Behaviour with the mission context and its keys."""

from __future__ import annotations

import py_trees

from nava3_bt.blackboard import attach_keys, fail
from nava3_bt.mission_context import MissionContext

Status = py_trees.common.Status


class MissionLeaf(py_trees.behaviour.Behaviour):
    READS: tuple[str, ...] = ()
    WRITES: tuple[str, ...] = ()

    def __init__(self, name: str, context: MissionContext) -> None:
        super().__init__(name=name)
        self.context = context
        self.bb = attach_keys(self, reads=self.READS, writes=(*self.WRITES, "failure_reason"))

    def fail(self, reason: str) -> Status:
        self.feedback_message = reason
        return fail(self.bb, reason)
