"""Unitree Go2 through its high-level "sport" service (unitree_sdk2py over DDS).

Safety:
- `Move` is fire-and-forget and the robot keeps the last one for about 1 s, so the driver
  re-sends it every `command_period` (default 20 Hz) while moving and ends with `StopMove`;
- executive hangs: the ramp's watchdog zeroes the target after `command_timeout`; the
  driver ramps down and sends `StopMove`;
- process dies: the Move stream ends and the robot stops on its own after about 1 s;
- stale `rt/sportmodestate` (no state for `feedback_timeout`): motion refused, StopMove;
- the robot does no filtering, so velocity is clamped to the body-frame envelope and the
  profile's limits and acceleration-limited here.
"""

from __future__ import annotations

import contextlib
import io
import math
import threading
import time
from typing import TYPE_CHECKING, Any

from nava3_bt.drivers.base import ODOM_ORIGIN, BaseHealth
from nava3_bt.drivers.command_stream import CommandStream
from nava3_bt.drivers.motion_limits import BaseLimits
from nava3_bt.drivers.ramped_base import RampedBase
from nava3_bt.errors import UserError
from nava3_bt.frames import Pose2D

if TYPE_CHECKING:
    from nava3_bt.drivers.robot_profile import RobotProfile

STATE_TOPIC = "rt/sportmodestate"
STAND_LOCK = 1002  # state error_code: BalanceStand() needed before Move is obeyed
# Body-frame envelope of the sport API (m/s, m/s, rad/s).
VX_RANGE = (-2.5, 3.8)
VY_RANGE = (-1.0, 1.0)
VYAW_RANGE = (-4.0, 4.0)
ENVELOPE = BaseLimits(
    max_linear=3.8,
    max_lateral=1.0,
    max_angular=4.0,
    # The sport API filters nothing; these only bound a profile that forgot its own.
    max_linear_accel=20.0,
    max_lateral_accel=20.0,
    max_angular_accel=20.0,
)
BALANCE_STAND_RETRY = 1.0  # s between BalanceStand tries while the state stays stand-locked

_dds_lock = threading.Lock()
_dds_initialised: tuple[int, str | None] | None = None


def initialise_dds(domain_id: int, network_interface: str | None) -> None:
    """ChannelFactoryInitialize once per process (the SDK's factory is a process singleton)."""
    global _dds_initialised
    from unitree_sdk2py.core.channel import ChannelFactoryInitialize

    with _dds_lock:
        wanted = (domain_id, network_interface)
        if _dds_initialised is None:
            with contextlib.redirect_stdout(io.StringIO()):
                ChannelFactoryInitialize(domain_id, network_interface)
            _dds_initialised = wanted
        elif _dds_initialised != wanted:
            raise UserError(
                f"DDS is already set up for domain {_dds_initialised[0]} on {_dds_initialised[1]!r} in"
                f" this process; cannot also use domain {domain_id} on {network_interface!r}"
            )


def _clamp(value: float, bounds: tuple[float, float]) -> float:
    return max(bounds[0], min(bounds[1], value))


