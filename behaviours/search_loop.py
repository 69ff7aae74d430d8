"""SearchLoop: repeat the exploration step until it succeeds or the search is exhausted."""

from __future__ import annotations

import py_trees

from nava3_bt.blackboard import attach_keys

Status = py_trees.common.Status


class SearchLoop(py_trees.decorators.Decorator):
    """Like py_trees' Retry, but bounded by the search itself (no region left) rather than a count."""

    READS = ("search_exhausted",)
    WRITES = ()

    def __init__(self, name: str, child: py_trees.behaviour.Behaviour) -> None:
        super().__init__(name=name, child=child)
        self.bb = attach_keys(self, reads=self.READS)

    def update(self) -> Status:
        status = self.decorated.status
        if status == Status.FAILURE:
            if self.bb.search_exhausted:
                return Status.FAILURE
            self.feedback_message = "step ended without the target; next step"
            return Status.RUNNING
        return status
