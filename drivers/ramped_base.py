"""A base whose commands go out on a fixed-rate stream: the tree sets the ramp's target, the
driver's stream thread sends what the ramp allows (the CAN, Go2 and chassis drivers)."""

from __future__ import annotations

import threading
import time

from nava3_bt.drivers.base import Base
from nava3_bt.drivers.command_stream import CommandStream
from nava3_bt.drivers.motion_limits import BaseLimits, BodyVelocity, VelocityRamp


class RampedBase(Base):
    """Subclasses call `_init_ramp` first and start `self._stream` when they are ready."""

    _stream: CommandStream

    def _init_ramp(self, limits: BaseLimits, command_timeout: float) -> None:
        self._lock = threading.Lock()
        self._ramp = VelocityRamp(limits, command_timeout)
        self._closed = False

    def set_velocity(self, linear: float, angular: float, lateral: float = 0.0) -> None:
        if self._closed:
            return
        with self._lock:
            self._ramp.target(BodyVelocity(linear, angular, lateral), time.monotonic())

    def stop(self) -> None:
        with self._lock:
            self._ramp.target(BodyVelocity(), time.monotonic())

    @property
    def command_stream(self) -> CommandStream:
        return self._stream

    def close(self) -> None:
        """Stop the ramp and the stream, send the transport's own stop, release it. Every
        driver closes in this order; what differs is the last word and the release."""
        if self._closed:
            return
        self._closed = True
        with self._lock:
            self._ramp.halt()
        self._stream.stop()
        self._last_word()
        self._release()

    def _last_word(self) -> None:
        """Command a stop on the wire, whatever the stream was doing (errors flagged, not
        raised: closing must reach the release)."""

    def _release(self) -> None:
        """Free the transport (bus, DDS entities, socket)."""
