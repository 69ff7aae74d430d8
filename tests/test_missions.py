"""Whole missions in the simulated office with the offline models (SIMULATED perception)."""

from __future__ import annotations

import json
import subprocess
import sys

import py_trees
import pytest

from nava3_bt.frames import Pose2D
from nava3_bt.mission.context import MissionSettings
from nava3_bt.mission.sim import SimMission, SimMissionConfig
from nava3_bt.sim_stubs.sim_pointer import SimPointer

CORRIDOR_WEST = Pose2D(3.0, 5.5, 0.0)
CORRIDOR_EAST = Pose2D(20.0, 5.5, 3.14)


@pytest.mark.realtime  # the tick's p99 is timed
@pytest.mark.parametrize(
    ("instruction", "start", "goals", "target_object", "first_region"),
    [
        ("I want a cup of coffee", CORRIDOR_WEST, {"coffee_machine"}, "coffee machine", "Tea Room"),
        (
            "Help me hang out the clothes",
            CORRIDOR_WEST,
            {"clothes_hanger", "drying_rack"},
            "clothes hanger",
            "Balcony",
        ),
        (
            "I want to eat the fruit on the left side of the tea room",
            CORRIDOR_EAST,
            {"apple_tea_left", "orange_tea_left"},
            "fruit",
            "left side of the tea room",
        ),
    ],
)
def test_the_papers_examples_succeed(
    instruction, start, goals, target_object, first_region
) -> None:
    mission = SimMission(SimMissionConfig(world="office", instruction=instruction, start=start))
    report = mission.run()
    assert report.target_object == target_object
    assert report.regions_visited[0] == first_region
    # The instance the robot pointed at is one of the ground-truth goals, and the score
    # (NE to its footprint, line of sight from the camera) is measured against it.
    assert report.target_instance in goals
    assert report.success, report.failure_reason
    assert report.navigation_error_m <= 1.0 and report.line_of_sight
    assert report.tick_p99_ms < 20.0


# Three rooms off a corridor, the meeting room large enough to be searched in two parts:
# every room (part) searched, and each alternative in three, as in the office, in less time.
THREE_ROOMS = """\
name: three rooms
areas:
  - id: tea
    label: Tea Room
    polygon: {min: [0.0, 0.0], max: [5.0, 4.0]}
  - id: meeting
    label: Meeting Room
    polygon: {min: [5.0, 0.0], max: [12.0, 4.0]}
  - id: corridor
    label: Corridor
    polygon: {min: [0.0, 4.0], max: [12.0, 5.6]}
walls:
  - {id: south, from: [0.0, 0.0], to: [12.0, 0.0]}
  - {id: east, from: [12.0, 0.0], to: [12.0, 5.6]}
  - {id: north, from: [12.0, 5.6], to: [0.0, 5.6]}
  - {id: west, from: [0.0, 5.6], to: [0.0, 0.0]}
  - {id: rooms, from: [0.0, 4.0], to: [12.0, 4.0], doors: [{at: 2.5, width: 1.0}, {at: 8.5, width: 1.0}]}
  - {id: between, from: [5.0, 0.0], to: [5.0, 4.0]}
furniture:
  - {id: counter, category: counter, pose: [1.0, 1.0, 0], size: [1.2, 0.6, 0.9], color: white}
  - {id: table, category: table, pose: [8.5, 2.0, 0], size: [1.6, 0.9, 0.75], color: brown}
spawn_areas:
  - {label: corridor, polygon: {min: [0.8, 4.4], max: [11.2, 5.2]}}
"""


def test_an_object_not_in_the_world_fails_after_every_region_is_searched(write_world) -> None:
    settings = MissionSettings(waypoints_per_region=1, views_per_scan=4)
    mission = SimMission(
        SimMissionConfig(
            world=str(write_world(THREE_ROOMS)),
            instruction="I want to take a bath",
            start=Pose2D(1.0, 4.8, 0.0),
            settings=settings,
        )
    )
    report = mission.run()
    assert not report.success and report.outcome == "failure"
    # Every room for the first candidate, then each alternative in its 3 likeliest rooms.
    names = report.candidates
    assert names[0] == "bathtub" and report.target_object == names[-1] and len(names) > 1
    rooms = {a.label for a in mission.world.areas}
    context = mission.context

    def room_of(label: str) -> str:  # a large room is searched through its parts
        region = context.region(label)
        return region.room if region.level == "part" else label

    def parts(room: str) -> int:
        return max(1, sum(r.level == "part" and r.room == room for r in context.regions))

    assert any(r.level == "part" for r in context.regions)  # a room searched in parts
    assert {room_of(label) for label in report.regions_visited} == rooms
    first = report.regions_visited[: sum(parts(room) for room in rooms)]
    assert {room_of(label) for label in first} == rooms  # every room (part) once, first
    searched = len(report.regions_visited)
    assert searched >= len(first) + 3 * (len(names) - 1)
    assert report.failure_reason == (
        f"target not found after exploring {searched} regions for"
        f" {len(names)} candidates ({', '.join(names)})"
    )
    assert mission.sim.base.command == (0.0, 0.0, 0.0) and mission.sim.base.velocity == (
        0.0,
        0.0,
        0.0,
    )


