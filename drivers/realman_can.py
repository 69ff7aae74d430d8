"""RealMan wheeled base over CAN, speaking AgileX UGV protocol V2 (drivers/protocols/agilex_v2.dbc).

Safety, in order of what can go wrong:
- executive hangs: the ramp's command watchdog zeroes the target after `command_timeout`,
  and the stream keeps sending (now zeros), so the base decelerates and stays stopped;
- process dies or is killed: the 0x111 stream ends with it and the base's own
  communication protection stops it 500 ms after the last frame;
- e-stop, stale feedback or a base in an exception state: motion is refused (zeros sent);
- `close()`: zero sent at once, stream ended, base left in CAN mode and stopped.
"""

from __future__ import annotations

import math
import time
from importlib import resources
from typing import TYPE_CHECKING, Any

import can
import cantools

from nava3_bt.drivers.base import ODOM_ORIGIN, BaseHealth
from nava3_bt.drivers.command_stream import CommandStream
from nava3_bt.drivers.motion_limits import BaseLimits, BodyVelocity
from nava3_bt.drivers.ramped_base import RampedBase
from nava3_bt.frames import Pose2D, wrap_angle

if TYPE_CHECKING:
    from nava3_bt.drivers.robot_profile import RobotProfile

MOTION_COMMAND = 0x111
SYSTEM_STATE = 0x211
MOTION_STATE = 0x221
ODOMETRY = 0x311
CONTROL_MODE = 0x421
CLEAR_FAULTS = 0x441

ERROR_BITS = (
    "battery_fault",
    "battery_warning",
    "rc_signal_lost",
    "motor_1_comms",
    "motor_2_comms",
    "motor_3_comms",
    "motor_4_comms",
    "motor_driver",
    "high_level_comms",
)
# A warning is reported but does not stop the robot; everything else is a fault.
WARNINGS = frozenset({"battery_warning"})


def agilex_database() -> cantools.database.can.Database:
    """The shipped DBC of AgileX protocol V2."""
    dbc = resources.files("nava3_bt.drivers").joinpath("protocols/agilex_v2.dbc").read_text()
    return cantools.database.load_string(dbc, database_format="dbc")


