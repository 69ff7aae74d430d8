"""Every exit closes the drivers (issue 18): on each way out of a mission, the base's peer sees
the zero command last and then no more commands (the driver's stream has ended).

The base is the real CAN driver against the simulated AgileX base on python-can's virtual
bus; a third node on the same bus listens to the 0x111 motion commands, as a CAN analyser
would. Paths: bad runner settings, an exception in a leaf, SIGINT and SIGTERM (the last two
in a child process running `nava3 run`, since a signal needs a process of its own).
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import can
import pytest

from nava3_bt.drivers.realman_can import MOTION_COMMAND, agilex_database
from nava3_bt.frames import Pose2D
from nava3_bt.mapping.map_directory import write_map_directory
from nava3_bt.mission.robot import RobotMissionConfig
from nava3_bt.sim_stubs.world_file import load_world
from nava3_bt.sim_stubs.world_map import build_map
from tests.test_robot_mission import CanRobot

pytestmark = pytest.mark.realtime  # keeps to wall-clock time: run alone (scripts/test.sh)

START = Pose2D(8.7, 5.6, 0.0)  # corridor, south of the tea room door
QUIET = 0.4  # s after the exit in which no command may arrive (the stream sends every 20 ms)


class Listener:
    """A node on the bus that decodes every 0x111 (time, linear, angular)."""

    def __init__(self, channel: str) -> None:
        self.bus = can.Bus(interface="virtual", channel=channel)
        self.commands: list[tuple[float, float, float]] = []
        self._db = agilex_database()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._listen, daemon=True)
        self._thread.start()

    def _listen(self) -> None:
        while not self._stop.is_set():
            message = self.bus.recv(timeout=0.02)
            if message is not None and message.arbitration_id == MOTION_COMMAND:
                values = self._db.decode_message(MOTION_COMMAND, message.data)
                self.commands.append(
                    (time.monotonic(), values["linear_velocity"], values["angular_velocity"])
                )

    def driving(self) -> bool:
        return any(linear > 0.05 for _, linear, _ in self.commands)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=1.0)
        self.bus.shutdown()


def assert_stopped_and_silent(listener: Listener, exited_at: float) -> None:
    time.sleep(QUIET)
    assert listener.commands, "the driver never sent a command"
    _, linear, angular = listener.commands[-1]
    assert (linear, angular) == (0.0, 0.0), listener.commands[-5:]
    late = [c for c in listener.commands if c[0] > exited_at + 0.05]
    assert not late, f"{len(late)} commands after the exit: the stream did not end"


@pytest.fixture(scope="module")
def office_map(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("office_map")
    write_map_directory(out, build_map(load_world("office")))
    return out


def _robot_mission(office_map: Path, robot: CanRobot):
    config = RobotMissionConfig(
        map_dir=office_map, robot="realman-can", instruction="I want a cup of coffee"
    )
    return robot.mission(config)


def test_bad_runner_settings_close_the_driver(office_map: Path) -> None:
    """A runner that refuses its settings (here a rate of 0 that bypassed the flag checks)
    raises after the drivers opened: they must close on the way out."""
    robot = CanRobot(START)
    listener = Listener(robot.peer_robot.peer.bus.channel_id)
    try:
        mission = _robot_mission(office_map, robot)
        object.__setattr__(mission.config, "rate_hz", 0.0)  # the one way past config.check()
        with pytest.raises(ValueError, match="tick rate must be positive"):
            mission.run()
        exited_at = time.monotonic()
        assert_stopped_and_silent(listener, exited_at)
    finally:
        listener.close()
        robot.close()


class FaultyWheels:
    """The real driver, whose set_velocity raises once the base has driven for a second:
    an exception inside a driving leaf's tick."""

    def __init__(self, driver, listener: Listener) -> None:
        self._driver = driver
        self._listener = listener
        self._since: float | None = None

    def set_velocity(self, *args, **kwargs):
        if self._listener.driving():
            self._since = self._since or time.monotonic()
            if time.monotonic() - self._since > 1.0:
                raise RuntimeError("wheel controller fault (test)")
        return self._driver.set_velocity(*args, **kwargs)

    def __getattr__(self, name: str):
        return getattr(self._driver, name)


def test_an_exception_in_a_leaf_closes_the_driver(office_map: Path) -> None:
    robot = CanRobot(START)
    listener = Listener(robot.peer_robot.peer.bus.channel_id)
    real_base = robot.peer_robot.base
    robot.peer_robot.base = FaultyWheels(real_base, listener)
    try:
        mission = _robot_mission(office_map, robot)
        with pytest.raises(RuntimeError, match="wheel controller fault"):
            mission.run()
        exited_at = time.monotonic()
        assert listener.driving()  # it was moving when the leaf raised
        assert_stopped_and_silent(listener, exited_at)
    finally:
        robot.peer_robot.base = real_base
        listener.close()
        robot.close()