class EStopAfter(py_trees.visitors.VisitorBase):
    """Presses the e-stop once the robot has driven a while."""

    def __init__(self, mission: SimMission, seconds: float) -> None:
        super().__init__(full=False)
        self.mission, self.seconds, self.pressed_at = mission, seconds, None

    def finalise(self) -> None:
        if self.pressed_at is None and self.mission.sim.clock.now() >= self.seconds:
            self.mission.sim.base.press_estop()
            self.pressed_at = self.mission.sim.clock.now()


def test_estop_mid_run_leaves_the_base_stopped() -> None:
    mission = SimMission(
        SimMissionConfig(world="office", instruction="I want a cup of coffee", start=CORRIDOR_WEST)
    )
    estop = EStopAfter(mission, seconds=5.0)
    report = mission.run(visitors=[estop])
    assert estop.pressed_at is not None
    assert not report.success and report.failure_reason == "e-stop"
    assert mission.sim.base.velocity == (0.0, 0.0, 0.0)
    assert report.mission_time_s <= estop.pressed_at + 0.2  # pre-empted at once


class GarbageFirst(SimPointer):
    """Sim perception that first answers with text no parser can read."""

    def __init__(self, *args, garbage: int, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.garbage = garbage

    def point(self, frame, query):
        if self.garbage > 0:
            self.garbage -= 1
            return "Sure! The coffee machine is the black box on the counter."
        return super().point(frame, query)


def test_garbage_from_the_pointer_is_retried_then_the_next_view_is_tried() -> None:
    mission = SimMission(
        SimMissionConfig(world="office", instruction="I want a cup of coffee", start=CORRIDOR_WEST)
    )
    mission.context.pointer = GarbageFirst(mission.sim.geometry, garbage=4)
    report = mission.run()
    assert report.success, report.failure_reason
    points = [r for r in mission.models.records if r.method == "point"]
    assert [r.reply.startswith("Sure!") for r in points[:4]] == [True] * 4
    assert report.target_instance == "coffee_machine"


def test_runs_are_deterministic_for_a_seed() -> None:
    first = SimMission(SimMissionConfig(world="office", instruction="I am thirsty", seed=5)).run()
    second = SimMission(SimMissionConfig(world="office", instruction="I am thirsty", seed=5)).run()
    # Sim time stands still while workers think, so the trajectory does not depend on them.
    assert first.start == second.start and first.final_pose == second.final_pose
    assert (
        first.path_length_m == second.path_length_m
        and first.mission_time_s == second.mission_time_s
    )


def _nava3(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "nava3_bt.cli", *args], capture_output=True, text=True, timeout=300
    )


def test_nava3_run_json_contract() -> None:
    result = _nava3("run", "--world", "office", "--instruction", "I want a cup of coffee", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout.strip().splitlines()[-1])
    for key in (
        "success",
        "navigation_error_m",
        "line_of_sight",
        "target_object",
        "target_instance",
        "regions_visited",
        "path_length_m",
        "ticks",
        "tick_p50_ms",
        "tick_p99_ms",
        "tick_max_ms",
        "wall_time_s",
        "failure_reason",
    ):
        assert key in report, key
    assert report["success"] is True and report["target_instance"] == "coffee_machine"
    assert "SIMULATED" in report["perception"]


def test_nava3_run_exits_1_when_the_mission_fails() -> None:
    result = _nava3("run", "--instruction", "I want to take a bath", "--timeout", "30", "--json")
    assert result.returncode == 1
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["target_object"] == "bathtub"
    assert report["failure_reason"] == "mission timeout after 30 s"


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--instruction", "  "], "the instruction is empty"),
        (["--instruction", "coffee", "--world", "atlantis"], "unknown world 'atlantis'"),
        (["--instruction", "coffee", "--start", "1,2"], "expected X,Y,YAW"),
        (["--instruction", "coffee", "--start", "100,100,0"], "is not free space"),
        (
            ["--instruction", "coffee", "--goal", "unicorn"],
            "goal instance 'unicorn' is not in world",
        ),
    ],
)
def test_nava3_run_bad_input_exits_2_with_one_line(args: list[str], expected: str) -> None:
    result = _nava3("run", *args)
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert expected in result.stderr
    assert len([line for line in result.stderr.splitlines() if line.startswith("nava3")]) == 1
