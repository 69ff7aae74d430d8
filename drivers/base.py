"""The mobile-base seam: what the executive needs from any base, simulated or real."""

from __future__ import annotations

import abc
import enum
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from nava3_bt.drivers.closeable import Closeable
from nava3_bt.frames import Pose2D

if TYPE_CHECKING:
    from nava3_bt.drivers.robot_profile import RobotProfile

# Where odometry starts when a profile does not place it in the map: the map's origin.
ODOM_ORIGIN = Pose2D(0.0, 0.0, 0.0)


@dataclass(frozen=True)
class BaseHealth:
    """What a base reports about itself; `ok` is False whenever motion must not be trusted."""

    estop: bool = False
    collided: bool = False
    stale: bool = False
    battery_voltage: float | None = None
    faults: tuple[str, ...] = field(default_factory=tuple)
    message: str = ""

    @property
    def ok(self) -> bool:
        return not (self.estop or self.collided or self.stale or self.faults)


class Base(Closeable):
    """Abstract mobile base (python-can's BusABC is the model: one interface, many backends).

    Implementations own safety at their level: velocity and acceleration limits, a command
    watchdog that stops the base when commands stop, and a stopped base after `close()`.
    """

    @classmethod
    def profile_keywords(cls, profile: RobotProfile) -> dict[str, Any]:
        """The constructor's keyword arguments a robot profile gives; drivers add theirs."""
        return {"name": profile.name, "limits": profile.limits}

    @classmethod
    def from_profile(cls, profile: RobotProfile, **overrides: Any) -> Base:
        """Open this driver as the profile says; `overrides` replace profile keywords (tests,
        simulated peers)."""
        return cls(**{**cls.profile_keywords(profile), **overrides})

    @abc.abstractmethod
    def pose(self) -> Pose2D:
        """The base's current pose estimate in the map frame."""

    @abc.abstractmethod
    def set_velocity(self, linear: float, angular: float, lateral: float = 0.0) -> None:
        """Command body-frame velocity (m/s, rad/s, m/s); limits are applied by the driver."""

    @abc.abstractmethod
    def stop(self) -> None:
        """Command zero velocity now."""

    @abc.abstractmethod
    def health(self) -> BaseHealth:
        """E-stop, faults, collisions and staleness of the base's feedback."""


class NavigationState(enum.Enum):
    IDLE = "idle"
    ACTIVE = "active"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELED = "canceled"


@dataclass(frozen=True)
class NavigationStatus:
    state: NavigationState
    message: str = ""


class NavigatingBase(Base):
    """A base that plans and drives to a map pose by itself (e.g. a chassis with its own
    navigation stack). The tree hands it waypoints instead of following its own path."""

    @abc.abstractmethod
    def go_to(self, goal: Pose2D) -> None:
        """Start navigating to `goal` (map frame); returns at once."""

    @abc.abstractmethod
    def navigation_status(self) -> NavigationStatus:
        """Where the last `go_to` stands."""

    @abc.abstractmethod
    def cancel_navigation(self) -> None:
        """Abandon the current goal; the base stops."""
