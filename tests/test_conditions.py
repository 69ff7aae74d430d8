"""Real-world conditions in simulation: each parameter has an observable effect with the seed
fixed, `ideal` is today's simulator, and bad condition files are one line naming file:line."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from nava3_bt.cli import main
from nava3_bt.frames import Pose2D
from nava3_bt.mapping.grid import FREE
from nava3_bt.mission.sim import SimMission, SimMissionConfig
from nava3_bt.sim_stubs.conditions import (
    IDEAL,
    ConditionsError,
    PeopleCondition,
    Span,
    builtin_condition_names,
    load_conditions,
)
from nava3_bt.sim_stubs.kinematic_base import OdometryDrift
from nava3_bt.sim_stubs.people import Crowd
from nava3_bt.sim_stubs.simulator import Simulator
from nava3_bt.sim_stubs.world_file import load_world
from nava3_bt.sim_stubs.world_map import build_map
from tests.worker_groups import TWO_AT_A_TIME

CORRIDOR = Pose2D(8.7, 5.6, 0.0)  # south of the tea room door, facing +x along the corridor


@pytest.fixture(scope="module")
def office():
    world = load_world("office")
    return world, build_map(world)


def test_builtins_load_and_realistic_is_what_the_docs_say() -> None:
    assert builtin_condition_names() == ["harsh", "ideal", "realistic", "realistic-navigation"]
    ideal = load_conditions("ideal")
    assert (ideal.odometry, ideal.stale_map, ideal.people, ideal.perception, ideal.depth) == (
        IDEAL.odometry,
        IDEAL.stale_map,
        IDEAL.people,
        IDEAL.perception,
        IDEAL.depth,
    )
    realistic = load_conditions("realistic")
    assert realistic.odometry.linear_scale_sigma == 0.02
    assert (realistic.stale_map.obstacles.low, realistic.stale_map.obstacles.high) == (6, 10)
    assert realistic.people.count == 2 and realistic.perception.max_detection == 0.71
    harsh = load_conditions("harsh")
    assert harsh.odometry.linear_scale_sigma == 2 * realistic.odometry.linear_scale_sigma
    assert harsh.people.count == 2 * realistic.people.count
    navigation = load_conditions("realistic-navigation")
    assert navigation.perception == IDEAL.perception and navigation.depth == IDEAL.depth
    assert navigation.stale_map.obstacles == realistic.stale_map.obstacles


def _driven(drift: OdometryDrift, metres: float, office) -> Simulator:
    world, _ = office
    sim = Simulator(world, start=CORRIDOR, drift=drift)
    steps = int(metres / 0.5 / 0.05)
    for _ in range(steps):
        sim.base.set_velocity(0.5, 0.0)
        sim.step(0.05)
    return sim


def test_odometry_scale_error_moves_the_estimate_by_the_drawn_scale(office) -> None:
    drift = OdometryDrift(
        linear_scale_sigma=0.02, angular_scale_sigma=0.0, yaw_rate_noise=0.0, seed=3
    )
    sim = _driven(drift, 4.0, office)
    travelled = sim.base.distance_travelled
    error = sim.base.pose().distance_to(sim.base.true_pose())
    scale = sim.base._scale[0]  # the per-episode draw
    assert travelled > 3.5
    assert error == pytest.approx(abs(scale - 1.0) * travelled, rel=0.05, abs=0.002)
    assert error > 0.001  # an error of the order sigma * distance, not zero


def test_slips_make_odometry_count_motion_that_did_not_happen(office) -> None:
    plain = OdometryDrift(linear_scale_sigma=0.0, angular_scale_sigma=0.0, yaw_rate_noise=0.0)
    slipping = OdometryDrift(
        linear_scale_sigma=0.0,
        angular_scale_sigma=0.0,
        yaw_rate_noise=0.0,
        slips_per_minute=30.0,
        slip_distance=(0.1, 0.1),
    )
    assert _driven(plain, 4.0, office).base.pose().distance_to(
        _driven(plain, 4.0, office).base.true_pose()
    ) == pytest.approx(0.0, abs=1e-9)
    sim = _driven(slipping, 4.0, office)  # 8 s of driving: about 4 slips of 0.1 m
    ahead = sim.base.pose().x - sim.base.true_pose().x
    assert 0.15 <= ahead <= 0.9 and round(ahead / 0.1, 6) == round(ahead / 0.1)


def test_an_unmapped_obstacle_is_in_depth_and_collisions_but_not_in_the_map(office) -> None:
    mission = SimMission(
        SimMissionConfig(
            world="office",
            instruction="I want a cup of coffee",
            start=CORRIDOR,
            goal="coffee_machine",
            conditions=load_conditions("realistic-navigation"),
        )
    )
    assert mission.stale is not None and 6 <= len(mission.stale.unmapped) <= 10
    grid = mission.map.grid  # the robot's map: the nominal world's
    for box in mission.stale.unmapped:
        x, y = box.box.x, box.box.y
        assert grid.value_at(x, y) == FREE  # not in the robot's map
        assert mission.sim.base.clearance_at(x, y) == 0.0  # but solid to the base
    # Seen in depth: a view from 1.2 m away, facing the obstacle.
    box = mission.stale.unmapped[0]
    pose = _facing(mission, box.box.x, box.box.y, 1.2)
    mission.sim.base._true = pose  # place the robot (simulation-only test access)
    frame = mission.sim.camera.capture()
    index = mission.sim.geometry.index_of_id[box.id]
    rows, cols = np.nonzero(frame.instance_ids == index)
    assert rows.size > 200
    depth = float(np.nanmedian(frame.depth[rows, cols]))
    assert 0.5 < depth < 1.3


def _facing(mission: SimMission, x: float, y: float, distance: float) -> Pose2D:
    """A free pose `distance` from (x, y), facing it."""
    for k in range(36):
        angle = 2 * math.pi * k / 36
        px, py = x + distance * math.cos(angle), y + distance * math.sin(angle)
        if mission.sim.base.clearance_at(px, py) > 0.4:
            return Pose2D(px, py, math.atan2(y - py, x - px))
    raise AssertionError("no free pose around the obstacle")


def test_a_person_walks_is_rendered_and_blocks_the_base(office) -> None:
    world, world_map = office
    crowd = Crowd(
        planner_grid=world_map.grid,
        condition=PeopleCondition(count=1, speed=Span(1.0, 1.0), pause=Span(0.0, 0.0)),
        rng=np.random.default_rng(4),
    )
    sim = Simulator(world, start=CORRIDOR, crowd=crowd)
    person = crowd.people[0]
    walked, last = 0.0, (person.x, person.y)
    for _ in range(40):
        sim.step(0.05)
        walked += math.dist(last, (person.x, person.y))
        last = (person.x, person.y)
    # 2 s at 1 m/s along its path; a corner or a new leg costs it part of a step.
    assert 1.4 <= walked <= 2.0 + 1e-6
    # Stand the robot 1.5 m from the person, facing them: the camera sees a person.
    person.pause_left, person.path = 100.0, []
    angle = 0.0
    for k in range(36):
        angle = 2 * math.pi * k / 36
        px, py = person.x + 1.5 * math.cos(angle), person.y + 1.5 * math.sin(angle)
        if world_map.grid.clearance_at(px, py) > 0.4:
            break
    sim.base._true = Pose2D(px, py, math.atan2(person.y - py, person.x - px))
    frame = sim.camera.capture()
    seen = frame.instance_ids == sim.geometry.person_indices[0]
    assert seen.sum() > 1000
    assert float(np.nanmedian(frame.depth[seen])) == pytest.approx(1.5 - person.radius, abs=0.25)
    assert sim.geometry.instance(sim.geometry.person_indices[0]).category == "person"
    # Driving at the person stops at contact: a counted contact.
    for _ in range(100):
        sim.base.set_velocity(0.5, 0.0)
        sim.step(0.05)
    assert sim.base.contacts == 1 and sim.base.health().collided
    true = sim.base.true_pose()
    assert math.hypot(true.x - person.x, true.y - person.y) >= person.radius + 0.3 - 0.03


def _run_json(*extra: str) -> int:
    code = main(
        [
            "run",
            "--instruction",
            "I want a cup of coffee",
            "--start",
            "9.5,5.6,90",
            "--json",
            *extra,
        ]
    )
    assert code in (0, 1)
    return code


def test_ideal_equals_no_conditions(capsys) -> None:
    reports = []
    for extra in ([], ["--conditions", "ideal"]):
        _run_json(*extra)
        report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
        for timing in ("wall_time_s", "tick_p50_ms", "tick_p99_ms", "tick_max_ms"):
            report.pop(timing)
        reports.append(report)
    assert reports[0] == reports[1]
    assert reports[0]["conditions"] == "ideal" and reports[0]["contacts"] == 0


@TWO_AT_A_TIME
@pytest.mark.realtime
def test_a_slow_model_changes_nothing_under_realistic_conditions() -> None:
    """How long a model call takes on this machine must not change the episode: under
    conditions the depth frames, the layer and the localiser run beside the tree, and a
    tree that ticked on while a model thought let them act in a machine-dependent number
    of ticks (the first episode of a bench worker, which loads the models, differed)."""
    reports = []
    for latency in (0.0, 0.25):
        config = SimMissionConfig(
            world="office",
            instruction="I want a cup of coffee",
            start=Pose2D(8.7, 5.6, 0.0),
            seed=3,
            goal="coffee_machine",
            conditions=load_conditions("realistic-navigation"),
            model_latency=latency,
        )
        reports.append(SimMission(config).run())
    first, second = reports
    assert first.ticks == second.ticks
    assert first.final_pose == second.final_pose
    assert first.path_length_m == second.path_length_m
    assert first.mission_time_s == second.mission_time_s
    assert first.pose_error_p95_m == second.pose_error_p95_m


CONDITIONS_OK = """\
name: mine
odometry: {linear_scale_sigma: 0.01}
stale_map:
  obstacles: [1, 2]
