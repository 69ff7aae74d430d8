"""The runner: fixed-rate ticking, and the base stopped on every way out."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import py_trees
import pytest

from nava3_bt.clock import SimClock, WallClock
from nava3_bt.mission.runner import MissionRunner
from tests.stubs import StubBase

pytestmark = pytest.mark.realtime  # keeps to wall-clock time: run alone (scripts/test.sh)

Status = py_trees.common.Status


class Drive(py_trees.behaviour.Behaviour):
    """Keeps the base moving; optionally raises after some ticks."""

    def __init__(self, name: str, base: StubBase, explode_after: int | None = None) -> None:
        super().__init__(name=name)
        self.base, self.explode_after, self.ticks = base, explode_after, 0
        self.terminated_with: Status | None = None

    def update(self) -> Status:
        self.ticks += 1
        if self.explode_after is not None and self.ticks > self.explode_after:
            raise RuntimeError("driver fault")
        self.base.set_velocity(0.3, 0.0)
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        self.terminated_with = new_status


def test_an_exception_stops_the_base_and_propagates() -> None:
    clock = SimClock()
    base = StubBase(clock)
    leaf = Drive("Drive", base, explode_after=3)
    runner = MissionRunner(root=leaf, base=base, clock=clock, sim_step=clock.advance)
    with pytest.raises(RuntimeError, match="driver fault"):
        runner.run()
    assert base.stopped and leaf.terminated_with == Status.INVALID


def test_a_stop_request_interrupts_and_stops_the_base() -> None:
    clock = SimClock()
    base = StubBase(clock)
    leaf = Drive("Drive", base)
    runner = MissionRunner(
        root=leaf, base=base, clock=clock, sim_step=lambda dt: runner.request_stop()
    )
    outcome = runner.run()
    assert outcome.status == "interrupted" and base.stopped
    assert leaf.terminated_with == Status.INVALID


def test_wall_clock_ticks_at_the_rate_and_records_tick_times() -> None:
    clock = WallClock()
    base = StubBase(SimClock())
    runner = MissionRunner(
        root=Drive("Drive", base), base=base, clock=clock, rate_hz=50.0, max_ticks=10
    )
    start = time.monotonic()
    outcome = runner.run()
    assert outcome.ticks == 10 and len(outcome.tick_seconds) == 10
    assert time.monotonic() - start >= 9 * 0.02 * 0.9
    assert outcome.tick_ms(0.99) < 20.0 and base.stopped


def test_sigterm_ends_a_mission_with_the_base_stopped() -> None:
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "nava3_bt.cli",
            "run",
            "--instruction",
            "I want a cup of coffee",
            "--model-latency",
            "60",
            "--json",
            "--view",
            "log",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    # Set-up loads the world and the models (a machine-dependent while); then ReasonGoal
    # waits out the model latency: that is when the signal comes.
    assert process.stdout is not None
    for line in process.stdout:
        if "ReasonGoal" in line:
            break
    process.send_signal(signal.SIGTERM)
    out, err = process.communicate(timeout=30)
    assert process.returncode == 143, err  # 128 + SIGTERM: interrupted, not a failed mission
    assert "interrupted (SIGTERM)" in err
    report = json.loads(out.strip().splitlines()[-1])
    assert report["outcome"] == "interrupted" and report["failure_reason"] == "interrupted"
    assert report["path_length_m"] == 0.0
