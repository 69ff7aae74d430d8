"""A thread that calls a send function at a fixed period on drift-free deadlines.

Robot bases drop their last command after a timeout (AgileX: 500 ms without 0x111; Go2:
about 1 s after a Move), so a driver must keep sending for as long as it is alive. The
stream keeps its own deadlines (no accumulated drift) and survives a failing send: the
error is handed to `on_error` and the next period tries again.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable


class CommandStream:
    def __init__(
        self,
        *,
        name: str,
        period: float,
        send: Callable[[float], None],
        on_error: Callable[[Exception], None],
    ) -> None:
        if period <= 0.0:
            raise ValueError("the command period must be positive")
        self.name = name
        self.period = period
        self._send = send
        self._on_error = on_error
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self.sends = 0

    def start(self) -> None:
        self._thread.start()

    def _run(self) -> None:
        deadline = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            try:
                self._send(now)
                self.sends += 1
            except Exception as error:  # a bus or socket error must not end the stream
                self._on_error(error)
            deadline += self.period
            if deadline < now:  # we fell behind (machine stalled): resynchronise, no burst
                deadline = now + self.period
            self._stop.wait(max(0.0, deadline - time.monotonic()))

    def stop(self) -> None:
        """End the stream and wait for the thread; safe to call twice."""
        self._stop.set()
        if self._thread.is_alive() and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)

    @property
    def running(self) -> bool:
        return self._thread.is_alive()