"""


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (("odometry: {linear_scale_sigma: 0.01}", "odometry: {linear_scal_sigma: 0.01}"),
         ":2: odometry.linear_scal_sigma: unknown key"),
        (("linear_scale_sigma: 0.01", "linear_scale_sigma: -0.01"),
         ":2: odometry.linear_scale_sigma: must be >= 0"),
        (("obstacles: [1, 2]", "obstacles: [3, 2]"),
         ":4: stale_map.obstacles: the range is upside down"),
        (("name: mine", "name: mine\nperception: {false_positive_rate: 1.5}"),
         ":2: perception.false_positive_rate: a rate is between 0 and 1"),
        (("name: mine", "nme: mine"), ":1: nme: unknown key 'nme' (did you mean 'name'?)"),
    ],
)  # fmt: skip
def test_bad_condition_files_are_one_line_naming_file_line_key(
    tmp_path: Path, change, message, capsys
) -> None:
    path = tmp_path / "mine.yaml"
    path.write_text(CONDITIONS_OK.replace(*change))
    with pytest.raises(ConditionsError) as error:
        load_conditions(str(path))
    assert str(error.value).startswith(str(path)) and message in str(error.value), error.value
    assert main(["run", "--instruction", "coffee", "--conditions", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1


def test_more_obstacles_than_the_free_floor_holds_is_refused_before_the_run(
    tmp_path: Path, capsys
) -> None:
    path = tmp_path / "crowded.yaml"
    path.write_text("name: crowded\nstale_map:\n  obstacles: [150, 200]\n  obstacle_size: 2.0\n")
    assert main(["run", "--instruction", "coffee", "--conditions", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert f"{path}:3: stale_map.obstacles: the free floor of office" in err
    assert len(err.splitlines()) == 1


def test_unknown_conditions_name_lists_the_builtins(capsys) -> None:
    assert main(["run", "--instruction", "coffee", "--conditions", "sunny"]) == 2
    assert "harsh, ideal, realistic, realistic-navigation" in capsys.readouterr().err
