"""A simulated RealMan chassis API server on 127.0.0.1: robot_status, move, cancel, joystick.

It answers like the chassis (plain-text API paths in, one JSON object out per request) and
navigates by itself: `/api/move` plans on the simulator's map and follows the path with
its own controller, as the chassis' navigation stack would. The joystick command holds
for `JOY_HOLD` s. Tests can press the e-stop, stall replies or drop connections.

The pose it reports and navigates on is the simulated base's odometry (drift and slips
included), never the truth: the simulator gives the chassis no lidar to localise with, so
under drift this is a chassis that localises no better than its odometry.
"""

from __future__ import annotations

import json
import math
import socketserver
import threading
import time
from urllib.parse import parse_qs, urlsplit

from nava3_bt.frames import Pose2D
from nava3_bt.navigation.grid_planner import GridPlanner
from nava3_bt.navigation.pure_pursuit import PurePursuit
from nava3_bt.sim_stubs.kinematic_base import KinematicBase

JOY_HOLD = 0.5  # s a joystick command stays in force


class ChassisTcpPeer:
    def __init__(
        self,
        *,
        base: KinematicBase,
        lock: threading.Lock,
        planner: GridPlanner,
        host: str = "127.0.0.1",
        port: int = 0,
    ) -> None:
        self.base = base
        self.lock = lock
        self.planner = planner
        self.estop = False
        self.reply_delay = 0.0  # s: a slow chassis
        self.requests: list[tuple[float, str]] = []
        self.move_status = "idle"
        self._follower: PurePursuit | None = None
        self._goal: Pose2D | None = None
        self._joy_until = -math.inf
        self._server = _Server((host, port), _Handler)
        self._server.peer = self
        self.address = self._server.server_address[:2]
        self._stop = threading.Event()
        self._threads = [
            threading.Thread(target=self._server.serve_forever, name="chassis-api", daemon=True),
            threading.Thread(target=self._navigate, name="chassis-nav", daemon=True),
        ]
        for thread in self._threads:
            thread.start()

    # -- API ---------------------------------------------------------------------------------
    def answer(self, path: str) -> dict:
        self.requests.append((time.monotonic(), path))
        if self.reply_delay:
            time.sleep(self.reply_delay)
        parts = urlsplit(path)
        query = {k: v[0] for k, v in parse_qs(parts.query).items()}
        command = parts.path
        try:
            results = self._dispatch(command, query)
        except (KeyError, ValueError) as error:
            return _reply(command, status="INVALID_REQUEST", error=f"bad request {path!r}: {error}")
        return _reply(command, results=results)

    def _dispatch(self, command: str, query: dict[str, str]) -> dict:
        if command == "/api/robot_status":
            pose = self.base.pose()
            return {
                "move_status": self.move_status,
                "current_pose": {"x": pose.x, "y": pose.y, "theta": pose.yaw},
                "estop_state": self.estop,
                "hard_estop_state": False,
                "power_percent": 87,
                "error_code": "00000000",
            }
        if command == "/api/move":
            x, y, theta = (float(v) for v in query["location"].split(","))
            self._start_move(Pose2D(x, y, theta))
            return {}
        if command == "/api/move/cancel":
            self._cancel()
            return {}
        if command == "/api/joy_control":
            linear, angular = float(query["linear_velocity"]), float(query["angular_velocity"])
            if not self.estop and self._follower is None:
                self._joy_until = time.monotonic() + JOY_HOLD
                with self.lock:
                    self.base.set_velocity(linear, angular)
            return {}
        raise KeyError(f"unknown command {command}")

    def _start_move(self, goal: Pose2D) -> None:
        if self.estop:
            self.move_status = "failed"
            return
        start = self.base.pose()
        path = self.planner.plan((start.x, start.y), (goal.x, goal.y))
        if not path:
            self.move_status = "failed"
            return
        self._goal, self._follower = goal, PurePursuit(path)
        self.move_status = "running"

    def _cancel(self) -> None:
        if self._follower is not None:
            self._follower = None
            self.move_status = "canceled"
        with self.lock:
            self.base.stop()

    # -- the chassis' own navigation ----------------------------------------------------------
    def _navigate(self) -> None:
        while not self._stop.wait(0.05):
            follower = self._follower
            with self.lock:
                if self.estop:
                    self.base.stop()
                    if follower is not None:
                        self._follower, self.move_status = None, "failed"
                    continue
                if follower is None:
                    if time.monotonic() > self._joy_until:
                        self.base.stop()
                    continue
                pose = self.base.pose()
                if follower.done(pose):
                    self.base.stop()
                    self._follower, self.move_status = None, "succeeded"
                    continue
                command = follower.command(pose)
                self.base.set_velocity(command.linear, command.angular)

    def close(self) -> None:
        self._stop.set()
        self._server.shutdown()
        self._server.server_close()
        for thread in self._threads:
            thread.join(timeout=2.0)


def _reply(
    command: str, *, results: dict | None = None, status: str = "OK", error: str = ""
) -> dict:
    return {
        "type": "response",
        "command": command,
        "uuid": "",
        "status": status,
        "error_message": error,
        "results": results or {},
    }


class _Server(socketserver.ThreadingTCPServer):
    allow_reuse_address = True
    daemon_threads = True
    peer: ChassisTcpPeer


class _Handler(socketserver.BaseRequestHandler):
    def handle(self) -> None:
        peer: ChassisTcpPeer = self.server.peer  # type: ignore[attr-defined]
        buffer = ""
        while True:
            try:
                chunk = self.request.recv(4096)
            except OSError:
                return
            if not chunk:
                return
            buffer += chunk.decode(errors="replace")
            # Requests carry no terminator: each starts with "/api/".
            starts = [i for i in range(len(buffer)) if buffer.startswith("/api/", i)]
            for begin, end in zip(starts, [*starts[1:], len(buffer)], strict=True):
                text = buffer[begin:end].strip()
                self.request.sendall(json.dumps(peer.answer(text)).encode())
            buffer = ""
