"""xdist groups and the marks scripts/test.sh picks the real-time tests' workers by.

The real-time tests that run whole missions run on two workers (scripts/test.sh). Those
of them that talk DDS on loopback (the Go2 SDK, ROS 2) or bind fixed ports (Groot2's)
share a network with any other such test running at the same time: two Go2 peers on one
DDS domain answer each other's requests (a Go2 test hung that way on two workers,
2026-12-24), and a leaked DDS thread writes on into the next test's domain. They share
one worker. The other loopback tests time latencies and run alone.
"""

from __future__ import annotations

import pytest

ON_THE_LOOPBACK_NETWORK = pytest.mark.xdist_group("loopback-network")
# A real-time test that runs a whole mission and checks what it did, not how soon something
# answered: scripts/test.sh runs these two at a time (they mostly wait on the clock). The
# tests that time a latency (a watchdog, a killed executive, the tick's p99) run alone.
TWO_AT_A_TIME = pytest.mark.two_at_a_time
