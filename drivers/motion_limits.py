"""Velocity and acceleration limits, and the ramp every real driver puts its commands through."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class BaseLimits:
    """Velocity (m/s, rad/s) and acceleration (m/s^2, rad/s^2) limits, body frame."""

    max_linear: float = 0.8
    max_lateral: float = 0.0
    max_angular: float = 1.5
    max_linear_accel: float = 1.0
    max_lateral_accel: float = 1.0
    max_angular_accel: float = 3.0

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"limit {name} must be a finite number >= 0, not {value!r}")

    def within(self, envelope: BaseLimits) -> BaseLimits:
        """These limits, no looser than `envelope` (a robot's hardware envelope)."""
        return BaseLimits(**{k: min(v, getattr(envelope, k)) for k, v in vars(self).items()})


@dataclass(frozen=True)
class BodyVelocity:
    linear: float = 0.0
    angular: float = 0.0
    lateral: float = 0.0

    @property
    def is_zero(self) -> bool:
        return self.linear == 0.0 and self.angular == 0.0 and self.lateral == 0.0


def _toward(current: float, target: float, max_step: float) -> float:
    return current + max(-max_step, min(max_step, target - current))


class VelocityRamp:
    """Clamps a target velocity to the limits and ramps the output toward it.

    `target()` sets the wish; `advance(now)` returns what to send at time `now`. The target
    drops to zero when no new one came for `command_timeout` s: if the executive hangs, the
    driver brings the robot to a stop by itself instead of repeating the last command.
    """

    def __init__(self, limits: BaseLimits, command_timeout: float = 0.5) -> None:
        self.limits = limits
        self.command_timeout = command_timeout
        self._target = BodyVelocity()
        self._output = BodyVelocity()
        self._target_time = -math.inf
        self._last_advance: float | None = None

    def target(self, velocity: BodyVelocity, now: float) -> BodyVelocity:
        values = (velocity.linear, velocity.angular, velocity.lateral)
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"non-finite velocity command {values}")
        lim = self.limits
        self._target = BodyVelocity(
            linear=max(-lim.max_linear, min(lim.max_linear, velocity.linear)),
            angular=max(-lim.max_angular, min(lim.max_angular, velocity.angular)),
            lateral=max(-lim.max_lateral, min(lim.max_lateral, velocity.lateral)),
        )
        self._target_time = now
        return self._target

    def advance(self, now: float) -> BodyVelocity:
        dt = 0.0 if self._last_advance is None else max(0.0, now - self._last_advance)
        self._last_advance = now
        if now - self._target_time > self.command_timeout:
            self._target = BodyVelocity()
        lim, out, want = self.limits, self._output, self._target
        self._output = BodyVelocity(
            linear=_toward(out.linear, want.linear, lim.max_linear_accel * dt),
            angular=_toward(out.angular, want.angular, lim.max_angular_accel * dt),
            lateral=_toward(out.lateral, want.lateral, lim.max_lateral_accel * dt),
        )
        return self._output

    def halt(self) -> None:
        """Zero target and output at once (e-stop, close): no ramp."""
        self._target = BodyVelocity()
        self._output = BodyVelocity()

    @property
    def output(self) -> BodyVelocity:
        return self._output
