"""A real driver on a simulated robot: the simulator on wall time, the protocol peer the
profile's driver talks to, and the driver itself, started and stopped together.

Transports are the real ones: python-can's virtual bus (CAN), DDS on loopback in a
non-zero domain (Go2), TCP on 127.0.0.1 (chassis API).
"""

from __future__ import annotations

import itertools
import time

import can

from nava3_bt.drivers.base import Base
from nava3_bt.drivers.registry import open_base
from nava3_bt.drivers.robot_profile import RobotProfile
from nava3_bt.errors import UserError
from nava3_bt.navigation.grid_planner import GridPlanner
from nava3_bt.sim_stubs.realtime_sim import RealTimeSim
from nava3_bt.sim_stubs.simulator import Simulator

SIM_DDS_DOMAIN = 73  # never a real robot's default domain (0)
SIM_DDS_INTERFACE = "lo"
SIM_ROS2_DOMAIN = 74  # the simulated ROS 2 robot: neither ROS default (0) nor the Go2 peer
_channel_numbers = itertools.count()


class PeerRobot:
    def __init__(
        self,
        *,
        profile: RobotProfile,
        sim: Simulator,
        planner: GridPlanner,
        ready_timeout: float = 5.0,
    ) -> None:
        self.profile = profile
        self.realtime = RealTimeSim(step=sim.step).start()
        self._buses: list[can.BusABC] = []
        self.peer = None
        self.base: Base | None = None
        try:
            self.base = self._open(profile, sim, planner)
            self._wait_ready(ready_timeout)
        except BaseException:
            self.close()
            raise

    def _open(self, profile: RobotProfile, sim: Simulator, planner: GridPlanner) -> Base:
        lock, start = self.realtime.lock, sim.base.pose()
        if profile.driver == "realman-can":
            from nava3_bt.sim_stubs.agilex_can_peer import AgileXBasePeer

            channel = f"nava3-sim-can-{next(_channel_numbers)}"
            self._buses = [can.Bus(interface="virtual", channel=channel) for _ in range(2)]
            self.peer = AgileXBasePeer(
                bus=self._buses[0], base=sim.base, lock=lock, track_width=profile.track_width or 0.5
            )
            return open_base(profile, bus=self._buses[1], odom_origin=start, bus_config=None)
        if profile.driver == "go2":
            from nava3_bt.sim_stubs.go2_sport_peer import Go2SportPeer

            self.peer = Go2SportPeer(
                base=sim.base,
                lock=lock,
                domain_id=SIM_DDS_DOMAIN,
                network_interface=SIM_DDS_INTERFACE,
            )
            return open_base(
                profile,
                domain_id=SIM_DDS_DOMAIN,
                network_interface=SIM_DDS_INTERFACE,
                odom_origin=start,
            )
        if profile.driver == "realman-tcp":
            from nava3_bt.sim_stubs.chassis_tcp_peer import ChassisTcpPeer

            self.peer = ChassisTcpPeer(base=sim.base, lock=lock, planner=planner)
            host, port = self.peer.address
            return open_base(profile, host=host, port=port)
        if profile.driver == "ros2":
            from nava3_bt.drivers.ros2 import settings_of
            from nava3_bt.sim_stubs.ros2_peer import Ros2RobotPeer

            # Its own domain on loopback; map -> odom on tf places odometry in the map.
            settings = settings_of(profile).with_domain(SIM_ROS2_DOMAIN, SIM_DDS_INTERFACE)
            self.peer = Ros2RobotPeer(base=sim.base, lock=lock, settings=settings)
            return open_base(profile, settings=settings)
        raise UserError(f"no simulated peer for driver {profile.driver!r}")

    def _wait_ready(self, timeout: float) -> None:
        assert self.base is not None
        deadline = time.monotonic() + timeout
        while not self.base.health().ok:
            if time.monotonic() > deadline:
                raise UserError(
                    f"the {self.profile.driver} driver did not come up against the simulated robot:"
                    f" {self.base.health().message}"
                )
            time.sleep(0.02)

    def close(self) -> None:
        if self.base is not None:
            self.base.close()
        if self.peer is not None:
            self.peer.close()
        self.realtime.stop()
        for bus in self._buses:
            bus.shutdown()
