"""The mobile-base seam: what the executive needs from any base, simulated or real."""

from __future__ import annotations

import abc
import enum
import math
from dataclasses import dataclass, field

from nava3_bt.drivers.closeable import Closeable


@dataclass(frozen=True)
class Pose2D:
    """A planar pose in the map/world frame (REP 103: x, y on the floor, yaw CCW, radians)."""

    x: float
    y: float
    yaw: float

    def distance_to(self, other: Pose2D) -> float:
        return math.hypot(other.x - self.x, other.y - self.y)

    def compose(self, local: Pose2D) -> Pose2D:
        """This pose followed by `local`, expressed in this pose's frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(
            x=self.x + c * local.x - s * local.y,
            y=self.y + s * local.x + c * local.y,
            yaw=wrap_angle(self.yaw + local.yaw),
        )


# Where odometry starts when a profile does not place it in the map: the map's origin.
ODOM_ORIGIN = Pose2D(0.0, 0.0, 0.0)


def wrap_angle(angle: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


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
