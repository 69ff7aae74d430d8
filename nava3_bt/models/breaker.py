"""A circuit breaker for one model backend: N failed calls in a row end the mission.

Without it a pointer that fails every call (HTTP 500, a closed connection, garbage, NaN
points) makes every view of every scan look empty, and the mission ends hundreds of requests
later with "target not found", never naming the pointer. The breaker counts consecutive
failures (a readable answer, even "no points", resets it) and says what failed last.
"""

from __future__ import annotations

from dataclasses import dataclass

from nava3_bt.limits import BREAKER_FAILURES


@dataclass
class Breaker:
    """Consecutive failures of `role` (the pointer, the reasoner) backed by `model`."""

    role: str
    model: str
    limit: int = BREAKER_FAILURES
    failures: int = 0
    last_error: str = ""

    def success(self) -> None:
        self.failures = 0

    def failure(self, error: str) -> bool:
        """Count one failure; True once the breaker has tripped."""
        self.failures += 1
        self.last_error = error
        return self.tripped

    @property
    def tripped(self) -> bool:
        return self.failures >= self.limit

    @property
    def message(self) -> str:
        return f"{self.role} {self.model} failed {self.failures} calls in a row: {self.last_error}"