class RealManCanBase(RampedBase):
    """A differential or omni base on CAN (AgileX protocol V2)."""

    @classmethod
    def profile_keywords(cls, profile: RobotProfile) -> dict[str, Any]:
        return {
            **super().profile_keywords(profile),
            "track_width": profile.track_width,
            "odom_origin": profile.map_from_odom,
            "bus_config": dict(profile.can),
        }

    def __init__(
        self,
        *,
        name: str = "realman_can",
        bus: can.BusABC | None = None,
        bus_config: dict[str, Any] | None = None,
        limits: BaseLimits | None = None,
        track_width: float = 0.5,
        odom_origin: Pose2D = ODOM_ORIGIN,
        command_period: float = 0.02,
        command_timeout: float = 0.5,
        feedback_timeout: float = 0.5,
    ) -> None:
        if track_width <= 0.0:
            raise ValueError(f"track_width must be positive, not {track_width}")
        self.name = name
        self.limits = limits or BaseLimits()
        self.track_width = track_width
        self.odom_origin = odom_origin
        self.feedback_timeout = feedback_timeout
        self._db = agilex_database()
        self._motion = self._db.get_message_by_frame_id(MOTION_COMMAND)
        self._owns_bus = bus is None
        # python-can's own configuration (~/.canrc, CAN_INTERFACE, ...) when no bus is given.
        self.bus = bus if bus is not None else can.Bus(**(bus_config or {}))
        self._init_ramp(self.limits, command_timeout)
        self._odom = Pose2D(0.0, 0.0, 0.0)
        self._wheels: tuple[float, float] | None = None
        self._state: dict[str, Any] | None = None
        self._last_state_time = -math.inf
        self._last_odom_time = -math.inf
        self._bus_error = ""
        self._bus_errors = 0
        self._notifier = can.Notifier(self.bus, [_FeedbackListener(self)], timeout=0.05)
        self._send(CONTROL_MODE, {"mode": 1})  # out of standby: the base obeys 0x111 from now on
        self._stream = CommandStream(
            name=f"{name}-0x111",
            period=command_period,
            send=self._stream_tick,
            on_error=self._error,
        )
        self._stream.start()

    # -- Base seam -------------------------------------------------------------------------
    def pose(self) -> Pose2D:
        with self._lock:
            return self.odom_origin.compose(self._odom)

    def health(self) -> BaseHealth:
        now = time.monotonic()
        with self._lock:
            state, bus_error = self._state, self._bus_error
            quiet = now - min(self._last_state_time, self._last_odom_time)
        faults = []
        if state is not None:
            faults = [bit for bit in ERROR_BITS if state[bit] and bit not in WARNINGS]
            if state["vehicle_state"] == 2:
                faults.append("base in exception state")
        if bus_error:
            faults.append(f"CAN bus error: {bus_error}")
        estop = bool(state and state["vehicle_state"] == 1)
        message = "e-stop pressed" if estop else ", ".join(faults)
        silent = quiet > self.feedback_timeout
        if silent:
            message = (
                f"no feedback from the base for {quiet:.1f} s"
                if math.isfinite(quiet)
                else "no feedback from the base yet"
            )
        return BaseHealth(
            estop=estop,
            stale=silent,
            battery_voltage=state["battery_voltage"] if state else None,
            faults=tuple(faults),
            message=message,
        )

    def _last_word(self) -> None:
        try:
            self._send(MOTION_COMMAND, _motion_signals(BodyVelocity()))
        except can.CanError as error:
            self._error(error)

    def _release(self) -> None:
        self._notifier.stop()
        if self._owns_bus:
            self.bus.shutdown()

    # -- CAN specifics ---------------------------------------------------------------------
    def clear_faults(self, motor: int = 0) -> None:
        """0x441: clear the faults of all motors (0) or of motor 1..4; re-enter CAN mode."""
        if motor not in range(5):
            raise ValueError(f"motor must be 0 (all) or 1..4, not {motor}")
        self._send(CLEAR_FAULTS, {"target": motor})
        self._send(CONTROL_MODE, {"mode": 1})
        with self._lock:
            self._bus_error = ""

    @property
    def bus_errors(self) -> int:
        return self._bus_errors

    def _stream_tick(self, now: float) -> None:
        with self._lock:
            if self._refuse_motion(now):
                self._ramp.halt()
            velocity = self._ramp.advance(now)
        self._send(MOTION_COMMAND, _motion_signals(velocity))

    def _refuse_motion(self, now: float) -> bool:
        state = self._state
        if state is None or now - self._last_state_time > self.feedback_timeout:
            return True  # we cannot know what the base is doing: do not move it
        return state["vehicle_state"] != 0

    def _send(self, frame_id: int, signals: dict[str, Any]) -> None:
        message = self._db.get_message_by_frame_id(frame_id)
        data = message.encode(signals)
        self.bus.send(can.Message(arbitration_id=frame_id, data=data, is_extended_id=False))

    def _error(self, error: Exception) -> None:
        with self._lock:
            self._bus_error = str(error) or type(error).__name__
            self._bus_errors += 1

    def _on_message(self, message: can.Message) -> None:
        if message.is_extended_id or message.is_error_frame:
            return
        frame_id = message.arbitration_id
        if frame_id not in (SYSTEM_STATE, ODOMETRY):
            return
        try:
            signals = self._db.decode_message(frame_id, message.data, decode_choices=False)
        except (ValueError, KeyError, cantools.database.DecodeError) as error:
            self._error(ValueError(f"undecodable 0x{frame_id:03X}: {error}"))
            return
        now = time.monotonic()
        with self._lock:
            if frame_id == SYSTEM_STATE:
                self._state = signals
                self._last_state_time = now
            else:
                self._integrate_wheels(signals["left_wheel"], signals["right_wheel"])
                self._last_odom_time = now

    def _integrate_wheels(self, left: float, right: float) -> None:
        if self._wheels is None:
            self._wheels = (left, right)  # the counters are cumulative: the first is the zero
            return
        d_left, d_right = left - self._wheels[0], right - self._wheels[1]
        self._wheels = (left, right)
        distance = 0.5 * (d_left + d_right)
        turn = (d_right - d_left) / self.track_width
        heading = self._odom.yaw + 0.5 * turn
        self._odom = Pose2D(
            self._odom.x + distance * math.cos(heading),
            self._odom.y + distance * math.sin(heading),
            wrap_angle(self._odom.yaw + turn),
        )


def _motion_signals(velocity: BodyVelocity) -> dict[str, float]:
    return {
        "linear_velocity": round(velocity.linear, 3),
        "angular_velocity": round(velocity.angular, 3),
        "lateral_velocity": round(velocity.lateral, 3),
        "steering_angle": 0.0,
    }


class _FeedbackListener(can.Listener):
    def __init__(self, driver: RealManCanBase) -> None:
        self._driver = driver

    def on_message_received(self, msg: can.Message) -> None:
        self._driver._on_message(msg)

    def on_error(self, exc: Exception) -> None:
        self._driver._error(exc)  # flag it in health; never take the executive down
