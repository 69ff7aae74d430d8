"""`nava3 run --map MAPDIR --robot ...`: a real-robot mission from a map directory.

There is no robot here, so the drivers are the real CAN driver against the simulated AgileX
base and the simulator's camera, handed in; the map, regions, planner and tree come from the
MAPDIR exactly as on a robot."""

from __future__ import annotations

import itertools
from pathlib import Path

import can
import pytest
from shapely.geometry import Point

from nava3_bt.cli import main
from nava3_bt.drivers.base import Pose2D
from nava3_bt.drivers.realman_can import RealManCanBase
from nava3_bt.drivers.robot_profile import load_profile
from nava3_bt.mapping.map_directory import write_map_directory
from nava3_bt.models.sentence_embeddings import shared_embedder
from nava3_bt.robot_mission import RobotMission, RobotMissionConfig
from nava3_bt.sim_mission import robot_spec
from nava3_bt.sim_stubs.agilex_can_peer import AgileXBasePeer
from nava3_bt.sim_stubs.realtime_sim import RealTimeSim
from nava3_bt.sim_stubs.sim_pointer import SimPointer
from nava3_bt.sim_stubs.simulator import Simulator
from nava3_bt.sim_stubs.world_file import load_world
from nava3_bt.sim_stubs.world_map import build_map

START = Pose2D(8.7, 5.6, 0.0)
_channels = itertools.count()


@pytest.fixture(scope="module")
def office_map(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("office_map")
    write_map_directory(out, build_map(load_world("office")))
    return out


def test_a_mission_from_a_mapdir_through_the_can_driver(office_map: Path) -> None:
    world = load_world("office")
    profile = load_profile("realman-can")
    sim = Simulator(world, start=START, robot=robot_spec(profile))
    realtime = RealTimeSim(step=sim.step).start()
    channel = f"robot-mission-{next(_channels)}"
    peer_bus, host_bus = (can.Bus(interface="virtual", channel=channel) for _ in range(2))
    peer = AgileXBasePeer(bus=peer_bus, base=sim.base, lock=realtime.lock, track_width=0.55)
    base = RealManCanBase(bus=host_bus, limits=profile.limits, track_width=0.55, odom_origin=START)
    try:
        mission = RobotMission(
            RobotMissionConfig(
                map_dir=office_map, robot="realman-can", instruction="I want a cup of coffee"
            ),
            base=base,
            camera=sim.camera,
            pointer=SimPointer(world, sim.geometry, embedder=shared_embedder()),
        )
        result = mission.run()
    finally:
        base.close()
        peer.close()
        realtime.stop()
        peer_bus.shutdown()
        host_bus.shutdown()
    assert result["outcome"] == "success", result
    assert (
        result["target_object"] == "coffee machine" and result["regions_visited"][0] == "Tea Room"
    )
    truth = sim.base.true_pose()
    assert world.solid("coffee_machine").footprint().distance(Point(truth.x, truth.y)) < 1.0
    assert sim.base.command == (0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ([], "the sim pointer needs the simulator"),
        (["--robot", "sim"], "--map runs a real robot"),
        (["--instruction", " "], "the instruction is empty"),
    ],
)
def test_robot_runs_refuse_mistakes_before_any_driver_opens(
    office_map: Path, extra, message, capsys
) -> None:
    args = [
        "run",
        "--map",
        str(office_map),
        "--robot",
        "realman-can",
        "--instruction",
        "coffee",
        *extra,
    ]
    assert main(args) == 2
    assert message in capsys.readouterr().err


def test_a_mapdir_without_regions_needs_the_no_map_variant(tmp_path: Path, capsys) -> None:
    bundle = build_map(load_world("office"))
    bundle.regions = []
    write_map_directory(tmp_path / "bare", bundle)
    assert (
        main(
            [
                "run",
                "--map",
                str(tmp_path / "bare"),
                "--robot",
                "realman-can",
                "--instruction",
                "coffee",
            ]
        )
        == 2
    )
    assert "has no regions" in capsys.readouterr().err
