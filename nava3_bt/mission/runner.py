"""The tree runner: ticks at a fixed rate and stops the base on every way out.

On a robot it ticks on wall time. In simulation it ticks in lock-step with the simulator:
each tick advances the sim clock by one period. Compute work (a plan, a capture, a depth
frame) is waited for before the clock moves; while a model call is busy, sim time stands
still and the tree waits for it, so results do not depend on how fast this machine thinks,
and the run is deterministic.
"""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import py_trees

from nava3_bt.clock import Clock, WallClock
from nava3_bt.drivers.base import Base
from nava3_bt.workers import WorkerPool

Status = py_trees.common.Status


class TickObserver(Protocol):
    """Sees the tree after every tick (live view, recorder); must not block."""

    def on_tick(self, tick: int) -> None: ...


@dataclass
class RunOutcome:
    status: str  # "success" | "failure" | "interrupted"
    ticks: int
    tick_seconds: list[float] = field(default_factory=list)
    wall_time: float = 0.0
    mission_time: float = 0.0
    reason: str = ""  # why the runner itself ended the mission (an abort, the model budget)
    signal: int | None = None  # the signal that interrupted it (SIGINT, SIGTERM)
    model_wait: float = 0.0  # s of wall time the sim clock stood still for model calls

    def tick_ms(self, quantile: float) -> float:
        return (
            float(np.quantile(self.tick_seconds, quantile) * 1000.0) if self.tick_seconds else 0.0
        )

    @property
    def tick_max_ms(self) -> float:
        return max(self.tick_seconds, default=0.0) * 1000.0


class MissionRunner:
    def __init__(
        self,
        *,
        root: py_trees.behaviour.Behaviour,
        base: Base,
        clock: Clock,
        rate_hz: float = 20.0,
        sim_step: Callable[[float], None] | None = None,
        workers: tuple[WorkerPool, ...] = (),
        compute: tuple[WorkerPool, ...] = (),
        visitors: list[py_trees.visitors.VisitorBase] | None = None,
        observers: list[TickObserver] | None = None,
        max_ticks: int | None = None,
        abort: Callable[[], str] | None = None,
        model_budget: float | None = None,
    ) -> None:
        """`abort`, asked after every tick: a reason ends the mission as failed (a tripped
        model breaker). `model_budget`: in simulation, the wall-clock seconds the sim clock may
        stand still for model calls in all, so a hanging model cannot stretch a mission for
        hours while its mission clock shows seconds."""
        if rate_hz <= 0:
            raise ValueError("the tick rate must be positive")
        if sim_step is None and not isinstance(clock, WallClock):
            raise ValueError("a runner without a simulator to step must tick on a WallClock")
        self.tree = py_trees.trees.BehaviourTree(root=root)
        for visitor in visitors or []:
            self.tree.add_visitor(visitor)
        self.base = base
        self.clock = clock
        self._wall_clock = clock if isinstance(clock, WallClock) else None
        self.period = 1.0 / rate_hz
        self.sim_step = sim_step
        self.workers = workers
        self.compute = compute
        self.max_ticks = max_ticks
        self.observers = observers or []
        self.abort = abort
        self.model_budget = model_budget
        self._model_wait = 0.0
        self._stop_requested = threading.Event()
        self._signal: int | None = None

    def request_stop(self, signum: int | None = None) -> None:
        self._signal = self._signal or signum
        self._stop_requested.set()

    def run(self) -> RunOutcome:
        outcome = RunOutcome(status="interrupted", ticks=0)
        previous = self._install_signal_handlers()
        start_wall, start_clock = time.perf_counter(), self.clock.now()
        next_deadline = self.clock.now()
        try:
            self.tree.setup()
            while True:
                began = time.perf_counter()
                self.tree.tick()
                outcome.tick_seconds.append(time.perf_counter() - began)
                for worker in (*self.workers, *self.compute):
                    worker.end_tick()
                outcome.ticks += 1
                for observer in self.observers:
                    observer.on_tick(outcome.ticks)
                status = self.tree.root.status
                if status in (Status.SUCCESS, Status.FAILURE):
                    outcome.status = "success" if status == Status.SUCCESS else "failure"
                    break
                reason = self._abort_reason()
                if reason:
                    outcome.status, outcome.reason = "failure", reason
                    break
                if self._stop_requested.is_set() or (
                    self.max_ticks is not None and outcome.ticks >= self.max_ticks
                ):
                    break
                if self.sim_step is not None:
                    self._advance_sim()
                else:
                    next_deadline += self.period
                    assert self._wall_clock is not None  # checked in __init__
                    self._wall_clock.sleep_until(next_deadline)
        except KeyboardInterrupt:
            outcome.status = "interrupted"
            self._signal = self._signal or signal.SIGINT
        finally:
            # Every way out: pre-empt running leaves (they stop the base and cancel calls),
            # then stop the base ourselves in case a leaf could not.
            self.tree.root.stop(Status.INVALID)
            self.base.stop()
            self._restore_signal_handlers(previous)
            outcome.wall_time = time.perf_counter() - start_wall
            outcome.mission_time = self.clock.now() - start_clock
            outcome.model_wait = self._model_wait
            if outcome.status == "interrupted":
                outcome.signal = self._signal
        return outcome

    def _abort_reason(self) -> str:
        if self.abort is not None:
            reason = self.abort()
            if reason:
                return reason
        if self.model_budget is not None and self._model_wait > self.model_budget:
            return (
                f"model time budget used up: the models took {self._model_wait:.0f} s of wall"
                f" time (budget {self.model_budget:g} s per mission in simulation)"
            )
        return ""

    def _advance_sim(self) -> None:
        # Planning and rendering are short and CPU-bound: wait for them, so ticks do not
        # fight them for the interpreter. Model calls may be slow: wait for them below.
        for worker in self.compute:
            worker.wait_idle()
        busy = [w for w in self.workers if w.pending()]
        if busy:
            # Sim time stands still while a model thinks, and the tree does not tick
            # meanwhile: otherwise how many ticks a call takes would depend on this machine's
            # speed, and so would what the observers do in those ticks (a depth frame swapped
            # into the obstacle layer before or after a plan is asked for). The result shows
            # on the next tick; the wait is checked against the budget a period at a time.
            began = time.perf_counter()
            while any(w.running() for w in busy) and not self._stop_requested.is_set():
                for worker in busy:
                    worker.wait_idle(timeout=self.period)
                waited = self._model_wait + time.perf_counter() - began
                if self.model_budget is not None and waited > self.model_budget:
                    break
            self._model_wait += time.perf_counter() - began
            return
        assert self.sim_step is not None
        self.sim_step(self.period)

    def _install_signal_handlers(self) -> dict[int, object]:
        if threading.current_thread() is not threading.main_thread():
            return {}
        previous = {}
        for signum in (signal.SIGINT, signal.SIGTERM):
            previous[signum] = signal.getsignal(signum)
            signal.signal(signum, lambda number, _frame: self.request_stop(number))
        return previous

    @staticmethod
    def _restore_signal_handlers(previous: dict[int, object]) -> None:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
