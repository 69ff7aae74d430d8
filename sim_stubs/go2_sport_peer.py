"""A simulated Go2: the "sport" RPC service (the SDK's own rpc Server) and rt/sportmodestate.

Like the robot it holds the last Move for about 1 s, ignores Move while stand-locked
(state error_code 1002) until BalanceStand, and publishes its odometry pose (position and
IMU yaw in the frame it started in) at `state_rate_hz`. Tests can silence the state topic.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import threading
import time
from dataclasses import dataclass

from nava3_bt.drivers.go2 import STAND_LOCK, STATE_TOPIC, initialise_dds
from nava3_bt.frames import Pose2D, wrap_angle
from nava3_bt.sim_stubs.kinematic_base import KinematicBase

MOVE_HOLD = 1.0  # s the robot keeps executing the last Move
API_VERSION = "1.0.0.1"
DAMP, BALANCE_STAND, STOP_MOVE, STAND_UP, STAND_DOWN, RECOVERY_STAND, MOVE = (
    1001,
    1002,
    1003,
    1004,
    1005,
    1006,
    1008,
)


@dataclass(frozen=True)
class ReceivedMove:
    time: float
    vx: float
    vy: float
    vyaw: float


class Go2SportPeer:
    def __init__(
        self,
        *,
        base: KinematicBase,
        lock: threading.Lock,
        domain_id: int,
        network_interface: str | None = "lo",
        state_rate_hz: float = 50.0,
        stand_locked: bool = False,
    ) -> None:
        from unitree_sdk2py.core.channel import ChannelPublisher
        from unitree_sdk2py.idl.default import unitree_go_msg_dds__SportModeState_
        from unitree_sdk2py.idl.unitree_go.msg.dds_ import SportModeState_

        initialise_dds(domain_id, network_interface)
        self.base = base
        self.lock = lock
        self.stand_locked = stand_locked
        self.silent = False
        self.moves: list[ReceivedMove] = []
        self.calls: dict[int, int] = {}
        self.call_times: list[tuple[float, int]] = []  # (monotonic time, api id), Move excluded
        self._origin = base.pose()
        self._last_move = -math.inf
        self._new_state = unitree_go_msg_dds__SportModeState_
        _attach(self)
        self._publisher = ChannelPublisher(STATE_TOPIC, SportModeState_)
        self._publisher.Init()
        self._period = 1.0 / state_rate_hz
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._publish, name="go2-peer", daemon=True)
        self._thread.start()

    def _count(self, api_id: int) -> None:
        self.calls[api_id] = self.calls.get(api_id, 0) + 1

    def handle(self, api_id: int, parameter: str) -> tuple[int, str]:
        if api_id == MOVE:
            return self._on_move(parameter)
        self._count(api_id)
        self.call_times.append((time.monotonic(), api_id))
        if api_id == BALANCE_STAND:
            self.stand_locked = False
        if api_id in (STOP_MOVE, DAMP, STAND_DOWN, BALANCE_STAND):
            self._last_move = -math.inf
            with self.lock:
                self.base.stop()
        return 0, ""

    def _on_move(self, parameter: str) -> tuple[int, str]:
        self._count(MOVE)
        command = json.loads(parameter)
        now = time.monotonic()
        self.moves.append(ReceivedMove(now, command["x"], command["y"], command["z"]))
        if self.stand_locked:
            return 0, ""  # the real robot ignores Move until BalanceStand
        self._last_move = now
        with self.lock:
            self.base.set_velocity(command["x"], command["z"], command["y"])
        return 0, ""

    def _publish(self) -> None:
        while not self._stop.wait(self._period):
            now = time.monotonic()
            with self.lock:
                if now - self._last_move > MOVE_HOLD:
                    self.base.stop()
                else:  # keep the sim base's own watchdog fed while the Move holds
                    linear, lateral, angular = self.base.command
                    self.base.set_velocity(linear, angular, lateral)
                pose = self.base.pose()
                linear, lateral, angular = self.base.measured_velocity
            if self.silent:
                continue
            local = _relative(self._origin, pose)
            state = self._new_state()
            state.position = [local.x, local.y, 0.3]
            state.imu_state.rpy = [0.0, 0.0, local.yaw]
            state.velocity = [linear, lateral, 0.0]
            state.yaw_speed = angular
            state.error_code = STAND_LOCK if self.stand_locked else 0
            self._publisher.Write(state, 0.5)

    def close(self) -> None:
        _detach(self)
        self._stop.set()
        self._thread.join(timeout=2.0)
        self._publisher.Close()


def _relative(origin: Pose2D, pose: Pose2D) -> Pose2D:
    """`pose` in the frame of `origin` (the odometry frame the robot started in)."""
    c, s = math.cos(origin.yaw), math.sin(origin.yaw)
    dx, dy = pose.x - origin.x, pose.y - origin.y
    return Pose2D(c * dx + s * dy, -s * dx + c * dy, wrap_angle(pose.yaw - origin.yaw))


# The SDK's Server cannot be shut down and the DDS factory is a process singleton, so one
# "sport" service per process serves whichever peer is attached now.
_service_lock = threading.Lock()
_service_started = False
_active: Go2SportPeer | None = None
NO_ROBOT = 3104  # answered while no simulated robot is attached


def _attach(peer: Go2SportPeer) -> None:
    global _service_started, _active
    from unitree_sdk2py.rpc.server import Server

    with _service_lock:
        _active = peer
        if _service_started:
            return
        server = Server("sport")
        with contextlib.redirect_stdout(io.StringIO()):  # the SDK prints on start
            server._SetApiVersion(API_VERSION)
            for api_id in (
                DAMP,
                BALANCE_STAND,
                STOP_MOVE,
                STAND_UP,
                STAND_DOWN,
                RECOVERY_STAND,
                MOVE,
            ):
                server._RegistHandler(api_id, _dispatcher(api_id), False)
            server.Start(False)
        _service_started = True


def _detach(peer: Go2SportPeer) -> None:
    global _active
    with _service_lock:
        if _active is peer:
            _active = None


def _dispatcher(api_id: int):
    def dispatch(parameter: str) -> tuple[int, str]:
        peer = _active
        return (NO_ROBOT, "") if peer is None else peer.handle(api_id, parameter)

    return dispatch
