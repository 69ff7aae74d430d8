"""A simulated AgileX base on a python-can bus: the firmware side of protocol V2.

It obeys 0x421 (control mode), 0x111 (motion, only in CAN mode and not e-stopped) and
0x441 (clear faults), applies the protocol's 500 ms communication protection, and every
20 ms publishes 0x211 (system state), 0x221 (motion state) and 0x311 (wheel odometry)
computed from the simulated base's odometry (its drift and slips included, never
the true motion). Tests reach in to press the e-stop,
raise error bits or silence the feedback.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass

import can

from nava3_bt.drivers.realman_can import (
    CLEAR_FAULTS,
    CONTROL_MODE,
    ERROR_BITS,
    MOTION_COMMAND,
    MOTION_STATE,
    ODOMETRY,
    SYSTEM_STATE,
    agilex_database,
)
from nava3_bt.sim_stubs.kinematic_base import KinematicBase

COMMUNICATION_TIMEOUT = 0.5  # s: the base stops when no 0x111 arrives for this long


@dataclass(frozen=True)
class ReceivedCommand:
    time: float  # monotonic seconds at reception
    linear: float
    angular: float
    lateral: float


class AgileXBasePeer:
    def __init__(
        self,
        *,
        bus: can.BusABC,
        base: KinematicBase,
        lock: threading.Lock,
        track_width: float,
        feedback_period: float = 0.02,
        battery_voltage: float = 25.2,
    ) -> None:
        self.bus = bus
        self.base = base
        self.lock = lock
        self.track_width = track_width
        self.battery_voltage = battery_voltage
        self.mode = 0  # standby at power-up
        self.estop = False
        self.estop_time = float("inf")
        self.silent = False
        self.errors: set[str] = set()
        self.received: list[ReceivedCommand] = []
        self.frames_seen: dict[int, int] = {}
        self._db = agilex_database()
        self._wheels = [0.0, 0.0]
        self._last_command = -float("inf")
        self._count = 0
        self._stop = threading.Event()
        self._notifier = can.Notifier(bus, [self._on_message], timeout=0.05)
        self._period = feedback_period
        self._thread = threading.Thread(target=self._publish, name="agilex-peer", daemon=True)
        self._thread.start()

    # -- what the firmware receives ------------------------------------------------------
    def _on_message(self, message: can.Message) -> None:
        frame_id = message.arbitration_id
        self.frames_seen[frame_id] = self.frames_seen.get(frame_id, 0) + 1
        if frame_id == CONTROL_MODE:
            self.mode = self._db.decode_message(frame_id, message.data, decode_choices=False)[
                "mode"
            ]
        elif frame_id == CLEAR_FAULTS:
            self.errors.clear()
        elif frame_id == MOTION_COMMAND:
            signals = self._db.decode_message(frame_id, message.data)
            now = time.monotonic()
            self.received.append(
                ReceivedCommand(
                    now,
                    signals["linear_velocity"],
                    signals["angular_velocity"],
                    signals["lateral_velocity"],
                )
            )
            if self.mode == 1 and not self.estop and not self._faulted():
                self._last_command = now
                with self.lock:
                    self.base.set_velocity(
                        signals["linear_velocity"],
                        signals["angular_velocity"],
                        signals["lateral_velocity"],
                    )

    def _faulted(self) -> bool:
        return bool(self.errors - {"battery_warning"})

    # -- what the firmware publishes -----------------------------------------------------
    def _publish(self) -> None:
        while not self._stop.wait(self._period):
            now = time.monotonic()
            with self.lock:
                if now - self._last_command > COMMUNICATION_TIMEOUT or self.estop:
                    self.base.stop()
                linear, lateral, angular = self.base.measured_velocity
                # The odometers count what the wheels turned (the drift model's count, slips
                # included), not how the base truly moved: a driver must not see the truth.
                distance, turned = self.base.odometry_travel
            self._wheels[0] = distance - 0.5 * turned * self.track_width
            self._wheels[1] = distance + 0.5 * turned * self.track_width
            if self.silent:
                continue
            self._count = (self._count + 1) % 256
            state = {bit: int(bit in self.errors) for bit in ERROR_BITS}
            state.update(
                vehicle_state=1 if self.estop else (2 if self._faulted() else 0),
                control_mode=self.mode,
                battery_voltage=self.battery_voltage,
                count=self._count,
            )
            try:
                self._send(SYSTEM_STATE, state)
                self._send(
                    MOTION_STATE,
                    {
                        "linear_velocity": round(linear, 3),
                        "angular_velocity": round(angular, 3),
                        "lateral_velocity": round(lateral, 3),
                        "steering_angle": 0.0,
                    },
                )
                # The wire carries whole millimetres; so does this.
                self._send(
                    ODOMETRY,
                    {
                        "left_wheel": round(self._wheels[0], 3),
                        "right_wheel": round(self._wheels[1], 3),
                    },
                )
            except can.CanError:
                continue  # a real base drops a frame on a bus error, then goes on

    def _send(self, frame_id: int, signals: dict) -> None:
        data = self._db.get_message_by_frame_id(frame_id).encode(signals)
        self.bus.send(can.Message(arbitration_id=frame_id, data=data, is_extended_id=False))

    # -- test controls ---------------------------------------------------------------------
    def press_estop(self) -> None:
        self.estop = True
        self.estop_time = time.monotonic()
        with self.lock:
            self.base.stop()

    def release_estop(self) -> None:
        self.estop = False

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        self._notifier.stop()