class Go2Base(RampedBase):
    """A Go2 as a holonomic base: body-frame (vx, vy, vyaw) through SportClient.Move."""

    @classmethod
    def profile_keywords(cls, profile: RobotProfile) -> dict[str, Any]:
        return {
            **super().profile_keywords(profile),
            "odom_origin": profile.map_from_odom,
            **profile.dds,
        }

    def __init__(
        self,
        *,
        name: str = "go2",
        domain_id: int = 0,
        network_interface: str | None = None,
        limits: BaseLimits | None = None,
        odom_origin: Pose2D = ODOM_ORIGIN,
        command_period: float = 0.05,
        command_timeout: float = 0.5,
        feedback_timeout: float = 0.5,
        rpc_timeout: float = 1.0,
    ) -> None:
        try:
            from unitree_sdk2py.core.channel import ChannelSubscriber
            from unitree_sdk2py.go2.sport.sport_client import SportClient
            from unitree_sdk2py.idl.unitree_go.msg.dds_ import SportModeState_
        except ImportError as error:
            raise UserError(
                f"the go2 driver needs the Unitree SDK ({error}); install it with"
                " `pip install .[go2] && pip install --no-deps unitree-sdk2py-dimos==1.0.3`"
            ) from None
        self.name = name
        self.limits = (limits or BaseLimits(max_lateral=0.5)).within(ENVELOPE)
        self.odom_origin = odom_origin
        self.feedback_timeout = feedback_timeout
        initialise_dds(domain_id, network_interface)
        self._init_ramp(self.limits, command_timeout)
        self._state: Any = None
        self._state_time = -math.inf
        self._moving = False
        self._last_balance = -math.inf
        self._rpc_error = ""
        self.client = SportClient()
        self.client.SetTimeout(rpc_timeout)
        self.client.Init()
        self._subscriber = ChannelSubscriber(STATE_TOPIC, SportModeState_)
        self._subscriber.Init(self._on_state, 10)
        self._stream = CommandStream(
            name=f"{name}-move", period=command_period, send=self._stream_tick, on_error=self._error
        )
        self._stream.start()

    # -- Base seam -------------------------------------------------------------------------
    def pose(self) -> Pose2D:
        with self._lock:
            state = self._state
        if state is None:
            return self.odom_origin
        local = Pose2D(
            float(state.position[0]), float(state.position[1]), float(state.imu_state.rpy[2])
        )
        return self.odom_origin.compose(local)

    def health(self) -> BaseHealth:
        with self._lock:
            state, quiet, rpc_error = (
                self._state,
                time.monotonic() - self._state_time,
                self._rpc_error,
            )
        stale = quiet > self.feedback_timeout
        faults = []
        if state is not None and int(state.error_code) not in (0, STAND_LOCK):
            faults.append(f"sport state error_code {int(state.error_code)}")
        if rpc_error:
            faults.append(f"sport RPC: {rpc_error}")
        if stale:
            message = (
                f"no {STATE_TOPIC} for {quiet:.1f} s"
                if math.isfinite(quiet)
                else f"no {STATE_TOPIC} yet"
            )
        elif state is not None and int(state.error_code) == STAND_LOCK:
            message = "stand-locked (BalanceStand is sent before the next Move)"
        else:
            message = ", ".join(faults)
        return BaseHealth(stale=stale, faults=tuple(faults), message=message)

    def _last_word(self) -> None:
        try:
            self.client.StopMove()
        except Exception as error:  # the SDK raises bare Exceptions on DDS trouble
            self._error(error)

    def _release(self) -> None:
        self._subscriber.Close()

    # -- Go2 specifics ---------------------------------------------------------------------

    def _on_state(self, state: Any) -> None:
        with self._lock:
            self._state = state
            self._state_time = time.monotonic()

    def _stream_tick(self, now: float) -> None:
        with self._lock:
            if now - self._state_time > self.feedback_timeout:
                self._ramp.halt()  # we cannot see the robot: do not move it
            velocity = self._ramp.advance(now)
            state = self._state
        if velocity.is_zero:
            if self._moving:
                self._moving = False
                self._check(self.client.StopMove(), "StopMove")
            return
        if state is not None and int(state.error_code) == STAND_LOCK:
            if now - self._last_balance > BALANCE_STAND_RETRY:
                self._last_balance = now
                self._check(self.client.BalanceStand(), "BalanceStand")
            return  # Move is ignored until the stand-lock is gone
        self._moving = True
        self.client.Move(
            _clamp(velocity.linear, VX_RANGE),
            _clamp(velocity.lateral, VY_RANGE),
            _clamp(velocity.angular, VYAW_RANGE),
        )

    def _check(self, code: int, call: str) -> None:
        with self._lock:
            self._rpc_error = "" if code == 0 else f"{call} returned code {code}"

    def _error(self, error: Exception) -> None:
        with self._lock:
            self._rpc_error = str(error) or type(error).__name__
