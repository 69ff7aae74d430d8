"""`nava3 run --map MAPDIR --robot ...`: a real-robot mission from a map directory.

There is no robot here, so the base is the real CAN driver against the simulated AgileX base
on python-can's virtual bus, and the camera and pointer are the simulator's, handed in; the
map, regions, planner, tree, CLI views and recordings are exactly the robot path's."""

from __future__ import annotations

import importlib.util
import json
import shutil
import socket
import subprocess
from pathlib import Path

import cv2
import numpy as np
import pytest
from shapely.geometry import Point

from nava3_bt.cli import build_parser, main
from nava3_bt.cli.run import run_mission
from nava3_bt.drivers.robot_profile import load_profile
from nava3_bt.frames import Pose2D
from nava3_bt.mapping.map_directory import write_map_directory
from nava3_bt.mission.robot import RobotMission, RobotMissionConfig
from nava3_bt.mission.sim import robot_spec
from nava3_bt.models.sentence_embeddings import shared_embedder
from nava3_bt.navigation.grid_planner import GridPlanner
from nava3_bt.navigation.localisation import MAX_TURN_SCALE
from nava3_bt.sim_stubs.peer_robot import PeerRobot
from nava3_bt.sim_stubs.sim_pointer import SimPointer
from nava3_bt.sim_stubs.simulator import Simulator
from nava3_bt.sim_stubs.world_file import load_world
from nava3_bt.sim_stubs.world_map import build_map
from nava3_bt.visualisation.run_recording import read_recording
from nava3_bt.visualisation.run_report import scan_colour
from tests.worker_groups import ON_THE_LOOPBACK_NETWORK, TWO_AT_A_TIME

# Whole missions in wall-clock time, two at a time (scripts/test.sh), on the worker of the
# other loopback-network tests.
pytestmark = [pytest.mark.realtime, ON_THE_LOOPBACK_NETWORK, TWO_AT_A_TIME]

IN_TEA_ROOM = Pose2D(12.0, 7.5, 1.57)  # a short mission (25 s): real time costs test time
GROOT2_PORT = 17781


