"""RealMan wheeled robot through its chassis TCP API (the authors' robot; 192.168.10.10:31001).

Requests are plain-text API paths on one TCP socket; every reply is a JSON object
(`{"type": "response", "command": ..., "status": "OK", "results": {...}}`); the chassis may
interleave `{"type": "notification"}` messages, which are skipped. The chassis localises
and navigates by itself, so this driver is a `NavigatingBase`: the tree sends waypoints
with `go_to` and polls `/api/robot_status`.

One thread owns the socket and, every `command_period`, sends any pending move or cancel,
the joystick velocity while one is wanted, and a status poll. Safety: the joystick target
is ramped and zeroed by the watchdog when the executive stops asking; a zero velocity is
sent when motion ends; e-stop or a stale status refuses motion; `close()` cancels any
navigation goal and sends zero velocity. A dropped connection is reopened with back-off.
"""

from __future__ import annotations

import json
import math
import socket
import time
from typing import TYPE_CHECKING, Any

from nava3_bt.drivers.base import BaseHealth, NavigatingBase, NavigationState, NavigationStatus
from nava3_bt.drivers.command_stream import CommandStream
from nava3_bt.drivers.motion_limits import BaseLimits, BodyVelocity
from nava3_bt.drivers.ramped_base import RampedBase
from nava3_bt.frames import Pose2D

if TYPE_CHECKING:
    from nava3_bt.drivers.robot_profile import RobotProfile

MOVE_STATES = {
    "idle": NavigationState.IDLE,
    "running": NavigationState.ACTIVE,
    "succeeded": NavigationState.SUCCEEDED,
    "failed": NavigationState.FAILED,
    "canceled": NavigationState.CANCELED,
}


class ChassisError(Exception):
    """The chassis refused a request or answered something unreadable."""


class ChassisConnection:
    """One request at a time on a TCP socket; replies are JSON objects, decoded as they come."""

    def __init__(self, host: str, port: int, timeout: float) -> None:
        self.host, self.port, self.timeout = host, port, timeout
        self._socket: socket.socket | None = None
        self._buffer = ""
        self._decoder = json.JSONDecoder()

    def request(self, path: str) -> dict[str, Any]:
        if self._socket is None:
            self._socket = socket.create_connection((self.host, self.port), timeout=self.timeout)
            self._buffer = ""
        try:
            self._socket.sendall(path.encode())
            deadline = time.monotonic() + self.timeout
            while True:
                reply = self._next_object()
                if reply is not None:
                    if reply.get("type", "response") != "response":
                        continue  # a notification pushed by the chassis
                    if reply.get("status", "OK") != "OK":
                        raise ChassisError(
                            f"{path}: {reply.get('error_message') or reply.get('status')}"
                        )
                    return reply.get("results", {}) or {}
                remaining = deadline - time.monotonic()
                if remaining <= 0.0:
                    raise TimeoutError(f"no reply to {path} within {self.timeout:g} s")
                self._socket.settimeout(remaining)
                chunk = self._socket.recv(65536)
                if not chunk:
                    raise ConnectionError("the chassis closed the connection")
                self._buffer += chunk.decode(errors="replace")
        except (OSError, ChassisError, ValueError):
            self.close()
            raise

    def _next_object(self) -> dict[str, Any] | None:
        text = self._buffer.lstrip()
        if not text:
            return None
        try:
            value, end = self._decoder.raw_decode(text)
        except json.JSONDecodeError:
            if text[0] != "{":
                raise ValueError(f"the chassis sent non-JSON: {text[:60]!r}") from None
            return None  # incomplete: wait for more bytes
        self._buffer = text[end:]
        if not isinstance(value, dict):
            raise ValueError(f"the chassis sent JSON that is not an object: {value!r}")
        return value

    def close(self) -> None:
        if self._socket is not None:
            self._socket.close()
            self._socket = None


