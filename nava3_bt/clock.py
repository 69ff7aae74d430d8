"""One clock abstraction for all timing, so a simulated mission runs in lock-step.

In simulation the clock is the simulator's and advances only when the simulator steps:
missions run faster than real time and deterministically. On a robot it is monotonic wall
time. Sim code paths never sleep; only the robot runner waits on a `WallClock`.
"""

from __future__ import annotations

import abc
import time


class Clock(abc.ABC):
    @abc.abstractmethod
    def now(self) -> float:
        """Seconds on this clock (monotonic)."""


class SimClock(Clock):
    """A clock advanced explicitly by the simulator."""

    def __init__(self, start: float = 0.0) -> None:
        self._now = float(start)

    def now(self) -> float:
        return self._now

    def advance(self, dt: float) -> None:
        if dt < 0.0:
            raise ValueError(f"a clock cannot go back (dt={dt})")
        self._now += dt


class WallClock(Clock):
    """Monotonic wall time for real robots."""

    def now(self) -> float:
        return time.monotonic()

    def sleep_until(self, deadline: float) -> None:
        remaining = deadline - time.monotonic()
        if remaining > 0.0:
            time.sleep(remaining)
