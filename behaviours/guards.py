"""Guards at the root: e-stop, driver health, mission timeout. Each pre-empts the mission
(a memory-less parent re-checks them every tick) and leaves the base stopped."""

from __future__ import annotations

from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.mission.context import MissionContext


class EStopGuard(MissionLeaf):
    """Fails, and stops the base, while the base reports its e-stop pressed."""

    def update(self) -> Status:
        if self.context.base.health().estop:
            self.context.base.stop()
            return self.fail("e-stop")
        return Status.SUCCESS


class BaseHealthGuard(MissionLeaf):
    """Fails on faults or stale feedback; a collision is left to the driving leaves to handle."""

    def update(self) -> Status:
        health = self.context.base.health()
        if health.faults or health.stale:
            self.context.base.stop()
            problem = ", ".join(health.faults) if health.faults else "base feedback is stale"
            return self.fail(f"driver health: {problem}")
        return Status.SUCCESS


class MissionTimeout(MissionLeaf):
    """Times the mission from this guard's first tick, on the mission clock."""

    def __init__(self, name: str, context: MissionContext) -> None:
        super().__init__(name, context)
        self._deadline: float | None = None

    def update(self) -> Status:
        now = self.context.clock.now()
        if self._deadline is None:
            self._deadline = now + self.context.settings.mission_timeout
        if now > self._deadline:
            self.context.base.stop()
            return self.fail(f"mission timeout after {self.context.settings.mission_timeout:g} s")
        return Status.SUCCESS