class RealManTcpBase(RampedBase, NavigatingBase):
    @classmethod
    def profile_keywords(cls, profile: RobotProfile) -> dict[str, Any]:
        return {**super().profile_keywords(profile), **profile.tcp}

    def __init__(
        self,
        *,
        name: str = "realman_tcp",
        host: str = "192.168.10.10",
        port: int = 31001,
        limits: BaseLimits | None = None,
        command_period: float = 0.1,
        command_timeout: float = 0.5,
        feedback_timeout: float = 1.0,
        request_timeout: float = 1.0,
    ) -> None:
        self.name = name
        self.limits = limits or BaseLimits()
        self.feedback_timeout = feedback_timeout
        self._connection = ChassisConnection(host, port, request_timeout)
        self._init_ramp(self.limits, command_timeout)
        self._status: dict[str, Any] | None = None
        self._status_time = -math.inf
        self._pending_goal: Pose2D | None = None
        self._cancel_requested = False
        self._navigating = False
        self._goal_sent = False
        self._joy_active = False
        self._error = ""
        self._retry_at = 0.0
        self._stream = CommandStream(
            name=f"{name}-api", period=command_period, send=self._stream_tick, on_error=self._failed
        )
        self._stream.start()

    # -- Base seam -------------------------------------------------------------------------
    def pose(self) -> Pose2D:
        with self._lock:
            status = self._status
        if status is None:
            return Pose2D(math.nan, math.nan, math.nan)
        p = status["current_pose"]
        return Pose2D(float(p["x"]), float(p["y"]), float(p["theta"]))

    def set_velocity(self, linear: float, angular: float, lateral: float = 0.0) -> None:
        # A differential chassis: lateral is not available.
        super().set_velocity(linear, angular, 0.0)

    def stop(self) -> None:
        super().stop()
        with self._lock:
            if self._navigating or self._pending_goal is not None:
                self._cancel_requested = True
                self._pending_goal = None

    def health(self) -> BaseHealth:
        with self._lock:
            status, quiet, error = self._status, time.monotonic() - self._status_time, self._error
        stale = quiet > self.feedback_timeout
        estop = bool(status and (status.get("estop_state") or status.get("hard_estop_state")))
        faults = [f"chassis: {error}"] if error else []
        code = str(status.get("error_code", "0")) if status else "0"
        if code.strip("0"):
            faults.append(f"chassis error code {code}")
        if stale:
            message = (
                f"no chassis status for {quiet:.1f} s"
                if math.isfinite(quiet)
                else "no chassis status yet"
            )
        else:
            message = "e-stop pressed" if estop else ", ".join(faults)
        battery = status.get("power_percent") if status else None
        return BaseHealth(
            estop=estop,
            stale=stale,
            faults=tuple(faults),
            message=message + (f" (battery {battery}%)" if battery is not None and message else ""),
        )

    def _last_word(self) -> None:
        for path in ("/api/move/cancel", _joy_path(BodyVelocity())):
            try:
                self._connection.request(path)
            except (OSError, ChassisError, ValueError) as error:
                self._failed(error)

    def _release(self) -> None:
        self._connection.close()

    # -- navigation ------------------------------------------------------------------------
    def go_to(self, goal: Pose2D) -> None:
        if self._closed:
            return
        with self._lock:
            self._pending_goal = goal
            self._cancel_requested = False
            self._navigating = True
            self._goal_sent = False

    def navigation_status(self) -> NavigationStatus:
        with self._lock:
            if self._pending_goal is not None or (self._navigating and not self._goal_sent):
                return NavigationStatus(NavigationState.ACTIVE, "sending the goal")
            if not self._navigating:
                return NavigationStatus(NavigationState.IDLE)
            status = self._status or {}
        state = MOVE_STATES.get(str(status.get("move_status", "")), NavigationState.ACTIVE)
        detail = status.get("move_status_detail") or status.get("move_status", "")
        return NavigationStatus(state, f"chassis move {detail}")

    def cancel_navigation(self) -> None:
        with self._lock:
            self._pending_goal = None
            self._cancel_requested = True

    # -- the socket thread -----------------------------------------------------------------
    def _stream_tick(self, now: float) -> None:
        if now < self._retry_at:
            return
        with self._lock:
            if self._refuse_motion(now):
                self._ramp.halt()
            velocity = self._ramp.advance(now)
            goal, self._pending_goal = self._pending_goal, None
            cancel, self._cancel_requested = self._cancel_requested, False
        if cancel:
            self._connection.request("/api/move/cancel")  # the status then says "canceled"
        if goal is not None:
            self._connection.request(f"/api/move?location={goal.x:.3f},{goal.y:.3f},{goal.yaw:.3f}")
            with self._lock:
                self._goal_sent = True
        if not velocity.is_zero or self._joy_active:
            self._connection.request(_joy_path(velocity))
            self._joy_active = not velocity.is_zero
        status = self._connection.request("/api/robot_status")
        if not isinstance(status.get("current_pose"), dict):
            raise ValueError("robot_status has no current_pose")
        with self._lock:
            self._status = status
            self._status_time = time.monotonic()
            self._error = ""

    def _refuse_motion(self, now: float) -> bool:
        status = self._status
        if status is None or now - self._status_time > self.feedback_timeout:
            return True
        return bool(status.get("estop_state") or status.get("hard_estop_state"))

    def _failed(self, error: Exception) -> None:
        with self._lock:
            self._error = str(error) or type(error).__name__
        # Back off before reconnecting so a dead chassis is not hammered.
        self._retry_at = time.monotonic() + 0.5


def _joy_path(velocity: BodyVelocity) -> str:
    return (
        f"/api/joy_control?angular_velocity={velocity.angular:.3f}"
        f"&linear_velocity={velocity.linear:.3f}"
    )
