"""The log view: a line for each leaf that finishes and for what the running leaf is doing."""

from __future__ import annotations

import sys
from typing import TextIO

import py_trees

from nava3_bt.clock import Clock


class ProgressView(py_trees.visitors.VisitorBase):
    """A tree visitor that prints each leaf that finishes and what the running leaf is doing."""

    def __init__(self, clock: Clock, stream: TextIO | None = None) -> None:
        super().__init__(full=False)
        self.clock = clock
        self.stream = stream or sys.stdout  # at call time: the caller may have redirected it
        self._running: tuple[str, str] | None = None
        self._origin: float | None = None  # a robot's wall clock counts from boot, not 0

    def run(self, behaviour: py_trees.behaviour.Behaviour) -> None:
        Status = py_trees.common.Status
        if behaviour.children:
            return
        message = behaviour.feedback_message or ""
        if behaviour.status == Status.RUNNING:
            key = (behaviour.name, message.split(",")[0].split(":")[0])
            if key != self._running:
                self._running = key
                self._line(behaviour.name, message)
        elif message and behaviour.status in (Status.SUCCESS, Status.FAILURE):
            # Visited and finished: it finished on this tick.
            self._line(
                behaviour.name,
                f"{'done' if behaviour.status == Status.SUCCESS else 'FAILED'}: {message}",
            )
            self._running = None

    def _line(self, leaf: str, message: str) -> None:
        now = self.clock.now()
        if self._origin is None:
            self._origin = now
        print(f"[{now - self._origin:7.1f} s] {leaf:<22} {message}", file=self.stream, flush=True)
