"""`nava3 run --map MAPDIR --robot ...`: a real-robot mission from a map directory.

There is no robot here, so the drivers are the real CAN driver against the simulated AgileX
base and the simulator's camera, handed in; the map, regions, planner and tree come from the
MAPDIR exactly as on a robot."""

from __future__ import annotations

from pathlib import Path

import pytest
from shapely.geometry import Point

from nava3_bt.cli import main
from nava3_bt.drivers.base import Pose2D
from nava3_bt.drivers.robot_profile import load_profile
from nava3_bt.mapping.map_directory import write_map_directory
from nava3_bt.models.sentence_embeddings import shared_embedder
from nava3_bt.planning import GridPlanner
from nava3_bt.robot_mission import RobotMission, RobotMissionConfig
from nava3_bt.sim_mission import robot_spec
from nava3_bt.sim_stubs.peer_robot import PeerRobot
from nava3_bt.sim_stubs.sim_pointer import SimPointer
from nava3_bt.sim_stubs.simulator import Simulator
from nava3_bt.sim_stubs.world_file import load_world
from nava3_bt.sim_stubs.world_map import build_map

START = Pose2D(8.7, 5.6, 0.0)


@pytest.fixture(scope="module")
def office_map(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("office_map")
    write_map_directory(out, build_map(load_world("office")))
    return out


def test_a_mission_from_a_mapdir_through_the_can_driver(office_map: Path) -> None:
    world = load_world("office")
    profile = load_profile("realman-can")
    sim = Simulator(world, start=START, robot=robot_spec(profile))
    # The real CAN driver against the simulated AgileX base, as `nava3 run --robot` sets up.
    peer_robot = PeerRobot(profile=profile, sim=sim, planner=GridPlanner(build_map(world).grid))
    try:
        mission = RobotMission(
            RobotMissionConfig(
                map_dir=office_map, robot="realman-can", instruction="I want a cup of coffee"
            ),
            base=peer_robot.base,
            camera=sim.camera,
            pointer=SimPointer(world, sim.geometry, embedder=shared_embedder()),
        )
        result = mission.run()
    finally:
        peer_robot.close()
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