CHILD = """
import json, sys, threading, time
sys.path.insert(0, {root!r})
from tests.test_exit_paths import Listener
from nava3_bt.cli import main

# The first simulated CAN robot of this process is on this channel (sim_stubs/peer_robot.py).
listener = Listener("nava3-sim-can-0")

def announce():
    while not listener.driving():
        time.sleep(0.02)
    print("DRIVING", file=sys.stderr, flush=True)

threading.Thread(target=announce, daemon=True).start()
status = main(sys.argv[1:])
exited_at = time.monotonic()
time.sleep({quiet})
late = [c for c in listener.commands if c[0] > exited_at + 0.05]
print("RESULT " + json.dumps(
    {{"status": status, "last": listener.commands[-1][1:], "late": len(late)}}
), file=sys.stderr, flush=True)
"""


CHILD_ARGS = [
    *("run", "--robot", "realman-can", "--start", "8.7,5.6,0"),
    *("--instruction", "I want a cup of coffee", "--view", "quiet", "--json"),
]


@pytest.mark.parametrize(("signum", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_mid_mission_closes_the_driver_and_exits_128_plus_its_number(
    signum: int, status: int
) -> None:
    root = str(Path(__file__).resolve().parents[1])
    code = textwrap.dedent(CHILD.format(root=root, quiet=QUIET))
    child = subprocess.Popen(
        [sys.executable, "-c", code, *CHILD_ARGS],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=root,
    )
    try:
        lines = []
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:
            line = child.stderr.readline()
            if not line:
                break
            lines.append(line)
            if line.startswith("DRIVING"):
                break
        assert lines and lines[-1].startswith("DRIVING"), "".join(lines)
        child.send_signal(signum)
        out, err = child.communicate(timeout=30)
    finally:
        if child.poll() is None:
            child.kill()
    assert child.returncode == 0, err  # the child script itself ends normally
    result = json.loads(next(ln for ln in err.splitlines() if ln.startswith("RESULT "))[7:])
    assert result["status"] == status
    assert f"nava3: interrupted ({signal.Signals(signum).name})" in err
    assert result["last"] == [0.0, 0.0] and result["late"] == 0, result
    report = json.loads(out.strip().splitlines()[-1])
    assert report["outcome"] == "interrupted" and report["failure_reason"] == "interrupted"


def test_sigterm_during_start_up_exits_143_without_a_traceback() -> None:
    """Before the runner's own handler is installed (loading the world and the models), a
    SIGTERM unwinds like Ctrl-C: every `finally` runs, and the status is 143, not -15."""
    child = subprocess.Popen(
        [sys.executable, "-m", "nava3_bt.cli", *CHILD_ARGS],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(6.0)  # imports done; the world, the map and the embedder are loading
    child.send_signal(signal.SIGTERM)
    _, err = child.communicate(timeout=60)
    assert child.returncode == 143, err
    assert "nava3: interrupted (SIGTERM)" in err and "Traceback" not in err


def test_sigterm_swallowed_by_native_code_still_ends_as_an_interrupt(monkeypatch, capsys) -> None:
    """torch's weight loading catches the Terminated raised in it and throws a ValueError in
    its place (seen in CI): whatever unwinds after a SIGTERM ends as 143, no traceback."""
    import os

    import nava3_bt.cli as cli
    import nava3_bt.cli.run as run_module

    def loading_weights(args) -> int:
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(1.0)  # the handler runs here
        except BaseException as error:  # what native code does with it
            raise ValueError("could not determine the shape of object type") from error
        return 0

    monkeypatch.setattr(run_module, "run_command", loading_weights)
    monkeypatch.setattr(cli, "_TERMINATE_RECEIVED", threading.Event())
    previous = signal.getsignal(signal.SIGTERM)
    assert cli.main(["run", "--instruction", "I want a cup of coffee"]) == 143
    assert "nava3: interrupted (SIGTERM)" in capsys.readouterr().err
    assert signal.getsignal(signal.SIGTERM) == previous


def test_an_error_without_a_sigterm_is_not_taken_for_one(monkeypatch) -> None:
    import nava3_bt.cli as cli
    import nava3_bt.cli.run as run_module

    def broken(args) -> int:
        raise ValueError("a bug")

    monkeypatch.setattr(run_module, "run_command", broken)
    monkeypatch.setattr(cli, "_TERMINATE_RECEIVED", threading.Event())
    with pytest.raises(ValueError, match="a bug"):
        cli.main(["run", "--instruction", "I want a cup of coffee"])
