"""What the robot does when the executive's process is killed (SIGKILL: no cleanup runs).

The driver runs in a child process, the simulated robot here; the transports cross the
process boundary for real: CAN frames over python-can's udp_multicast interface (loopback),
Go2 RPC over DDS on loopback. The measured latencies are the ones docs/drivers.md quotes.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import textwrap
import time

import can
import pytest

from nava3_bt.sim_stubs.agilex_can_peer import COMMUNICATION_TIMEOUT, AgileXBasePeer
from tests.driver_rig import FloorRig, wait_for

pytestmark = pytest.mark.realtime  # keeps to wall-clock time: run alone (scripts/test.sh)

GROUP = "ff15:7079:7468:6f6e:6465:6d6f:6d63:6173"  # python-can's default IPv6 group

CAN_CHILD = """
import sys, time, can
from nava3_bt.drivers.realman_can import RealManCanBase
bus = can.Bus(interface="udp_multicast", channel={group!r}, port={port})
base = RealManCanBase(bus=bus, track_width=0.55)
while True:  # a ticking executive, until it is killed
    base.set_velocity(0.4, 0.0)
    time.sleep(0.05)
"""

GO2_CHILD = """
import time
from nava3_bt.drivers.go2 import Go2Base
base = Go2Base(domain_id=73, network_interface="lo")
while True:
    base.set_velocity(0.4, 0.0)
    time.sleep(0.05)
"""


def _kill_and_time(child: subprocess.Popen, rig: FloorRig) -> float:
    assert wait_for(lambda: rig.base.velocity[0] > 0.35, timeout=15.0), "the child never drove"
    killed_at = time.monotonic()
    os.kill(child.pid, signal.SIGKILL)
    assert wait_for(lambda: rig.base.command == (0.0, 0.0, 0.0), timeout=3.0)
    latency = time.monotonic() - killed_at
    child.wait(timeout=5)
    print(f"stop latency after SIGKILL: {latency * 1000:.0f} ms")
    return latency


def _spawn(code: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", textwrap.dedent(code)], stderr=subprocess.PIPE)


def test_a_killed_can_executive_stops_the_base_within_its_timeout() -> None:
    port = random.randint(40000, 49000)
    with FloorRig() as rig:
        bus = can.Bus(interface="udp_multicast", channel=GROUP, port=port)
        peer = AgileXBasePeer(bus=bus, base=rig.base, lock=rig.lock, track_width=0.55)
        child = _spawn(CAN_CHILD.format(group=GROUP, port=port))
        try:
            latency = _kill_and_time(child, rig)
        finally:
            if child.poll() is None:
                child.kill()
            peer.close()
            bus.shutdown()
    # The base's communication protection: 500 ms after the last 0x111, plus one feedback period.
    assert COMMUNICATION_TIMEOUT - 0.05 < latency < COMMUNICATION_TIMEOUT + 0.1


def test_a_killed_go2_executive_stops_the_robot_when_the_move_expires() -> None:
    pytest.importorskip("unitree_sdk2py", reason="the go2 extra is not installed")
    from nava3_bt.sim_stubs.go2_sport_peer import MOVE_HOLD, Go2SportPeer

    with FloorRig(model="holonomic") as rig:
        peer = Go2SportPeer(base=rig.base, lock=rig.lock, domain_id=73, network_interface="lo")
        child = _spawn(GO2_CHILD)
        try:
            latency = _kill_and_time(child, rig)
        finally:
            if child.poll() is None:
                child.kill()
            peer.close()
    # The robot keeps the last Move for about a second; the driver cannot shorten that.
    assert MOVE_HOLD - 0.1 < latency < MOVE_HOLD + 0.15
