"""The simulator stepped on wall time, for missions that drive a real driver through a peer.

The lock-step simulator advances only when the runner says so. A real driver streams
commands on its own threads against wall time, so here a thread steps the simulator to
follow the wall clock instead; peers (the simulated robot firmware) touch the sim base
only under `lock`.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable


class RealTimeSim:
    def __init__(self, *, step: Callable[[float], None], rate_hz: float = 200.0) -> None:
        self._step = step
        self.period = 1.0 / rate_hz
        self.lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="realtime-sim", daemon=True)

    def start(self) -> RealTimeSim:
        self._thread.start()
        return self

    def _run(self) -> None:
        last = time.monotonic()
        while not self._stop.wait(self.period):
            now = time.monotonic()
            with self.lock:
                self._step(now - last)
            last = now

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)