@pytest.fixture(scope="module")
def office_map(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("office_map")
    write_map_directory(out, build_map(load_world("office")))
    return out


class CanRobot:
    """The real CAN driver against the simulated AgileX base, sim camera and sim pointer."""

    def __init__(self, start: Pose2D) -> None:
        self.world = load_world("office")
        profile = load_profile("realman-can")
        self.sim = Simulator(self.world, start=start, robot=robot_spec(profile))
        self.peer_robot = PeerRobot(
            profile=profile, sim=self.sim, planner=GridPlanner(build_map(self.world).grid)
        )

    def mission(self, config: RobotMissionConfig) -> RobotMission:
        return RobotMission(
            config,
            base=self.peer_robot.base,
            camera=self.sim.camera,
            pointer=SimPointer(self.sim.geometry, embedder=shared_embedder()),
        )

    def close(self) -> None:
        self.peer_robot.close()


def _cli_robot_run(office_map: Path, *flags: str) -> tuple[int, CanRobot]:
    """`nava3 run --map ... --robot realman-can` with `flags`, through the CLI's own views
    and recorders, on the CAN driver against its peer: the exit code, and the robot."""
    robot_flags = ["--map", str(office_map), "--robot", "realman-can"]
    args = build_parser().parse_args(
        ["run", *robot_flags, "--instruction", "I want a cup of coffee", *flags]
    )
    robot = CanRobot(IN_TEA_ROOM)
    try:
        mission = robot.mission(
            RobotMissionConfig(
                map_dir=office_map,
                robot="realman-can",
                instruction=args.instruction,
                seed=args.seed,
            )
        )
        return run_mission(args, mission), robot
    finally:
        robot.close()


def test_a_mapdir_mission_through_the_can_driver_and_every_recorder(
    office_map: Path, tmp_path: Path, capsys
) -> None:
    """One real-time mission (real time costs test time) checks both the robot path from a
    map directory and each recorder on it."""
    record, report_dir, rrd = tmp_path / "run.jsonl", tmp_path / "report", tmp_path / "run.rrd"
    flags = ["--view", "log", "--record", str(record), "--report", str(report_dir), "--json"]
    if shutil.which("rerun") or Path(".venv/bin/rerun").exists():
        flags += ["--rerun", str(rrd)]
    code, robot = _cli_robot_run(office_map, *flags)
    assert code == 0
    truth = robot.sim.base.true_pose()
    assert robot.world.solid("coffee_machine").footprint().distance(Point(truth.x, truth.y)) < 1.0
    assert robot.sim.base.command == (0.0, 0.0, 0.0)
    out = capsys.readouterr().out.splitlines()
    # The log view: a line per leaf step, mission-clock seconds from the mission's start.
    assert any("ReasonGoal" in line and line.startswith("[") for line in out)
    assert any("Approach" in line and "done" in line for line in out)
    result = json.loads(out[-1])  # --json: the report, last
    assert result["success"] and result["robot"] == "realman-can" and not result["simulated"]
    assert result["target_position"] is not None and result["path_length_m"] > 0.5
    assert result["target_object"] == "coffee machine"
    assert result["regions_visited"][0] == "Tea Room"
    # No ground truth on a robot: the report has no such fields.
    assert "navigation_error_m" not in result and "target_instance" not in result
    assert result["simulated"] is False and result["world"] == str(office_map)
    # --record, and nava3 replay of it.
    recording = read_recording(record)
    assert recording.header["world"] == str(office_map)
    assert recording.end["report"]["success"] is True
    poses = [t["pose"] for t in recording.ticks if "pose" in t]
    assert poses[0][:2] == pytest.approx([IN_TEA_ROOM.x, IN_TEA_ROOM.y], abs=0.05)
    # The localiser's state rides along: realman-can's default depth-scan, matching, and
    # the angular scale error as a plain number within its cap (its learning is tested in
    # test_navigation.py; a short mission may learn none).
    navigation = [t["navigation"] for t in recording.ticks if "navigation" in t]
    last = navigation[-1]
    assert last["localiser"] == "depth-scan" and last["matches"] > 0
    assert isinstance(last["turn_scale_error"], float)
    assert abs(last["turn_scale_error"]) <= MAX_TURN_SCALE
    # What live sensing saw: each frame's virtual scan, thinned, and its match.
    sensing = [t["sensing"] for t in recording.ticks if "sensing" in t]
    scans = [s for s in sensing if "scan" in s]
    assert scans and all(len(s["scan"]) <= 60 for s in scans)
    assert any(s.get("match", {}).get("accepted") for s in scans)
    assert main(["replay", str(record), "--keys", "e q"]) == 0
    last = capsys.readouterr().out.rstrip().splitlines()[-1]
    assert last.startswith("end: SUCCESS (perception SIMULATED")
    # --report: the robot's own map and trajectory (no ground-truth goal outline).
    page = (report_dir / "index.html").read_text()
    # The global view draws the accepted matches' scans (exact colour: no antialiasing).
    view = cv2.cvtColor(cv2.imread(str(report_dir / "global_view.png")), cv2.COLOR_BGR2RGB)
    assert np.all(view == scan_colour({"accepted": True}), axis=-1).sum() > 50
    assert "<svg" in page and "<img " in page and "realman-can" in page
    assert "navigation_error_m" not in page
    # --rerun: the file rerun itself accepts.
    if "--rerun" in flags:
        rerun = shutil.which("rerun") or ".venv/bin/rerun"
        verified = subprocess.run([rerun, "rrd", "verify", str(rrd)], capture_output=True)
        assert verified.returncode == 0, verified.stderr[-1000:]
        printed = subprocess.run([rerun, "rrd", "print", str(rrd)], capture_output=True, text=True)
        assert "/world/virtual_scan" in printed.stdout  # rerun's own reader finds the scans
        assert "/navigation/match_quality" in printed.stdout


def test_the_live_view_and_groot2_work_on_the_robot_path(office_map: Path, capsys) -> None:
    flags = ["--view", "live"]
    groot2 = importlib.util.find_spec("behaviortreepy") is not None
    if groot2:
        flags += ["--groot2", str(GROOT2_PORT)]
    assert _cli_robot_run(office_map, *flags)[0] == 0
    out = capsys.readouterr().out
    assert "\x1b[H\x1b[2J" in out and "NavA3" in out and "realman-can" in out
    assert "SUCCESS: 'I want a cup of coffee'" in out
    if groot2:  # the publisher is closed after the run: its ports are free again
        for port in (GROOT2_PORT, GROOT2_PORT + 1):
            with socket.socket() as probe:
                probe.bind(("127.0.0.1", port))


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ([], "the sim pointer needs the simulator"),
        (["--robot", "sim"], "--map runs a real robot"),
        (["--instruction", " "], "the instruction is empty"),
        (["--world", "office"], "--world describes the simulated world"),
        (["--start", "1,2,0"], "--start describes the simulated world"),
        (["--goal", "coffee_machine"], "--goal describes the simulated world"),
        (["--model-latency", "1"], "--model-latency describes the simulated world"),
        (["--rate", "0"], "--rate must be between 1 and 200"),
        (["--rate", "nan"], "--rate must be between 1 and 200"),
        (["--views", "0"], "--views must be between 1 and 72"),
        (["--waypoints-per-region", "0"], "--waypoints-per-region must be between"),
        (["--timeout", "-1"], "--timeout must be a positive number"),
    ],
)
def test_robot_runs_refuse_mistakes_before_any_driver_opens(
    office_map: Path, extra, message, capsys
) -> None:
    # The profile's bus is socketcan can0, which does not exist here: had the driver been
    # opened, the error would be "cannot open the realman-can driver".
    args = ["run", "--map", str(office_map), "--robot", "realman-can"]
    assert main([*args, "--instruction", "coffee", *extra]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1, err


def test_a_mapdir_without_regions_needs_the_no_map_variant(tmp_path: Path, capsys) -> None:
    bundle = build_map(load_world("office"))
    bundle.regions = []
    write_map_directory(tmp_path / "bare", bundle)
    args = ["run", "--map", str(tmp_path / "bare"), "--robot", "realman-can"]
    assert main([*args, "--instruction", "coffee"]) == 2
    assert "has no regions" in capsys.readouterr().err
