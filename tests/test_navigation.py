"""Localisation against the map and the live obstacle layer, tested where they would fail:
an unmapped box on the planned path, a person crossing, a drifted start, a featureless
corridor, and the real CAN driver avoiding an unmapped box in real time."""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from pathlib import Path

import numpy as np
import py_trees
import pytest
from scipy import ndimage
from shapely.geometry import Point

from nava3_bt import blackboard
from nava3_bt.behaviours.approach import Approach
from nava3_bt.behaviours.go_to_waypoint import GoToWaypoint
from nava3_bt.cli import main
from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.frames import CameraIntrinsics, Pose2D, wrap_angle
from nava3_bt.mapping.grid import OCCUPIED, GridFrame, OccupancyGrid
from nava3_bt.mission.context import MissionContext, MissionSettings
from nava3_bt.mission.sim import SimMission, SimMissionConfig
from nava3_bt.models.interfaces import RegionOption
from nava3_bt.navigation.depth_points import depth_points
from nava3_bt.navigation.drive import PathDrive
from nava3_bt.navigation.grid_planner import GridPlanner, PlannerSettings
from nava3_bt.navigation.live_sensing import LiveSensing, _to_base
from nava3_bt.navigation.localisation import (
    LOST_FIT,
    DepthScanLocaliser,
    DistanceField,
    LocalisedBase,
    Match,
    OdometryLocaliser,
    match_scan,
)
from nava3_bt.navigation.obstacle_layer import (
    DOUBT_SECONDS,
    UNMAPPED_MARGIN,
    LayerSettings,
    ObstacleLayer,
)
from nava3_bt.navigation.pure_pursuit import PurePursuit
from nava3_bt.sim_stubs.conditions import PeopleCondition, Span, load_conditions
from nava3_bt.sim_stubs.people import Crowd, Person
from nava3_bt.sim_stubs.simulator import RobotSpec, Simulator
from nava3_bt.sim_stubs.world import Box, Solid
from nava3_bt.sim_stubs.world_file import load_world_file
from nava3_bt.sim_stubs.world_map import build_map
from nava3_bt.workers import WorkerPool
from tests.worker_groups import TWO_AT_A_TIME

Status = py_trees.common.Status

HALL = """\
name: hall
areas:
  - id: hall
    label: Hall
    polygon: {min: [0.0, 0.0], max: [10.0, 4.0]}
walls:
  - {id: south, from: [0.0, 0.0], to: [10.0, 0.0]}
  - {id: east, from: [10.0, 0.0], to: [10.0, 4.0]}
  - {id: north, from: [10.0, 4.0], to: [0.0, 4.0]}
  - {id: west, from: [0.0, 4.0], to: [0.0, 0.0]}
furniture:
  - {id: cabinet, category: cabinet, pose: [5.0, 3.6, 0], size: [1.2, 0.5, 1.0], color: brown}
  - {id: shelf, category: shelf, pose: [8.0, 0.4, 0], size: [1.0, 0.5, 1.5], color: wood}
  - {id: sofa, category: sofa, pose: [2.0, 3.5, 0], size: [1.6, 0.8, 0.8], color: blue}
"""

CORRIDOR = """\
name: corridor
areas:
  - id: corridor
    label: Corridor
    polygon: {min: [0.0, 0.0], max: [24.0, 2.0]}
walls:
  - {id: south, from: [0.0, 0.0], to: [24.0, 0.0]}
  - {id: east, from: [24.0, 0.0], to: [24.0, 2.0]}
  - {id: north, from: [24.0, 2.0], to: [0.0, 2.0]}
  - {id: west, from: [0.0, 2.0], to: [0.0, 0.0]}
"""


@pytest.fixture
def hall(write_world):
    return load_world_file(write_world(HALL))


class Rig:
    """A lock-step simulator, the executive's navigation pieces, and a step loop."""

    def __init__(self, world, truth_world=None, start=None, crowd=None):
        start = start or Pose2D(1.0, 2.0, 0.0)
        self.map = build_map(world)
        self.sim = Simulator(
            truth_world or world, start=start, robot=RobotSpec(radius=0.3), crowd=crowd
        )
        self.compute = WorkerPool(name="compute")
        self.base = LocalisedBase(self.sim.base, OdometryLocaliser())
        self.layer = ObstacleLayer(self.map.grid, LayerSettings(band=(0.08, 1.2)))
        self.sensing = LiveSensing(
            base=self.base, camera=self.sim.camera, compute=self.compute,
            clock=self.sim.clock, layer=self.layer,
        )  # fmt: skip
        self.drive = PathDrive(
            base=self.base,
            planner=GridPlanner(self.map.grid, PlannerSettings(robot_radius=0.3)),
            compute=self.compute,
            clock=self.sim.clock,
            max_replans=3,
            layer=self.layer,
            robot_radius=0.3,
            limits=self.sim.base.limits,
        )
        self.messages: list[str] = []

    def context(self) -> MissionContext:
        """A mission context over this rig's navigation pieces, for ticking one leaf."""
        settings = MissionSettings()
        return MissionContext(
            base=self.base, camera=self.sim.camera, reasoner=None, pointer=None,
            models=WorkerPool(name="models"), compute=self.compute, clock=self.sim.clock,
            grid=self.map.grid, planner=self.drive.planner, regions=[], global_view=None,
            settings=settings, layer=self.layer, robot_radius=0.3,
        )  # fmt: skip

    def tick(self, leaf, seconds: float) -> list[str]:
        """Tick `leaf` as the runner would (sensing after each tick, sim step between)."""
        tree = py_trees.trees.BehaviourTree(root=leaf)
        messages: list[str] = []
        for _ in range(int(seconds / 0.05)):
            tree.tick()
            messages.append(leaf.feedback_message)
            self.compute.end_tick()
            self.sensing.on_tick(0)
            self.compute.wait_idle()
            if leaf.status != Status.RUNNING:
                break
            self.sim.step(0.05)
        self.compute.shutdown()
        return messages

    def go(self, goal: tuple[float, float], seconds: float, watch=None) -> Status:
        self.drive.start(goal)
        status = self.drive_for(seconds, watch)
        self.compute.shutdown()
        return status

    def drive_for(self, seconds: float, watch=None, until: str | None = None) -> Status:
        """Poll the drive as the tick would, until it ends, `seconds` pass or it reports
        `until`."""
        status = Status.RUNNING
        for _ in range(int(seconds / 0.05)):
            outcome = self.drive.poll()  # the tick
            self.messages.append(outcome.reason)
            self.compute.end_tick()  # as the runner does after every tick
            self.sensing.on_tick(0)
            if watch is not None:
                watch()
            self.compute.wait_idle()
            status = outcome.status
            if status != Status.RUNNING or outcome.reason == until:
                break
            self.sim.step(0.05)
        return status


def _with_box(
    world,
    x: float,
    y: float,
    side: float = 0.5,
    height: float = 0.6,
    size: tuple[float, float, float] | None = None,
):
    """The world with a box the map lacks at (x, y): a cube of `side` by `height`, or `size`."""
    box = Solid(
        id="unmapped/box1",
        category="cardboard box",
        kind="furniture",
        box=Box(x, y, 0.0, 0.0, size or (side, side, height)),
        color=(0.62, 0.46, 0.30),
    )
    return dataclasses.replace(world, solids=(*world.solids, box)), box


def _gaps_to(rig: Rig, solid: Solid):
    """A list, and a watch that appends to it at every step the gap (m) between the true
    footprint and `solid`."""
    footprint = solid.footprint()
    gaps: list[float] = []

    def watch() -> None:
        pose = rig.sim.base.true_pose()
        gaps.append(footprint.distance(Point(pose.x, pose.y)) - 0.3)

    return gaps, watch


def test_an_unmapped_box_on_the_planned_path_is_seen_stopped_for_and_driven_around(hall) -> None:
    truth, box = _with_box(hall, 5.0, 2.0)
    rig = Rig(hall, truth)
    gaps, watch = _gaps_to(rig, box)
    status = rig.go((9.0, 2.0), 90.0, watch)
    assert status == Status.SUCCESS, rig.messages[-5:]
    assert rig.sim.base.contacts == 0
    stopped = [g for g, m in zip(gaps, rig.messages, strict=True) if m.startswith("obstacle ahead")]
    assert stopped, "it never stopped for the box"
    assert min(stopped) >= 0.2  # it stopped at least 0.2 m before the box...
    assert min(gaps) > 0.05  # ...and passed it without touching
    assert any("planning around it" in m for m in rig.messages)
    # A box is no person to wait for: one edge cell of its floor, seen from afar, once made
    # it one (15 s of waiting at every unmapped box).
    assert not any(m.startswith("someone") for m in rig.messages)


@pytest.mark.parametrize("look", [True, False])
def test_the_robot_looks_before_it_turns_into_space_it_has_not_seen(
    hall, look, monkeypatch
) -> None:
    """Beside the robot at the start, out of the camera's view, stands something the map
    lacks; the way to the goal turns towards it. Driving off at once touches it; looking
    first sees it and goes round."""
    if not look:
        monkeypatch.setattr("nava3_bt.navigation.drive.LOOK_SECONDS", math.inf)
    start = Pose2D(1.0, 2.0, 0.0)
    bearing = math.radians(-60.0)
    truth, _box = _with_box(
        hall, 1.0 + 0.62 * math.cos(bearing), 2.0 + 0.62 * math.sin(bearing), 0.3
    )
    rig = Rig(hall, truth, start=start)
    status = rig.go((3.0, 0.8), 60.0)
    if look:
        assert status == Status.SUCCESS, rig.messages[-5:]
        assert rig.sim.base.contacts == 0
        assert "looking where it is about to drive" in rig.messages
    else:  # the same drive without looking: the test can tell
        assert rig.sim.base.contacts > 0


@pytest.mark.parametrize("gave_up_here", [False, True])
def test_space_a_look_could_not_show_is_trusted_there_and_nowhere_else(hall, gave_up_here) -> None:
    """A look that gives up trusts the unseen space within the reach it checked from where
    it gave up, not all unseen space: the robot that gave up elsewhere still looks before
    it turns into the box beside it (trusting everything for 10 s, a robot drove 5 m on
    past a low box it had never seen and turned into it: mrb-03 start 4,
    realistic-navigation). Given up here, it trusts the space and touches the box (the
    test can tell)."""
    start = Pose2D(1.0, 2.0, 0.0)
    bearing = math.radians(-60.0)
    truth, _box = _with_box(
        hall, 1.0 + 0.62 * math.cos(bearing), 2.0 + 0.62 * math.sin(bearing), 0.3
    )
    rig = Rig(hall, truth, start=start)
    rig.drive.start((3.0, 0.8))
    # What a look given up on here, or at the far end of the hall, left trusted (simulation
    # only).
    rig.drive._trusted_disc = (1.0, 2.0, 2.0) if gave_up_here else (8.0, 3.0, 1.0)
    rig.drive._trusted_until = math.inf
    status = rig.drive_for(60.0)
    rig.compute.shutdown()
    if gave_up_here:
        assert rig.sim.base.contacts > 0
    else:
        assert status == Status.SUCCESS, rig.messages[-5:]
        assert rig.sim.base.contacts == 0
        assert "looking where it is about to drive" in rig.messages


def test_a_drive_cancelled_mid_look_looks_anew_when_it_starts_again(hall) -> None:
    """A leaf halted while the robot looked round (a retry, a pre-empting guard) starts its
    next drive with nothing remembered: it does not give up looking at once and drive
    into space it never saw."""
    start = Pose2D(1.0, 2.0, 0.0)
    bearing = math.radians(-60.0)
    truth, _box = _with_box(
        hall, 1.0 + 0.62 * math.cos(bearing), 2.0 + 0.62 * math.sin(bearing), 0.3
    )
    rig = Rig(hall, truth, start=start)
    looking = "looking where it is about to drive"
    rig.drive.start((3.0, 0.8))
    rig.drive_for(10.0, until=looking)
    assert rig.messages[-1] == looking
    rig.drive.cancel()
    rig.sim.step(5.0)  # longer than the drive's patience with looking
    rig.messages.clear()
    rig.drive.start((3.0, 0.8))
    status = rig.drive_for(60.0)
    rig.compute.shutdown()
    assert status == Status.SUCCESS, rig.messages[-5:]
    assert rig.sim.base.contacts == 0
    assert not any(m.startswith("could not look") for m in rig.messages[:40])


def test_the_base_brakes_while_a_new_path_is_planned(hall) -> None:
    """A new goal (or a replan) takes the path away until the planner answers: with no path,
    nothing checks the way ahead, so the base must not drive on its last command."""
    rig = Rig(hall)
    rig.drive.start((9.0, 2.0))
    for _ in range(160):  # a look round at the start, then up to speed
        rig.drive.poll()
        rig.compute.end_tick()
        rig.sensing.on_tick(0)
        rig.compute.wait_idle()
        rig.sim.step(0.05)
    assert rig.sim.base.velocity[0] > 0.3
    rig.drive.start((1.0, 1.0))  # the planner's answer comes on a later tick
    assert rig.sim.base.command == (0.0, 0.0, 0.0)
    rig.compute.shutdown()


def test_an_approach_blocked_by_an_unmapped_box_is_made_from_another_side(hall) -> None:
    """The nearest stand-off pose in front of the cabinet has a box on it, too wide for a
    plan to end beside it (a 0.45 m one leaves a stand-off 0.35 m from its marks, which the
    last plan the drive tries reaches): the drive gives up on that side, and the approach
    comes at the target from another."""
    target = (5.0, 3.25)  # on the cabinet's front
    rig = Rig(hall)
    context = rig.context()
    probe = Approach(name="probe", context=context)
    first = probe._standoffs(target, (1.0, 2.0), rig.drive.planner, probe._tiers())[0]
    truth, box = _with_box(hall, *first, side=0.7)
    rig = Rig(hall, truth)
    context = rig.context()
    py_trees.tests.clear_blackboard()
    state = blackboard.reset_mission_state("reach the cabinet")
    state.target_position = target
    leaf = Approach(name="Approach", context=context)
    messages = rig.tick(leaf, 240.0)
    assert leaf.status == Status.SUCCESS, messages[-5:]
    assert rig.sim.base.contacts == 0
    assert any("trying from another side" in m for m in messages)
    pose = rig.sim.base.true_pose()
    cabinet = hall.solid("cabinet").footprint()
    assert cabinet.distance(Point(pose.x, pose.y)) <= 1.0  # the success criterion
    assert box.footprint().distance(Point(pose.x, pose.y)) > 0.3
    py_trees.tests.clear_blackboard()


def test_a_target_deep_in_furniture_is_approached_as_close_as_the_map_allows(hall) -> None:
    """A point pointed at the back of the cabinet has no free cell within the success
    radius: the robot goes to the closest reachable one rather than giving the target up."""
    target = (5.0, 3.95)  # the back of the cabinet, at the wall
    rig = Rig(hall)
    py_trees.tests.clear_blackboard()
    state = blackboard.reset_mission_state("reach the cabinet")
    state.target_position = target
    leaf = Approach(name="Approach", context=rig.context())
    messages = rig.tick(leaf, 120.0)
    assert leaf.status == Status.SUCCESS, messages[-5:]
    pose = rig.sim.base.true_pose()
    assert hall.solid("cabinet").footprint().distance(Point(pose.x, pose.y)) <= 1.0
    py_trees.tests.clear_blackboard()


def _scripted_crowd(
    world, person: Person, *, pause: float = 0.0, legs=(), speed: float | None = None
) -> Crowd:
    """A crowd of one `person` who walks their path, pauses `pause` s at its end, then walks
    each of `legs` in turn (at `speed`, if given) and stays where the last one ends."""
    crowd = Crowd(
        planner_grid=build_map(world).grid,
        condition=PeopleCondition(
            count=0, speed=Span(person.speed, person.speed), pause=Span(pause, pause)
        ),
        rng=np.random.default_rng(0),
    )
    crowd.people.append(person)
    remaining = [list(leg) for leg in reversed(legs)]

    def new_leg(p: Person) -> None:
        if remaining:
            p.path = remaining.pop()
            p.speed = p.speed if speed is None else speed
        else:
            p.pause_left = 1e9  # stays there

    crowd._new_leg = new_leg
    return crowd


def test_a_person_the_robot_stands_in_the_way_of_walks_round_it_after_a_moment(hall) -> None:
    """A simulated person whose way the robot blocks waits a moment, then walks round it,
    keeping their personal space, to where they were going. Before, they planned their next
    leg on the floor as if the robot were not there: one in a door the robot stood before
    went on picking legs out through it, and the two waited for each other for 40 s
    (mra-06, realistic-navigation)."""
    from nava3_bt.sim_stubs.people import WAIT_MARGIN

    goal = (7.0, 2.0)
    person = Person(x=1.5, y=2.0, radius=0.225, height=1.7, speed=0.8, path=[goal])
    crowd = Crowd(
        planner_grid=build_map(hall).grid,
        condition=PeopleCondition(count=0, speed=Span(0.8, 0.8), pause=Span(1e9, 1e9)),
        rng=np.random.default_rng(0),
    )
    crowd.people.append(person)
    crowd._free_point = lambda keep_away, near=None: goal  # every new leg to the same place
    robot = Pose2D(4.0, 2.0, 0.0)  # standing on the person's way, in the middle of the hall
    closest = math.inf
    for _ in range(int(30.0 / 0.05)):
        assert not crowd.step(0.05, robot, 0.3)
        closest = min(closest, math.hypot(person.x - robot.x, person.y - robot.y))
    assert math.dist((person.x, person.y), goal) < 0.1, (person.x, person.y)
    assert closest - person.radius - 0.3 >= WAIT_MARGIN - 0.01  # their personal space kept


ROOM_AND_DOOR = """\
name: room_and_door
areas:
  - id: room
    label: Room
    polygon: {min: [0.0, 0.0], max: [4.0, 4.0]}
  - id: corridor
    label: Corridor
    polygon: {min: [4.0, 0.0], max: [8.0, 4.0]}
walls:
  - {id: south, from: [0.0, 0.0], to: [8.0, 0.0]}
  - {id: east, from: [8.0, 0.0], to: [8.0, 4.0]}
  - {id: north, from: [8.0, 4.0], to: [0.0, 4.0]}
  - {id: west, from: [0.0, 4.0], to: [0.0, 0.0]}
  - {id: door_south, from: [4.0, 0.0], to: [4.0, 1.5]}
  - {id: door_north, from: [4.0, 2.5], to: [4.0, 4.0]}
"""


def test_a_person_the_robot_boxes_in_steps_aside_out_of_its_way(write_world) -> None:
    """A simulated person in a room whose door the robot stands in, every leg of theirs
    leading out through it, steps aside into the room after a moment, out of the robot's
    way. Before, they stood in the door, the robot waited for them, and after 30 s it gave
    the room up (mrb-02, realistic-navigation)."""
    from nava3_bt.sim_stubs.people import STEP_ASIDE, WAIT_MARGIN

    world = load_world_file(write_world(ROOM_AND_DOOR))
    outside = (6.5, 2.0)
    person = Person(x=3.2, y=2.0, radius=0.225, height=1.7, speed=0.8, path=[outside])
    crowd = Crowd(
        planner_grid=build_map(world).grid,
        condition=PeopleCondition(count=0, speed=Span(0.8, 0.8), pause=Span(1e9, 1e9)),
        rng=np.random.default_rng(0),
    )
    crowd.people.append(person)
    free_point = crowd._free_point
    # Every leg drawn from the whole building leads out through the door.
    crowd._free_point = lambda keep_away, near=None: (
        outside if near is None else free_point(keep_away, near)
    )
    robot = Pose2D(4.2, 2.0, math.pi)  # in the door, facing into the room
    for _ in range(int(20.0 / 0.05)):
        assert not crowd.step(0.05, robot, 0.3)
    assert person.x < 4.0  # still in the room
    assert math.hypot(person.x - robot.x, person.y - robot.y) > 1.4, (person.x, person.y)
    # The spots drawn: in the square round them, and out of the robot's way, every one.
    disc = (robot.x, robot.y, 0.3 + WAIT_MARGIN)
    for _ in range(50):
        x, y = free_point(disc, near=(3.2, 2.0, STEP_ASIDE))
        assert abs(x - 3.2) <= STEP_ASIDE and abs(y - 2.0) <= STEP_ASIDE
        assert math.hypot(x - robot.x, y - robot.y) >= disc[2] + 0.225 + 0.5


def test_a_person_crossing_stops_the_robot_which_goes_on_after(hall) -> None:
    # One person walks across the robot's way, from the south wall to the north one.
    person = Person(x=4.0, y=0.6, radius=0.225, height=1.7, speed=0.6, path=[(4.0, 3.3)])
    person.pause_left = 6.0  # crosses when the robot, after its first look round, is near
    crowd = _scripted_crowd(hall, person)  # then stays at the wall
    rig = Rig(hall, start=Pose2D(1.0, 2.0, 0.0), crowd=crowd)
    status = rig.go((8.0, 2.0), 90.0)
    assert status == Status.SUCCESS, rig.messages[-5:]
    assert rig.sim.base.contacts == 0
    assert "someone ahead, waiting" in rig.messages  # a person: waited for, not planned round
    assert rig.sim.base.true_pose().x > 7.5


def test_a_person_standing_on_the_path_in_a_hall_is_passed_after_a_moment(hall) -> None:
    """Someone walks onto the robot's way in the open hall and stands there talking. The
    robot stops, gives them a moment (a crossing person has passed by then), then goes
    round them; it once stood 15 s before every person met in a corridor."""
    person = Person(x=5.0, y=0.6, radius=0.225, height=1.7, speed=0.8, path=[(5.0, 2.0)])
    crowd = _scripted_crowd(hall, person, pause=1e9)
    rig = Rig(hall, start=Pose2D(1.0, 2.0, 0.0), crowd=crowd)
    status = rig.go((9.0, 2.0), 90.0)
    assert status == Status.SUCCESS, rig.messages[-5:]
    assert rig.sim.base.contacts == 0
    assert any(m.startswith("someone ahead, planning around them") for m in rig.messages)
    waited = sum(m == "someone ahead, waiting" for m in rig.messages) * 0.05
    assert 4.0 <= waited <= 8.0, waited


TWO_ROOMS = """\
name: two rooms
areas:
  - id: west
    label: West room
    polygon: {min: [0.0, 0.0], max: [5.0, 4.0]}
  - id: east
    label: East room
    polygon: {min: [5.0, 0.0], max: [10.0, 4.0]}
walls:
  - {id: south, from: [0.0, 0.0], to: [10.0, 0.0]}
  - {id: east, from: [10.0, 0.0], to: [10.0, 4.0]}
  - {id: north, from: [10.0, 4.0], to: [0.0, 4.0]}
  - {id: west, from: [0.0, 4.0], to: [0.0, 0.0]}
  - {id: door-south, from: [5.0, 0.0], to: [5.0, 1.4]}
  - {id: door-north, from: [5.0, 2.6], to: [5.0, 4.0]}
"""


def test_a_person_who_stops_in_the_door_is_waited_for_not_given_up_on(write_world) -> None:
    """Someone walks into the only door as the robot comes up to it and stands there for
    20 s. The robot waits for them (people walk on; the region behind them is the goal)
    and goes through once they have; it once gave the goal up after 3 s of waiting and a
    look round."""
    rooms = load_world_file(write_world(TWO_ROOMS))
    person = Person(x=7.0, y=3.3, radius=0.225, height=1.7, speed=0.6, path=[(5.0, 2.0)])
    # Out of the door after the 20 s, then stays there.
    crowd = _scripted_crowd(rooms, person, pause=20.0, legs=[[(7.0, 3.4)]])
    rig = Rig(rooms, start=Pose2D(1.5, 2.0, 0.0), crowd=crowd)
    status = rig.go((8.5, 1.0), 60.0)
    assert status == Status.SUCCESS, rig.messages[-5:]
    assert "someone ahead, waiting" in rig.messages
    assert rig.sim.base.contacts == 0


def test_a_person_standing_in_the_door_since_first_seen_is_waited_for_not_given_up_on(
    write_world,
) -> None:
    """Someone stands in the only door from before the robot first sees it, for 10 s: seen
    still from the first frame, their marks count as standing within two seconds, as a
    box's would. The robot waits for them all the same (what closes the way only since a
    moment ago may walk on) and goes through; it once looked round and gave the goal up,
    and with it the region behind the door (ws-01, realistic-navigation)."""
    rooms = load_world_file(write_world(TWO_ROOMS))
    person = Person(x=5.0, y=2.0, radius=0.225, height=1.7, speed=0.6, path=[])
    person.pause_left = 10.0
    crowd = _scripted_crowd(rooms, person, legs=[[(7.0, 3.4)]])
    rig = Rig(rooms, start=Pose2D(2.5, 2.0, 0.0), crowd=crowd)
    status = rig.go((8.5, 1.0), 60.0)
    assert status == Status.SUCCESS, rig.messages[-5:]
    assert "someone in the way, waiting" in rig.messages
    assert rig.sim.base.contacts == 0


def _hall_layer_marked(hall, marks: dict[str, tuple[float, float, float, int]]):
    """A layer on the hall's map with marks (name: x, y, top, frames) seen at 1.0 s, and
    the cell of each."""
    layer = ObstacleLayer(build_map(hall).grid, LayerSettings(band=(0.08, 1.2)))
    cells = {}
    for name, (x, y, top, frames) in marks.items():
        cell = layer.frame.cell_of(x, y)
        layer.marks.seen_at[cell] = 1.0
        layer.marks.frames[cell] = frames
        layer.marks.top[cell] = top
        cells[name] = cell
    return layer, cells


def test_a_mark_the_rays_pass_over_is_cleared_unless_it_is_too_low_to_be_seen(hall) -> None:
    """Near the robot the camera does not see the floor, but its rays pass over everything
    standing taller than its lowest ray: a mark that tall which no ray hits (a box's image
    from another pose error, a person gone) is cleared, a low one there is kept (a low box
    beside the robot is below every ray)."""
    start = Pose2D(1.0, 2.0, 0.0)
    layer, cells = _hall_layer_marked(
        hall, {"tall": (1.9, 2.0, 0.9, 5), "low": (1.6, 2.0, 0.15, 5)}
    )
    layer.update(_depth_points_at(hall, start, layer), now=2.0)
    live = layer._live(2.0)
    assert not live[cells["tall"]]  # 0.9 m ahead, 0.9 m tall: the rays would have hit it
    assert live[cells["low"]]  # 0.6 m ahead, 0.15 m tall: below every ray


def test_a_standing_mark_the_rays_pass_over_stays_doubted_for_the_follower_only(hall) -> None:
    """Rays passing over a mark without seeing the floor there clear it (as above), but a
    mark that stood (seen in many frames) stays in the follower's reads for DOUBT_SECONDS:
    rays grazing a chair's corner through the pose error cleared it so, and the robot
    touched it 2.3 s later (tea-09, realistic). The planner plans without it; a passer-by's
    fleeting mark is not doubted; the floor seen free ends the doubt."""
    # 1.4 m ahead: nearer than the floor the camera sees, 0.9 m tall: under its rays.
    layer, cells = _hall_layer_marked(
        hall, {"stood": (2.4, 2.0, 0.9, 20), "fleeting": (2.4, 2.1, 0.9, 2)}
    )
    layer.update(_depth_points_at(hall, Pose2D(1.0, 2.0, 0.0), layer), now=2.0)
    assert not layer._live(2.0)[cells["stood"]] and not layer._live(2.0)[cells["fleeting"]]
    assert not layer.marked(2.0)[cells["stood"]]  # the planner's read

    def followed(now: float) -> set:
        near = layer.marks_near(2.4, 2.0, 0.5, now)
        return {layer.frame.cell_of(x, y) for x, y in near}

    assert cells["stood"] in followed(2.0) and cells["stood"] in followed(1.9 + DOUBT_SECONDS)
    assert cells["fleeting"] not in followed(2.0)
    assert cells["stood"] not in followed(2.1 + DOUBT_SECONDS)
    # The floor there seen free: from 0.6 m farther back, the camera sees it (from 1.64 m on).
    layer.update(_depth_points_at(hall, Pose2D(0.4, 2.0, 0.0), layer), now=2.5)
    assert layer.marks.free_at[cells["stood"]] == 2.5
    assert cells["stood"] not in followed(2.5)


def test_a_mark_the_new_plan_still_meets_is_planned_around_once_not_every_other_tick(
    hall,
) -> None:
    """Something on the path ahead that the planner does not count (here a doubted mark:
    the follower's read has it, the planner's lacks it) is planned around once; the plan
    passes it again, and the robot slows and stops for it. Braked by each new plan, the
    stopped robot checked less of the path ahead, found it clear, drove off, and planned
    around the same mark again: every other tick for 15 minutes, the compute worker busy
    with plans (mrb-01 start 4, realistic: 343 plans)."""
    sim = Simulator(hall, start=Pose2D(1.0, 2.0, 0.0), robot=RobotSpec(radius=0.3))
    compute = WorkerPool(name="compute")
    grid = build_map(hall).grid
    layer = ObstacleLayer(grid, LayerSettings(band=(0.08, 1.2)))
    layer.marks.looked_at[:] = 0.0  # the floor all seen at the start: no look needed
    layer.marks.doubted_at[layer.frame.cell_of(2.4, 2.0)] = 0.0
    drive = PathDrive(
        base=LocalisedBase(sim.base, OdometryLocaliser()),
        planner=GridPlanner(grid, PlannerSettings(robot_radius=0.3)),
        compute=compute, clock=sim.clock, max_replans=3, layer=layer, robot_radius=0.3,
        limits=sim.base.limits,
    )  # fmt: skip
    drive.start((9.0, 2.0))
    messages = []
    while sim.clock.now() < DOUBT_SECONDS - 0.1:  # while the follower has the mark
        messages.append(drive.poll().reason)
        compute.end_tick()
        compute.wait_idle()
        sim.step(0.05)
    compute.shutdown()
    assert messages.count("obstacle ahead, planning around it") == 1, messages
    assert "obstacle ahead, waiting" in messages
    assert sim.base.true_pose().x < 2.4 - 0.3 - 0.2  # stopped 0.2 m or more before it


def test_a_tall_mark_behind_a_box_is_cleared_by_the_rays_seen_over_the_box(hall) -> None:
    """The free space of a bearing ends at its nearest hit (a box), but its rays passing
    over the box go on: a mark behind the box standing taller than the lowest of them (a
    person gone from behind a chair) is cleared, a low one there is kept (hidden by the
    box), and so is one beyond where that ray came down."""
    truth, _ = _with_box(hall, 2.6, 2.0)  # 0.6 m tall, faces at x 2.35 and 2.85
    start = Pose2D(1.0, 2.0, 0.0)
    sim = Simulator(truth, start=start, robot=RobotSpec(radius=0.3))
    layer = ObstacleLayer(build_map(hall).grid, LayerSettings(band=(0.08, 1.2)))
    points = depth_points(sim.camera.capture_depth(4), start, band=layer.settings.band)
    over = np.isfinite(points.over_slopes)
    assert over.any()
    marks, cells = layer.marks, {}
    for name, (x, y, top) in {
        "tall": (3.0, 2.0, 1.0), "low": (3.0, 2.1, 0.15), "beyond": (8.0, 2.0, 0.3),
    }.items():  # fmt: skip
        cell = layer.frame.cell_of(x, y)
        marks.seen_at[cell], marks.frames[cell], marks.top[cell] = 1.0, 20, top
        cells[name] = cell
    layer.update(points, now=2.0)
    live = layer._live(2.0)
    assert not live[cells["tall"]]
    assert live[cells["low"]] and live[cells["beyond"]]


def test_a_low_box_beside_the_robot_is_not_forgotten_while_the_robot_stays_by_it(hall) -> None:
    """A low box seen in a few frames only (fleeting) and then beside the robot, out of the
    camera's view and below its rays, keeps its marks however long the robot waits there
    (realistic mrb-02: they lapsed during a wait for a person and the robot drove into the
    box); left behind, the same marks lapse with the decay, and so do they beside the robot
    if the camera saw them only from afar (SEEN_WHOLE_RANGE: a box's far top edge seen from
    4.4 m, held, closed a corridor, bal-02), a tall mark beside the robot, a mark seen in
    one frame and one by the map's obstacles.
    The camera is taken not to have seen over the box (a wall close behind it): what it
    saw over stands however few frames saw it (the next test)."""
    truth, _ = _with_box(hall, 3.5, 1.6, height=0.3)
    frame = build_map(hall).grid.frame
    inside = np.arange(-0.2, 0.21, 0.05)  # the box's cells, short of its edges
    cells = np.array([frame.cell_of(3.5 + dx, 1.6 + dy) for dx in inside for dy in inside])
    near, afar = Pose2D(1.0, 1.6, 0.0), Pose2D(7.5, 1.6, math.pi)  # 2.35 m, 3.75 m off
    beside = Pose2D(3.5, 2.3, 0.0)
    stays = {
        "beside": (near, beside),
        "far": (near, Pose2D(8.0, 2.0, 0.0)),
        "beside, seen from afar": (afar, beside),
    }
    live, recent = {}, {}
    for where, (seen_from, pose) in stays.items():
        layer = ObstacleLayer(build_map(hall).grid, LayerSettings(band=(0.08, 1.2)))
        points = _depth_points_at(truth, seen_from, layer)
        for k in range(4):  # fewer frames than a standing mark needs
            layer.update(points, now=0.2 * k)
        assert layer._live(0.6)[cells[:, 0], cells[:, 1]].any()
        layer.marks.seen_over[:] = False
        # A person's mark just as fresh on the robot's other side, out of view: tall, it
        # ages (held, people's marks kept ways closed: b61).
        person = layer.frame.cell_of(pose.x, pose.y + 0.6)
        layer.marks.seen_at[person], layer.marks.frames[person] = 0.6, 3
        layer.marks.top[person] = 1.1
        # Low marks that age all the same: one seen in a single frame (stereo noise at an
        # edge), and one by the map's own sofa (the map's obstacle seen through the pose
        # error; held, such marks closed the last gap to a target, mrb-07).
        once = layer.frame.cell_of(pose.x - 0.3, pose.y + 0.6)
        by_sofa = layer.frame.cell_of(2.9, 3.05)
        assert layer.near_prior[by_sofa] and not layer.near_prior[once]
        for cell, frames in ((once, 1), (by_sofa, 3)):
            layer.marks.seen_at[cell], layer.marks.frames[cell] = 0.6, frames
            layer.marks.top[cell] = 0.2
        points = _depth_points_at(truth, pose, layer)
        now = 0.6
        while now < layer.settings.decay + 10.0:
            now += 0.2
            layer.update(points, now=now)
        live[where] = layer._live(now)[cells[:, 0], cells[:, 1]]
        for cell in (person, once, by_sofa):
            assert not layer._live(now)[cell], cell
        # The planner's "seen lately" counts a held mark as seen: else it plans through the
        # box and the follower stops for it, again and again.
        recent[where] = layer.marked(now, within=2.0)[cells[:, 0], cells[:, 1]]
    assert live["beside"].mean() > 0.5, live["beside"].mean()
    assert recent["beside"].mean() > 0.5, recent["beside"].mean()
    assert not live["far"].any()
    assert not live["beside, seen from afar"].any()


def _depth_points_at(world, pose: Pose2D, layer: ObstacleLayer):
    sim = Simulator(world, start=pose, robot=RobotSpec(radius=0.3))
    return depth_points(sim.camera.capture_depth(4), pose, band=layer.settings.band)


def test_a_passer_by_seen_for_a_moment_does_not_stand_where_a_box_does(hall) -> None:
    """Cells hit in a few frames (a person walking by, where the floor had not been seen
    free: person-sized, 1.7 m) lapse with the decay; cells hit for seconds (a box) stand for
    minutes, and so do those of a bag the camera saw over in a few frames in passing
    (ws-10: its marks lapsed, and the robot came back by it below the camera's rays), but
    not if it saw them only from afar (SEEN_WHOLE_RANGE: a box's far top edge seen in two frames
    from 4.4 m, 0.2 m off through the pose error, closed a corridor for minutes, bal-02)."""
    start = Pose2D(1.0, 2.0, 0.0)
    # A band reaching above the camera: a person's 1.2 m edge is as low as the band's top
    # allows, but not lower than the camera, so it does not count as seen whole.
    cases = {
        "passer-by": (1.7, 4, 1.2, 3.0),
        "box": (1.7, 10, 1.2, 3.0),
        "bag": (0.36, 3, 1.2, 3.0),
        "edge below a high band": (1.2, 4, 1.6, 3.0),
        "bag seen from afar": (0.36, 3, 1.2, 4.6),  # its face 3.4 m from the camera
    }
    later, stands = LayerSettings().decay + 3.0, {}  # out of view since then
    for name, (height, frames, band_top, x) in cases.items():
        truth, _ = _with_box(hall, x, 2.0, side=0.4, height=height)
        layer = ObstacleLayer(build_map(hall).grid, LayerSettings(band=(0.08, band_top)))
        points = _depth_points_at(truth, start, layer)
        for k in range(frames):  # 5 Hz, as the live sensing runs
            layer.update(points, now=0.2 * k)
        assert layer.marked(0.2 * frames).any(), name
        stands[name] = layer.marked(later).any()
    assert stands == {
        "passer-by": False,
        "box": True,
        "bag": True,
        "edge below a high band": False,
        "bag seen from afar": False,
    }


def test_marks_that_close_every_way_are_looked_at_again_before_the_goal_is_given_up(
    hall,
) -> None:
    """Behind the robot, out of view, the layer holds marks across the whole hall (what a
    person left, a pose error's image): no plan passes them. It turns round, its rays pass
    over the floor there, and it drives on; it does not give the goal up unseen."""
    rig = Rig(hall, start=Pose2D(4.0, 2.0, 0.0))
    marks = rig.layer.marks
    for y in np.arange(0.1, 3.95, 0.05):
        row, col = rig.layer.frame.cell_of(2.5, float(y))
        marks.seen_at[row, col], marks.frames[row, col], marks.top[row, col] = 0.0, 20, 1.0
    status = rig.go((1.0, 1.0), 60.0)
    assert status == Status.SUCCESS, rig.messages[-5:]
    assert "no way past what it sees: looking round" in rig.messages
    assert rig.sim.base.contacts == 0


CORRIDOR_BETWEEN_ROOMS = """\
name: corridor between rooms
areas:
  - id: south
    label: South room
    polygon: {min: [0.0, 0.0], max: [10.0, 3.0]}
  - id: corridor
    label: Corridor
    polygon: {min: [0.0, 3.0], max: [10.0, 4.8]}
  - id: north
    label: North room
    polygon: {min: [0.0, 4.8], max: [10.0, 8.0]}
walls:
  - {id: south, from: [0.0, 0.0], to: [10.0, 0.0]}
  - {id: east, from: [10.0, 0.0], to: [10.0, 8.0]}
  - {id: north, from: [10.0, 8.0], to: [0.0, 8.0]}
  - {id: west, from: [0.0, 8.0], to: [0.0, 0.0]}
  - {id: south-room-west, from: [0.0, 3.0], to: [1.0, 3.0]}
  - {id: south-room-east, from: [2.0, 3.0], to: [10.0, 3.0]}
  - {id: north-room-west, from: [0.0, 4.8], to: [8.0, 4.8]}
  - {id: north-room-east, from: [9.0, 4.8], to: [10.0, 4.8]}
"""


def _crated_corridor(write_world):
    """The corridor between rooms with crates the map does not have across it at x = 3 and 7."""
    world = load_world_file(write_world(CORRIDOR_BETWEEN_ROOMS))
    truth = world
    for n, x in enumerate((3.0, 7.0)):
        crate = Solid(
            id=f"unmapped/crate{n}", category="crate", kind="furniture",
            box=Box(x, 3.9, 0.0, 0.0, (0.4, 1.8, 0.8)), color=(0.62, 0.46, 0.30),
        )  # fmt: skip
        truth = dataclasses.replace(truth, solids=(*truth.solids, crate))
    return world, truth


def _crated_rig(write_world, region: RegionOption):
    """The crated corridor, the robot in it facing -x, a fresh mission exploring `region`."""
    world, truth = _crated_corridor(write_world)
    rig = Rig(world, truth_world=truth, start=Pose2D(5.0, 3.9, math.pi))
    py_trees.tests.clear_blackboard()
    state = blackboard.reset_mission_state("find the cup")
    state.region = region
    return rig, state


def test_a_waypoint_whose_way_live_obstacles_close_notes_its_region_for_later(
    write_world,
) -> None:
    """The crates close the way to the South room's door: GoToWaypoint fails (after a look
    round) and notes the region as closed, so that the search comes back to it (a closed
    way may open: a person walks on) rather than counting it searched."""
    rig, state = _crated_rig(
        write_world,
        RegionOption("South room", "room", ((0.0, 0.0), (10.0, 0.0), (10.0, 3.0), (0.0, 3.0))),
    )
    state.waypoint = (1.5, 1.5)
    messages = rig.tick(GoToWaypoint(name="GoToWaypoint", context=rig.context()), 60.0)
    assert "close the way" in state.failure_reason, messages[-3:]
    assert list(state.regions_closed) == ["South room"]
    assert state.regions_closed["South room"] == pytest.approx(rig.sim.clock.now(), abs=0.1)
    assert rig.sim.base.contacts == 0
    py_trees.tests.clear_blackboard()


def test_an_approach_whose_every_side_live_obstacles_close_notes_its_region(
    write_world,
) -> None:
    """A target seen in the South room, but the crates close the corridor to its door: the
    approach gives up (each side refused) and notes the region as closed, as GoToWaypoint
    does, so that the search comes back to the target's room."""
    rig, state = _crated_rig(
        write_world,
        RegionOption("Corridor", "room", ((0.0, 3.0), (10.0, 3.0), (10.0, 4.8), (0.0, 4.8))),
    )
    state.target_position = (1.5, 1.5)
    leaf = Approach(name="Approach", context=rig.context())
    messages = rig.tick(leaf, 90.0)
    assert leaf.status == Status.FAILURE, messages[-3:]
    assert "close the way" in state.failure_reason
    assert list(state.regions_closed) == ["Corridor"]
    assert rig.sim.base.contacts == 0
    py_trees.tests.clear_blackboard()


def test_a_robot_that_looked_round_in_a_corridor_gives_the_next_closed_goal_up_at_once(
    write_world,
) -> None:
    """Unmapped crates close a corridor on both sides of the robot. It looks round once,
    gives the first goal up, and gives the next one (the other way, from the same spot) up
    without turning round again: the floor behind the corridor's walls, which no camera
    there could see, once counted as not looked at, and every goal cost a turn."""
    world, truth = _crated_corridor(write_world)
    rig = Rig(world, truth_world=truth, start=Pose2D(5.0, 3.9, math.pi))
    rig.drive.start((1.5, 3.9))
    assert rig.drive_for(60.0) == Status.FAILURE
    assert "no way past what it sees: looking round" in rig.messages
    rig.messages.clear()
    rig.drive.start((8.5, 3.9))
    status = rig.drive_for(60.0)
    rig.compute.shutdown()
    assert status == Status.FAILURE
    assert "no way past what it sees: looking round" not in rig.messages, rig.messages[-3:]
    assert rig.sim.base.contacts == 0


def test_marks_inside_the_footprint_do_not_keep_the_robot_from_moving_away(hall) -> None:
    """A relocalisation moved the estimate 0.35 m after the robot had marked something
    ahead, and the marks came to lie inside its footprint, where they cannot be: the
    camera cannot see there to clear them, and every path out came within the footprint's
    clearance of them, so the robot waited and replanned for 800 s (mrb-07, realistic). It
    turns and drives away from them."""
    rig = Rig(hall, start=Pose2D(5.0, 2.0, math.pi))
    marks = rig.layer.marks
    for x in np.arange(4.75, 4.9, 0.05):  # 0.1-0.25 m ahead of the centre, standing
        for y in np.arange(1.85, 2.2, 0.05):
            row, col = rig.layer.frame.cell_of(float(x), float(y))
            marks.seen_at[row, col], marks.frames[row, col], marks.top[row, col] = 0.0, 20, 0.4
    assert rig.go((8.0, 2.0), 40.0) == Status.SUCCESS, rig.messages[-3:]
    assert rig.sim.base.contacts == 0


def test_marks_seen_from_afar_that_a_look_round_cannot_show_cost_one_look_round(
    write_world,
) -> None:
    """Behind the west crate, out of sight from the robot, lie marks seen only from afar
    (2.4 m away, seen from 5 m): they ask for a look round, but once the robot has looked
    round at a spot, the next closed goal from there is given up at once (it turned round
    again for each of six waypoints, 8 s each: ws-01, realistic-navigation)."""
    world, truth = _crated_corridor(write_world)
    rig = Rig(world, truth_world=truth, start=Pose2D(5.0, 3.9, math.pi))
    marks = rig.layer.marks
    for y in np.arange(3.3, 4.55, 0.05):
        row, col = rig.layer.frame.cell_of(2.65, float(y))
        marks.seen_at[row, col], marks.frames[row, col], marks.top[row, col] = 0.0, 20, 1.0
        marks.seen_from[row, col] = 5.0
    rig.drive.start((1.5, 3.9))
    assert rig.drive_for(60.0) == Status.FAILURE
    assert "no way past what it sees: looking round" in rig.messages
    rig.messages.clear()
    rig.drive.start((1.5, 1.5))  # in the South room, past the same crate
    status = rig.drive_for(60.0)
    rig.compute.shutdown()
    assert status == Status.FAILURE
    assert "no way past what it sees: looking round" not in rig.messages, rig.messages[-3:]
    assert rig.sim.base.contacts == 0


def test_a_person_walking_through_the_only_gap_is_waited_for_not_given_up_on(
    write_world,
) -> None:
    """A crate the map does not have leaves one gap in the corridor, and a person walks
    slowly through it, away from the robot. Planning round the crate finds the person in
    the gap: the robot waits for them (what walks does not close a way for long) and goes
    through once they are out. Without the wait it looks round, finds the gap still closed
    and gives the goal up, and with it every region behind the person (mrb-03,
    realistic-navigation)."""
    world = load_world_file(write_world(CORRIDOR_BETWEEN_ROOMS))
    crate = Solid(
        id="unmapped/crate", category="crate", kind="furniture",
        box=Box(5.0, 3.4, 0.0, 0.0, (2.4, 0.8, 0.8)), color=(0.62, 0.46, 0.30),
    )  # fmt: skip
    truth = dataclasses.replace(world, solids=(*world.solids, crate))
    # In the gap (x 3.8 to 6.2, y 3.8 to 4.8), walking slowly away from the robot, for
    # 13 s; then briskly on into the south room.
    person = Person(x=6.1, y=4.3, radius=0.225, height=1.7, speed=0.2, path=[(3.3, 4.3)])
    crowd = _scripted_crowd(truth, person, legs=[[(1.5, 4.3), (1.5, 1.0)]], speed=0.8)
    rig = Rig(world, truth_world=truth, start=Pose2D(8.5, 3.9, math.pi), crowd=crowd)
    status = rig.go((2.5, 3.9), 90.0)
    assert status == Status.SUCCESS, rig.messages[-5:]
    assert "someone in the way, waiting" in rig.messages
    assert rig.sim.base.contacts == 0
    assert rig.sim.base.true_pose().x < 3.0


# A hall parted at x = 5 but for a gap by the south wall (the planner just passes it) and
# one by the north wall, 8 m further round.
GAPPED_HALL = """\
name: gapped hall
areas:
  - id: hall
    label: Hall
    polygon: {min: [0.0, 0.0], max: [10.0, 6.0]}
walls:
  - {id: south, from: [0.0, 0.0], to: [10.0, 0.0]}
  - {id: east, from: [10.0, 0.0], to: [10.0, 6.0]}
  - {id: north, from: [10.0, 6.0], to: [0.0, 6.0]}
  - {id: west, from: [0.0, 6.0], to: [0.0, 0.0]}
  - {id: partition, from: [5.0, 1.5], to: [5.0, 5.0]}
furniture:
  - {id: shelf-south, category: shelf, pose: [5.0, 1.12, 0], size: [0.3, 0.6, 1.5], color: wood}
"""


def test_a_door_closed_only_by_marks_seen_from_afar_is_gone_to_and_found_open(
    write_world,
) -> None:
    """Marks in the North room's door, seen only from 5 m (a jamb placed there through a
    yaw error, a person long gone), close every way to the room. The robot does not give
    the goal up from the corridor: it drives to look, its rays clear the door, and it goes
    through. Without the plan round only what was seen from near, it gave the goal up
    after a look round, and the room with it."""
    world = load_world_file(write_world(CORRIDOR_BETWEEN_ROOMS))
    rig = Rig(world, start=Pose2D(2.0, 3.9, 0.0))
    marks = rig.layer.marks
    for x in np.arange(8.25, 8.76, 0.05):
        for y in (4.75, 4.8, 4.85):
            row, col = rig.layer.frame.cell_of(float(x), y)
            marks.seen_at[row, col], marks.frames[row, col], marks.top[row, col] = 0.0, 20, 1.0
            marks.seen_from[row, col] = 5.0
    status = rig.go((8.5, 6.5), 90.0)
    assert status == Status.SUCCESS, rig.messages[-5:]
    assert rig.sim.base.contacts == 0
    assert not any("close the way" in m for m in rig.messages)


def _standing_marks(layer: ObstacleLayer, points, *, seen_from: float) -> list:
    """Mark the cells of `points` as something 1 m tall seen at t = 0 in 20 frames from
    `seen_from` m; their cells."""
    cells = [layer.frame.cell_of(x, y) for x, y in points]
    for cell in cells:
        marks = layer.marks
        marks.seen_at[cell], marks.frames[cell], marks.top[cell] = 0.0, 20, 1.0
        marks.seen_from[cell] = seen_from
    return cells


def test_seen_near_leaves_out_marks_seen_only_from_afar_unless_they_lie_near(hall) -> None:
    """A mark keeps the nearest range it was seen from: `seen_near` leaves out those seen
    only from afar unless they lie near the robot; seen again from near, one counts."""
    layer = ObstacleLayer(build_map(hall).grid, LayerSettings(band=(0.08, 1.2)))
    marks = layer.marks
    far, near = _standing_marks(layer, [(8.0, 2.0), (2.0, 2.0)], seen_from=6.0)
    doubted = layer.marked(1.0, seen_near=(1.0, 2.0, 2.5))
    assert layer.marked(1.0)[far] and not doubted[far]
    assert doubted[near]  # 1 m from the robot: it would see it again before reaching it
    marks.seen_from[far] = 1.5
    assert layer.marked(1.0, seen_near=(1.0, 2.0, 2.5))[far]


def test_seen_near_doubts_marks_not_seen_again_lately_unless_they_lie_beside_the_robot(
    hall,
) -> None:
    """With `seen_within`, marks seen from near but not seen again for that long are left
    out too (a person who stood in a door, whose marks the camera cannot reach from where
    the robot is), unless they lie beside the robot, where a low box cannot be seen again."""
    layer = ObstacleLayer(build_map(hall).grid, LayerSettings(band=(0.08, 1.2)))
    marks = layer.marks
    away, beside = _standing_marks(layer, [(4.0, 2.0), (1.8, 2.0)], seen_from=1.0)
    near = (1.0, 2.0, 2.5)
    assert layer.marked(70.0, 100.0, standing=True, seen_near=near)[away]
    doubted = layer.marked(70.0, 100.0, standing=True, seen_near=near, seen_within=60.0)
    assert not doubted[away] and doubted[beside]
    marks.seen_at[away] = 30.0  # seen again 40 s ago
    assert layer.marked(70.0, 100.0, standing=True, seen_near=near, seen_within=60.0)[away]


def test_marks_by_the_map_count_in_plans_from_where_the_robot_stalled(write_world) -> None:
    """The shelf by the south gap stands 0.13 m further in than the map has it (0.63 m
    left, the footprint's arcs need 0.64): its marks lie by the map's own shelf, which the
    planner leaves out (a wall seen through a pose error would narrow every door), so plans
    go through the gap and the follower's arcs refuse it. Once the robot has stalled by the
    gap, its plans count the marks by the map round that spot, from anywhere, for a while:
    the same drive's next goal goes round by the north gap (the tree builds a drive per
    goal, so in a mission this holds for that goal's replans) (mra-06, realistic-navigation: every plan
    went through the gap, and the robot stood at it turning for the whole mission)."""
    world = load_world_file(write_world(GAPPED_HALL))
    moved = _moved(world, ("shelf-south",), -0.13)
    rig = Rig(world, truth_world=moved, start=Pose2D(1.0, 1.0, 0.0))
    status = rig.go((9.0, 1.0), 120.0)
    assert status == Status.SUCCESS, rig.messages[-5:]
    assert rig.sim.base.contacts == 0
    assert "stalled, replanning (1/3)" in rig.messages
    stalls = list(rig.drive._stalls)
    assert stalls and all(abs(x - 4.5) < 0.6 and y < 1.0 for x, y, _ in stalls)
    now = rig.sim.clock.now()
    through = rig.drive._plan((1.0, 1.0), (9.0, 1.0), now).path
    assert through and _crossing(through, 5.0) < 1.0  # the marks by the map left out
    discs = tuple((x, y, 1.5) for x, y, _ in stalls)
    round_ = rig.drive._plan((1.0, 1.0), (9.0, 1.0), now, discs).path
    assert round_ and _crossing(round_, 5.0) > 5.0  # by the north gap


def test_a_gap_only_a_diagonal_step_passes_is_planned_through() -> None:
    """Free space joined only by a diagonal step (a staircase of wall cells, as a chair's
    corner and a door's jamb leave it) is one space to the planner: A* steps diagonally,
    and the check that start and goal share a space must join such cells too. It did not,
    and the only way on past a chair 0.9 m from a door's jamb was refused (tea-06,
    realistic-navigation)."""
    data = np.zeros((5, 5), dtype=np.int8)
    data[0:2, 2] = OCCUPIED  # the wall steps from column 2 to column 3 between rows 1 and 2
    data[2:5, 3] = OCCUPIED
    grid = OccupancyGrid(data=data, frame=GridFrame(origin_x=0.0, origin_y=0.0, resolution=0.1,
                                                    width=5, height=5))  # fmt: skip
    planner = GridPlanner(grid, PlannerSettings(robot_radius=0.01, safety_margin=0.0))
    west, east = grid.frame.center_of(4, 0), grid.frame.center_of(0, 4)
    path = planner.plan(west, east)
    assert path and path[0] == west and path[-1] == east
    assert planner.reachable(west, east)
    data[2, 2] = OCCUPIED  # the step's corner filled: no way through at all
    closed = GridPlanner(dataclasses.replace(grid, data=data), planner.settings)
    assert closed.plan(west, east) is None and not closed.reachable(west, east)


def test_the_planner_keeps_from_unmapped_marks_the_margin_the_arcs_keep(hall) -> None:
    """Live marks across the hall leave two gaps: 0.85 m between mark centres near the
    start, 1.2 m further round. The follower's arcs keep UNMAPPED_MARGIN more from such
    marks than from the map, and so does the planner: it goes by the wide gap, 0.45 m from
    every mark. Planned at its bare clearance through the narrow one, the path left the
    follower 5 mm to track it by, and the robot stalled there, turning, until it gave the
    goal up (bal-05, realistic-navigation). With the wide gap closed too, it plans through
    the narrow one at its bare clearance: kept always, the margin closed ways the follower
    passed (mrb-10)."""
    rig = Rig(hall, start=Pose2D(3.0, 1.0, 0.0))
    frame, marks = rig.layer.frame, rig.layer.marks
    narrow, col = frame.cell_of(5.0, 1.0)
    wide, _ = frame.cell_of(5.0, 3.0)

    def mark(rows) -> None:
        for row in rows:
            marks.seen_at[row, col], marks.frames[row, col], marks.top[row, col] = 0.0, 20, 1.0

    # Cells free between the marks: 16 (0.85 m centre to centre) and 23 (1.2 m).
    free = set(range(narrow - 8, narrow + 8)) | set(range(wide - 11, wide + 12))
    mark(set(range(frame.cell_of(5.0, 0.3)[0], frame.cell_of(5.0, 3.75)[0])) - free)
    path = rig.drive._plan((3.0, 1.0), (7.0, 1.0), 0.0).path
    assert path is not None
    assert _crossing(path, 5.0) > 2.5  # by the wide gap
    centres = frame.centres_of(*np.nonzero(rig.layer.marked(0.0)))
    clearance = rig.drive.planner.settings.robot_radius + rig.drive.planner.settings.safety_margin
    for x, y in path:
        nearest = float(np.hypot(centres[:, 0] - x, centres[:, 1] - y).min())
        assert nearest >= clearance + UNMAPPED_MARGIN - 1e-6, (x, y, nearest)
    mark(range(wide - 11, wide + 12))
    path = rig.drive._plan((3.0, 1.0), (7.0, 1.0), 0.0).path
    assert path is not None
    assert _crossing(path, 5.0) < 1.5  # by the narrow one
    rig.compute.shutdown()


def test_the_arcs_follow_a_plan_through_the_only_gap_at_its_bare_clearance(write_world) -> None:
    """A box the map lacks leaves the corridor one gap, 0.85 m to the wall: too narrow for
    UNMAPPED_MARGIN beyond the planner's clearance, so the plan through it keeps the bare
    clearance. The follower squeezes through, slowly, at the bare clearance too: keeping the
    margin, its arcs refused every arc into the gap and the robot turned on the spot before
    it until it gave the goal up (mrb-06, realistic-navigation)."""
    world = load_world_file(write_world(CORRIDOR))
    truth, box = _with_box(world, 6.0, 0.575, size=(0.5, 1.15, 0.6))
    rig = Rig(world, truth, start=Pose2D(2.0, 1.0, 0.0))
    gaps, watch = _gaps_to(rig, box)
    status = rig.go((10.0, 1.0), 90.0, watch)
    assert status == Status.SUCCESS, rig.messages[-5:]
    assert rig.sim.base.contacts == 0
    assert min(gaps) > 0.03  # it passed the box, not touched it
    assert not any(m.startswith("stalled") for m in rig.messages)


PARTITIONED_HALL = HALL.split("furniture:")[0] + (
    "  - {id: partition, from: [5.0, 0.0], to: [5.0, 2.5]}\n"  # its end: a door's jamb
)


@pytest.mark.parametrize(
    ("offset", "nearer"),
    [(0.56, False), (0.52, True)],
    ids=["joined diagonally", "the last plan nearer the marks"],
)
def test_the_only_way_on_diagonal_to_the_lattice_is_driven_through(
    write_world, offset: float, nearer: bool
) -> None:
    """A partition leaves a 1.5 m opening, and a box the map lacks stands beyond it, its
    corner `offset` m past the jamb's face in x and in y: the only way on is the diagonal
    between them (0.79 m, 0.74 m). Through the wider one the planner's free space is joined
    only by diagonal steps (it was refused, tea-06); the narrower one the bare clearance
    closes, and only the last plan, SQUEEZE_PLAN_NEARER nearer the box's marks, passes
    (bal-09). Both fail on the code before; the second also with that plan left out."""
    world = load_world_file(write_world(PARTITIONED_HALL))
    corner = (5.06 + offset, 2.5 + offset)  # the box's south-west corner; the face at 5.06
    size = (1.0, 4.1 - corner[1], 0.6)  # on to the north wall
    truth, box = _with_box(world, corner[0] + size[0] / 2, corner[1] + size[1] / 2, size=size)
    rig = Rig(world, truth, start=Pose2D(2.0, 3.2, 0.0))
    nearer_plans = []
    plan = rig.drive._plan

    def noting_plan(*args):
        result = plan(*args)
        nearer_plans.append(result.nearer)
        return result

    rig.drive._plan = noting_plan
    gaps, watch = _gaps_to(rig, box)
    status = rig.go((8.0, 1.5), 90.0, watch)
    assert status == Status.SUCCESS, rig.messages[-5:]
    assert rig.sim.base.contacts == 0
    assert min(gaps) > 0.05
    assert any(nearer_plans) == nearer


def _crossing(path: list[tuple[float, float]], x: float) -> float:
    """The y at which a path first passes `x`."""
    return next(py for px, py in path if px >= x)


def test_the_arc_a_command_drives_is_predicted_from_the_velocity_the_base_has(hall) -> None:
    """Just after a turn on the spot to look left, a command to drive off to the right first
    swings further left: the base ramps to it at its acceleration limits. Checked as if the
    base followed at once, that swing went unchecked, into the box the robot had looked
    away from (tea-09, realistic-navigation)."""
    rig = Rig(hall, start=Pose2D(3.0, 2.0, 0.0))
    for _ in range(20):  # turning left on the spot, as it does to look
        rig.base.set_velocity(0.0, 0.8)
        rig.drive._measure_velocity()
        rig.sim.step(0.05)
    rig.drive._measure_velocity()
    start = rig.base.pose()
    predicted = rig.drive._arc(start, 0.5, -1.2, 0.3)
    rig.drive.limits = None
    instant = rig.drive._arc(start, 0.5, -1.2, 0.3)
    driven = []
    for _ in range(len(predicted)):
        for _ in range(2):  # the predicted poses are ARC_STEP = 0.1 s apart
            rig.base.set_velocity(0.5, -1.2)
            rig.sim.step(0.05)
        pose = rig.sim.base.true_pose()
        driven.append((pose.x, pose.y))
    rig.compute.shutdown()
    driven = np.asarray(driven)
    assert np.hypot(*(predicted - driven).T).max() < 0.03
    steps = min(len(instant), len(driven))
    assert np.hypot(*(instant[:steps] - driven[:steps]).T).max() > 0.06


def test_a_rejoin_takes_the_arc_ending_nearest_the_path_of_all_that_keep_their_distance(
    hall,
) -> None:
    """With marks beside the way, the rejoin's choice (arcs sorted by how near their end lies
    to the path, the first that passes taken) is checked against trying every arc: the
    nearest of those that keep their distance, or a turn on the spot when none does."""
    from nava3_bt.navigation.drive import REJOIN_TURNS

    rig = Rig(hall, start=Pose2D(1.0, 2.0, 0.0))
    rig.drive.start((8.0, 2.0))
    rig.drive_for(0.5)  # planned and following: the marks go in after, or its view clears them
    marks = rig.layer.marks
    beside = [(2.0, 2.3), (2.0, 2.35), (2.05, 2.3), (1.8, 1.55), (1.85, 1.55)]
    across = [(3.0, float(y)) for y in np.arange(1.4, 2.65, 0.05)]  # no arc passes before it
    for x, y in beside + across:
        row, col = rig.layer.frame.cell_of(x, y)
        marks.seen_at[row, col], marks.frames[row, col], marks.top[row, col] = 0.0, 20, 1.0
    drive = rig.drive
    assert drive._follower is not None
    target = drive._follower.path[drive._follower.index]
    max_angular = drive._follower.settings.max_angular
    arcs = turned = 0
    poses = [
        Pose2D(float(x), float(y), float(yaw))
        for x in (*np.arange(1.0, 1.8, 0.1), 2.66, 2.7)
        for y in np.arange(1.8, 2.2, 0.1)
        for yaw in np.radians(np.arange(-60.0, 61.0, 15.0))
    ]
    for pose in poses:
        solids = drive._solids_near(pose, 0.0)
        limit = drive._arc_limit(pose, solids)
        passing = []
        for speed in (0.3, 0.15):
            for turn in np.linspace(-max_angular, max_angular, REJOIN_TURNS):
                end_yaw = pose.yaw + turn * 0.5
                end = (pose.x + speed * math.cos(end_yaw), pose.y + speed * math.sin(end_yaw))
                if drive._arc_clearance(pose, speed, float(turn), 5.0, solids) >= limit:
                    passing.append((math.dist(end, target), speed, float(turn)))
        drive._rejoin_side = 0.0
        chosen = drive._rejoin(pose, 0.5, 5.0, solids, limit)
        if passing:
            arcs += 1
            assert chosen == min(passing, key=lambda arc: arc[0])[1:], pose
        else:
            turned += 1
            assert chosen[0] == 0.0 and abs(chosen[1]) == max_angular / 2.0, pose
    rig.compute.shutdown()
    assert arcs > 50 and turned > 0, (arcs, turned)  # both ways were exercised


def test_furniture_moved_since_the_map_was_made_pulls_a_localised_estimate_little(hall) -> None:
    """The chairs round a meeting table, moved since the map was made, fit a scan taken 0.1 m
    off about as well as the truth: applied half at a time, match after match walked the
    estimate into them (mrb-04, tea-06 under realistic-navigation). A localised estimate is
    trusted as far as the odometry that carried it: with the wall in view, the sofa and
    cabinet moved 0.1 m pull it less than half of that, and it stays there."""
    stale = _moved(hall, ("cabinet", "sofa"), -0.1)
    start = Pose2D(3.5, 1.4, math.radians(60))  # facing the sofa, the cabinet and the wall
    localiser, first = _matched(hall, start, start)
    assert first.accepted
    fixed = localiser.correction.compose(start).distance_to(start)
    pulled = []
    for k in range(1, 13):  # looking round on the spot, a scan of the moved furniture each time
        pose = Pose2D(start.x, start.y, start.yaw + math.radians(6.5 * k))
        localiser.accept(_scan_match(stale, localiser, pose, pose))
        pulled.append(localiser.correction.compose(pose).distance_to(pose) - fixed)
    assert pulled[-1] < 0.06, pulled  # 0.048 m; applied half at a time it walked on
    assert pulled[-1] - pulled[-5] < 0.005, pulled  # not walking on


def test_an_estimate_off_that_believes_it_is_not_is_brought_back_by_the_walls(hall) -> None:
    """A slip the localiser did not see put the estimate 0.13 m off, its variance still a
    localised one's (the map right). Looking round, the scan fits better at the truth than
    at the estimate; with the motion prior as narrow as 0.1 m the matches came out where
    the estimate was and it stayed off (as mrb-01 did under realistic, 0.10 m off for most
    of the episode), now it is brought back. With the sofa and cabinet moved 0.1 m as
    well, this look round does not bring it back at either floor (0.096 m at 0.2 m)."""
    start = Pose2D(3.5, 1.4, math.radians(60))  # facing the sofa, the cabinet and the wall
    localiser, first = _matched(hall, start, start)
    assert first.accepted
    for k in range(1, 9):
        true = Pose2D(start.x, start.y, start.yaw + math.radians(6.5 * k))
        odometry = Pose2D(true.x, true.y + 0.13, true.yaw)  # the slip, unseen
        localiser.accept(_scan_match(hall, localiser, true, odometry))
    error = localiser.correction.compose(odometry).distance_to(true)
    assert error < 0.06, error  # 0.036 m; 0.097 m with the prior's floor at 0.1 m


def test_a_yaw_error_from_panoramic_turns_without_a_match_is_corrected_after(hall) -> None:
    """Two panoramic turns with a 2 % angular scale error put odometry 14 degrees off while
    no scan could be matched (mrb-06 under realistic: an unmapped box filled the view). The
    net yaw change of whole turns is nothing, and the estimate's variance grew only by it:
    the next matches searched 3 degrees round a prediction 14 off and the robot drove off on
    it. Odometry's error grows with the turning itself."""
    start = Pose2D(6.5, 1.8, math.radians(150))  # facing the sofa, the cabinet and the wall
    localiser, first = _matched(hall, start, start)
    assert first.accepted
    narrow = localiser.search_settings().prior_yaw
    steps = 80  # two turns at 5 Hz, nothing matched (too few points in view)
    for k in range(1, steps + 1):
        odometry = Pose2D(start.x, start.y, wrap_angle(start.yaw + 1.02 * 4 * math.pi * k / steps))
        localiser.accept(match_scan(localiser.field, np.zeros((0, 2)), odometry,
                                    localiser.correction, localiser.search_settings()))  # fmt: skip
    assert localiser.search_settings().prior_yaw > 3 * narrow  # the search widened
    for k in range(1, 5):  # then looking round a little, the wall, sofa and cabinet in view
        true = Pose2D(start.x, start.y, start.yaw + math.radians(7.0 * k))
        odometry = Pose2D(start.x, start.y, true.yaw + 1.02 * 4 * math.pi + math.radians(0.14 * k))
        localiser.accept(_scan_match(hall, localiser, true, odometry))
    estimate = localiser.correction.compose(odometry)
    assert abs(math.degrees(wrap_angle(estimate.yaw - true.yaw))) < 2.0, estimate


@pytest.mark.parametrize("turning", [0.0, 3.0])  # degrees a frame: standing still, turning
def test_a_heading_10_degrees_off_while_believed_is_found_where_the_scan_alone_fits(
    hall, turning: float
) -> None:
    """Localised, then the heading 10 degrees off while the estimate believes 1-2 (look
    rounds at a 4.8 % angular scale error, each match kept near the prediction by the narrow
    motion prior): the scan alone fits far better a degree from the truth, standing still
    or turning (mrb-06, realistic-navigation: it stayed 10 degrees off for 14 s standing
    still by Meeting Room B's chairs, then a look round put it 26 degrees off, lost)."""
    start = Pose2D(6.5, 1.8, math.radians(150))  # facing the sofa, the cabinet and the wall
    localiser, first = _matched(hall, start, start)
    assert first.accepted
    off = math.radians(10.0)
    for k in range(1, 21):
        true = Pose2D(start.x, start.y, start.yaw + math.radians(turning * k))
        odometry = Pose2D(start.x, start.y, true.yaw + off)
        localiser.accept(_scan_match(hall, localiser, true, odometry))
    estimate = localiser.correction.compose(odometry)
    assert abs(math.degrees(wrap_angle(estimate.yaw - true.yaw))) < 2.0, estimate
    assert estimate.distance_to(true) < 0.1, estimate


def test_odometry_that_over_reads_its_turning_is_learnt_and_a_blind_turn_stays_true(
    hall,
) -> None:
    """Odometry reading 5 % more turning than the base turned (a track width off): two look
    rounds, matched as they go, teach the localiser the error; a third with nothing to match
    (the view blocked) then ends within 3 degrees. Without it the blind turn ends 20 degrees
    off (harsh's 4 % errors lost the estimate; mrb-06 built 10 degrees up at 4.8 %)."""
    start = Pose2D(6.5, 1.8, math.radians(150))  # facing the sofa, the cabinet and the wall
    localiser, first = _matched(hall, start, start)
    assert first.accepted

    def odometry_at(k: int) -> Pose2D:
        return Pose2D(start.x, start.y, wrap_angle(start.yaw + 1.05 * math.radians(12.0 * k)))

    for k in range(1, 61):  # two turns, 12 degrees a frame
        true = Pose2D(start.x, start.y, start.yaw + math.radians(12.0 * k))
        localiser.accept(_scan_match(hall, localiser, true, odometry_at(k)))
    assert abs(localiser.turn_scale.error - 0.05) < 0.01, localiser.turn_scale.error
    for k in range(61, 91):  # a third, nothing in view to match
        localiser.accept(match_scan(localiser.field, np.zeros((0, 2)), odometry_at(k),
                                    localiser.correction, localiser.search_settings()))  # fmt: skip
    estimate = localiser.correction.compose(odometry_at(90))
    true_yaw = start.yaw + math.radians(12.0 * 90)
    assert abs(math.degrees(wrap_angle(estimate.yaw - true_yaw))) < 3.0, estimate
    assert estimate.distance_to(start) < 0.1, estimate  # turned about the robot, not the origin


def test_an_estimate_that_slipped_half_a_metre_while_believed_is_found_again(hall) -> None:
    """Localised, then a slip: odometry is 0.45 m off along the robot's way while the
    estimate is believed to a few centimetres. The scans lie badly on the map at the
    prediction: each widens the search until the match half a metre off is found and taken
    (three agreeing). Without that the motion prior outweighed every fit that far off and
    the estimate was never found again (bal-02 under realistic: 1.9 m off at the end)."""
    start = Pose2D(4.0, 2.0, 0.0)  # facing the east wall, the shelf and the cabinet
    localiser, first = _matched(hall, start, start)
    assert first.accepted
    slip = 0.45
    for k in range(1, 41):  # 0.05 m a frame, at 5 Hz
        true = Pose2D(start.x + 0.05 * k, start.y, 0.0)
        odometry = Pose2D(true.x - slip, true.y, 0.0)
        localiser.accept(_scan_match(hall, localiser, true, odometry))
    estimate = localiser.correction.compose(odometry)
    assert estimate.distance_to(true) < 0.1, (estimate, true)


def test_an_estimate_further_off_than_it_believes_is_corrected_where_the_scan_fits_better(
    hall,
) -> None:
    """Localised, then odometry 0.25 m off along the way while the estimate believes a few
    centimetres: the scans still lie fairly on the map at the prediction (the walls along
    the way fit anywhere along it), so nothing says lost, and the narrow motion prior kept
    every match at the prediction although the scan alone fitted clearly better 0.25 m on.
    mra-06 under realistic-navigation: 0.7 m off along a corridor at a 4 % scale error,
    believed to 3 cm; the marks of the door it came to closed the room."""
    start = Pose2D(1.0, 1.2, math.radians(20))
    localiser, first = _matched(hall, start, start)
    assert first.accepted
    slip = 0.25
    ahead = (math.cos(start.yaw), math.sin(start.yaw))
    lost = 0
    for k in range(1, 41):  # 0.03 m a frame
        true = Pose2D(start.x + 0.03 * k * ahead[0], start.y + 0.03 * k * ahead[1], start.yaw)
        odometry = Pose2D(true.x - slip * ahead[0], true.y - slip * ahead[1], start.yaw)
        match = _scan_match(hall, localiser, true, odometry)
        lost += match.predicted_quality < LOST_FIT
        localiser.accept(match)
    assert lost <= 2  # the prediction fits fairly: a lost estimate's widening is not it
    assert localiser.correction.compose(odometry).distance_to(true) < 0.1


def test_a_large_correction_is_taken_only_once_views_apart_agree_on_it(hall) -> None:
    """Turning on the spot towards a table moved since the map was made, frame after frame
    fitted far better 0.35 m off than at the estimate (0.1 m off the truth); three such
    frames within 14 degrees were taken as a relocalisation, put the robot 0.25 m off with
    the marks seen a moment before inside its footprint, and it stood for 800 s (mrb-07
    under realistic). One view seen again is one piece of evidence: the matches must agree
    from views 30 degrees or 0.1 m apart."""
    true = Pose2D(6.5, 1.8, math.radians(150))
    localiser, first = _matched(hall, true, true)
    assert first.accepted
    fixed = localiser.correction

    def view(turned: float) -> Match:
        """A match from `turned` degrees further round that puts the robot 0.35 m west."""
        odometry = Pose2D(true.x, true.y, true.yaw + math.radians(turned))
        west = Pose2D(odometry.x - 0.35, odometry.y, odometry.yaw)
        return dataclasses.replace(
            first, correction=west.compose(odometry.inverse()), odometry=odometry,
            jump=(0.35, 0.0), quality=0.8, predicted_quality=0.2, peak_gain=0.0, turn_gain=0.0,
        )  # fmt: skip

    for k in range(1, 8):  # 4 degrees a frame: one view
        localiser.accept(view(4.0 * k))
    assert localiser.correction == fixed
    for turned in (55.0, 90.0):  # with the first, three views 30 degrees apart
        localiser.accept(view(turned))
    taken = localiser.correction.compose(true)
    assert taken.distance_to(Pose2D(true.x - 0.35, true.y, true.yaw)) < 1e-6, taken


def test_scans_that_fit_badly_widen_the_position_only_as_the_base_travels(hall) -> None:
    """A scan lying badly on the map at the prediction widens the search (the estimate may
    have drifted off). Turning on the spot towards tables moved since the map was made,
    ten such frames widened an estimate 2.5 cm off to 0.15 m, and matches fitting half the
    points dragged it 0.3 m into a table (tea-09 start 3, realistic-navigation). A base
    that has not moved cannot have lost its position; its heading still widens."""
    true = Pose2D(6.5, 1.8, math.radians(150))

    def widened(step_xy: float, step_deg: float) -> DepthScanLocaliser:
        localiser, first = _matched(hall, true, true)
        assert first.accepted and localiser.fixed
        before = localiser.variance_yaw
        for k in range(1, 11):
            odometry = Pose2D(true.x - step_xy * k, true.y, true.yaw + math.radians(step_deg * k))
            unfitting = dataclasses.replace(
                first, accepted=False, odometry=odometry, correction=localiser.correction,
                predicted_quality=0.1, quality=0.2, peak_gain=0.0, turn_gain=0.0,
            )  # fmt: skip
            localiser.accept(unfitting)
        assert localiser.variance_yaw > before + 9 * math.radians(1.0) ** 2
        return localiser

    assert math.sqrt(widened(0.0, 10.0).variance_xy) < 0.06  # turning on the spot
    assert math.sqrt(widened(0.1, 0.0).variance_xy) > 0.15  # driving 0.5 m/s


def test_a_start_that_fits_is_not_thrown_off_by_one_view_of_moved_furniture(hall) -> None:
    """A start given exactly fitted half of the points through furniture moved since the map
    was made, and the first view 0.81 of them 0.64 m off; taken whole at once, it put a robot
    that knew where it was 0.64 m off (mrb-09 start 1, realistic-navigation). A large first
    match is taken whole only where the start cannot be right; otherwise it needs three
    matches that agree from views apart, as any large correction (the unknown start's
    spread excuses no view seen again)."""
    true = Pose2D(6.5, 1.8, math.radians(150))
    grid = build_map(hall).grid
    _, first = _matched(hall, true, true)

    def view(turned: float, start_fit: float = 0.5) -> Match:
        """A match from `turned` degrees round that puts the robot 0.6 m west."""
        odometry = Pose2D(true.x, true.y, true.yaw + math.radians(turned))
        west = Pose2D(odometry.x - 0.6, odometry.y, odometry.yaw)
        return dataclasses.replace(
            first, correction=west.compose(odometry.inverse()), odometry=odometry,
            jump=(0.6, 0.0), quality=0.85, predicted_quality=start_fit, accepted=True,
            spread=0.0, peak_gain=0.0, turn_gain=0.0, along_unobserved=False,
        )  # fmt: skip

    localiser = DepthScanLocaliser(grid)
    for k in range(7):  # 4 degrees a frame: one view
        localiser.accept(view(4.0 * k))
    assert localiser.correction == Pose2D(0.0, 0.0, 0.0) and not localiser.fixed
    for turned in (55.0, 90.0):  # with the first, three views 30 degrees apart
        localiser.accept(view(turned))
    taken = localiser.correction.compose(true)
    assert localiser.fixed and taken.distance_to(Pose2D(true.x - 0.6, true.y, 0.0)) < 1e-6
    # A start that cannot be right (it fits a tenth of the points) is corrected at once.
    lost = DepthScanLocaliser(grid)
    lost.accept(view(0.0, start_fit=0.1))
    assert lost.fixed and lost.correction.compose(true).distance_to(taken) < 1e-6


def test_the_search_is_widened_for_a_better_fit_elsewhere_only_once_views_apart_agree(
    hall,
) -> None:
    """The position's widening counts its three agreeing fits as a large correction does:
    in mrb-07 (realistic) one view of a moved table, seen again frame after frame, widened
    the search to 0.37 m and the jump it then allowed was taken."""
    true = Pose2D(6.5, 1.8, math.radians(150))
    localiser, first = _matched(hall, true, true)
    assert first.accepted

    def view(turned: float) -> Match:
        """A match at the estimate whose scan alone fits far better 0.3 m west."""
        odometry = Pose2D(true.x, true.y, true.yaw + math.radians(turned))
        west = Pose2D(odometry.x - 0.3, odometry.y, odometry.yaw)
        return dataclasses.replace(
            first, correction=localiser.correction, odometry=odometry, jump=(0.0, 0.0),
            spread=0.0, peak_offset=0.3, peak_gain=0.5,
            peak_correction=west.compose(odometry.inverse()), turn_gain=0.0,
        )  # fmt: skip

    for k in range(1, 8):  # 4 degrees a frame: one view
        localiser.accept(view(4.0 * k))
    assert math.sqrt(localiser.variance_xy) < 0.1
    for turned in (55.0, 90.0):  # with the first, three views 30 degrees apart
        localiser.accept(view(turned))
    assert math.sqrt(localiser.variance_xy) >= 0.6 - 1e-9  # widened to twice the offset


def test_a_corridor_match_and_a_capped_correction_leave_the_position_uncertain(hall) -> None:
    """Two rules of the variance: a corridor match observes nothing along the corridor, so
    it does not shrink the position's variance; a correction capped at 5 cm per update
    leaves what it did not apply in the variance, so the next search is not narrowed past
    it."""
    true = Pose2D(6.5, 1.8, math.radians(150))
    localiser, first = _matched(hall, true, true)
    assert first.accepted
    localiser.variance_xy = 0.2**2  # uncertain: the gain takes a match nearly whole
    moved = Pose2D(true.x - 0.15, true.y, true.yaw)  # past the update gate
    off = Pose2D(moved.x + 0.2, moved.y, moved.yaw)  # a match 0.2 m off (not a large one)
    match = dataclasses.replace(
        first, correction=off.compose(moved.inverse()), odometry=moved, jump=(0.2, 0.0),
        peak_gain=0.0, along_unobserved=True,
    )  # fmt: skip
    before = localiser.variance_xy
    localiser.accept(match)
    assert localiser.variance_xy >= before  # the corridor match shrank nothing
    localiser.variance_xy = 0.2**2
    again = Pose2D(moved.x - 0.15, moved.y, moved.yaw)
    off = Pose2D(again.x + 0.2, again.y, again.yaw)
    capped = dataclasses.replace(
        match, correction=off.compose(again.inverse()), odometry=again, along_unobserved=False
    )
    held = localiser.correction.compose(again)
    localiser.accept(capped)
    assert localiser.correction.compose(again).distance_to(held) <= 0.05 + 1e-6  # capped
    assert math.sqrt(localiser.variance_xy) > 0.1  # the rest, about 0.14 m, still uncertain


def test_a_first_match_that_fits_no_better_than_the_start_given_is_not_taken_whole(
    hall,
) -> None:
    """The first confident match of a mission is taken whole (a start given half a metre
    off), but only if it fits clearly better than the start: one reading of furniture moved
    since the map was made fits about as well, and taken whole put the robot 0.24 m off a
    start given exactly (mrb-04, realistic-navigation)."""
    stale = _moved(hall, ("cabinet", "sofa"), -0.2)
    true = Pose2D(3.5, 1.4, math.radians(90))  # the moved sofa and cabinet before the wall
    localiser = DepthScanLocaliser(build_map(hall).grid)
    sim = Simulator(stale, start=true, robot=RobotSpec(radius=0.3))
    scan = _to_base(depth_points(sim.camera.capture_depth(4), true, band=(0.08, 1.2)).scan, true)
    match = match_scan(
        localiser.field, scan, true, localiser.correction, localiser.settings, prior=False
    )
    assert match.accepted and match.jump[0] > 0.1, match
    localiser.accept(match)
    assert localiser.correction.compose(true).distance_to(true) <= 0.05 + 1e-9  # one capped step


def _moved(world, ids: tuple[str, ...], dy: float):
    """`world` with the furniture `ids` moved `dy` m along y since its map was made."""
    return dataclasses.replace(
        world,
        solids=tuple(
            dataclasses.replace(s, box=dataclasses.replace(s.box, y=s.box.y + dy))
            if s.id in ids
            else s
            for s in world.solids
        ),
    )


def test_a_robot_that_cut_a_corner_by_a_door_still_gets_through() -> None:
    """In the office's Meeting Room A, squeezed between a chair and the door's jamb (where
    the follower cut the corner in a bench episode), facing any of these ways: the arcs
    the follower steers come nearer the jamb. It must rejoin the path slowly and get
    through, not turn left and right on the spot until the goal is given up (it did so
    from 4 of 16 headings between -1.0 and 0.5 rad: these, with one that passed)."""
    from nava3_bt.sim_stubs.world_file import load_world

    office = load_world("office")
    for yaw in (-0.7, -0.6, -0.2, -0.1, 0.3):
        rig = Rig(office, start=Pose2D(4.987, 6.788, float(yaw)))
        status = rig.go((6.5, 5.3), 20.0)
        assert status == Status.SUCCESS, (yaw, rig.messages[-3:])
        assert rig.sim.base.contacts == 0, yaw


def test_a_path_planned_between_two_mapped_faces_passes_the_arcs_with_both_faces_marked() -> None:
    """In the office, between the tea room's counter and the wall below it, the planner's
    path keeps its 0.4 m from both. Depth marks each face a cell outside the map (half of a
    face's points fall beyond its cell): the arcs the follower drives along that path must
    still pass, or the robot turns on the spot there until it gives the goal up (the coffee
    mission, realistic-navigation: 502 s against 45 s under ideal)."""
    from nava3_bt.navigation.drive import ARC_MARGIN
    from nava3_bt.sim_stubs.world_file import load_world

    rig = Rig(load_world("office"), start=Pose2D(12.2, 6.82, 0.0))
    path = rig.drive.planner.plan((12.2, 6.82), (13.4, 6.82))
    assert path is not None
    squeezed = [p for p in path if 12.7 <= p[0] <= 13.3]
    grid = rig.map.grid
    assert squeezed and all(  # the squeeze: as near both faces as the planner goes
        grid.clearance[grid.frame.cell_of(*p)] < 0.45 for p in squeezed
    )
    mapped = grid.data == OCCUPIED
    faces = ndimage.binary_dilation(mapped) & ~mapped
    rows, cols = np.nonzero(faces)
    centres = grid.frame.centres_of(rows, cols)
    near = np.hypot(centres[:, 0] - 13.0, centres[:, 1] - 6.82) < 1.5
    marks = rig.layer.marks
    for row, col in zip(rows[near], cols[near], strict=True):
        marks.seen_at[row, col], marks.frames[row, col], marks.top[row, col] = 0.0, 20, 1.0
    drive = rig.drive
    drive._follower = PurePursuit(path)  # following it (the arcs' reach is its top speed)
    for (x0, y0), (x1, y1) in itertools.pairwise(squeezed):
        pose = Pose2D(x0, y0, math.atan2(y1 - y0, x1 - x0))
        solids = drive._solids_near(pose, 0.0)
        clearance = drive._arc_clearance(pose, 0.3, 0.0, 5.0, solids)
        assert clearance >= drive.robot_radius + ARC_MARGIN, (pose, clearance)
    rig.compute.shutdown()


def _matched(world, true: Pose2D, believed: Pose2D):
    world_map = build_map(world)
    sim = Simulator(world, start=true, robot=RobotSpec(radius=0.3))
    points = depth_points(sim.camera.capture_depth(4), true, band=(0.08, 1.2))
    localiser = DepthScanLocaliser(world_map.grid)
    scan = _to_base(points.scan, true)
    match = match_scan(
        localiser.field, scan, believed, localiser.correction, localiser.settings, prior=False
    )  # the first match of a mission: no motion prior yet
    localiser.accept(match)
    return localiser, match


def _scan_match(world, localiser: DepthScanLocaliser, true: Pose2D, odometry: Pose2D):
    """The match of the scan a robot at `true` takes, its odometry reading `odometry`, as
    the live sensing makes it (searched with the localiser's own settings)."""
    sim = Simulator(world, start=true, robot=RobotSpec(radius=0.3))
    scan = _to_base(depth_points(sim.camera.capture_depth(4), true, band=(0.08, 1.2)).scan, true)
    return match_scan(
        localiser.field, scan, odometry, localiser.correction, localiser.search_settings()
    )


def _level_frame(depth: np.ndarray) -> RGBDFrame:
    """A decimated D435 frame (160x120) from a level camera 1 m up."""
    k = CameraIntrinsics(width=160, height=120, fx=151.5, fy=151.5, cx=79.5, cy=59.5)
    optical_in_base = np.array(
        [[0.0, 0.0, 1.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 1.0], [0.0, 0.0, 0.0, 1.0]]
    )
    return RGBDFrame(
        rgb=np.zeros((120, 160, 3), np.uint8), depth=depth, intrinsics=k,
        base_from_camera=optical_in_base, timestamp=0.0,
    )  # fmt: skip


def test_the_virtual_scan_lies_on_a_wall_seen_through_range_noise() -> None:
    # A level camera 1 m up facing a wall 3 m ahead: every pixel's depth is 3 m, with a
    # D435's noise there (0.002 m at 1 m, growing with the square of range: 1.8 cm).
    rng = np.random.default_rng(3)
    depth = (3.0 + rng.standard_normal((120, 160)) * 0.002 * 9.0).astype(np.float32)
    frame = _level_frame(depth)
    scan = depth_points(frame, Pose2D(0.0, 0.0, 0.0), band=(0.08, 1.4)).scan
    assert len(scan) == 160
    # The nearest of a column's hits lies ~2 sigma short of the wall (4 cm); the scan must not.
    assert abs(float(np.median(scan[:, 0])) - 3.0) < 0.01


def test_pixels_mixed_at_a_depth_edge_mark_nothing_between_the_surfaces() -> None:
    """A person 2 m ahead before a wall 4 m ahead; at both edges of their silhouette a third
    of the rows read a depth in between (stereo's flying pixels). Marked, each edge put a
    streak of obstacles along the rays between person and wall, and the layer closed a
    corridor with them (tea-01 under realistic). A pole one pixel wide stays."""
    rng = np.random.default_rng(5)
    depth = np.full((120, 160), 4.0, np.float32)
    depth[:, 70:90] = 2.0  # the person
    depth[:, 30] = 2.5  # a pole
    depth += (rng.standard_normal((120, 160)) * 0.002 * depth * depth).astype(np.float32)
    for col in (69, 90):
        rows = rng.random(120) < 0.3
        depth[rows, col] = 2.0 + 2.0 * rng.uniform(0.1, 0.9, int(rows.sum()))
    frame = _level_frame(depth)
    points = depth_points(frame, Pose2D(0.0, 0.0, 0.0), band=(0.08, 1.4)).obstacles
    ahead = points[:, 0]
    between = (ahead > 2.1) & (ahead < 3.8) & ~((ahead > 2.4) & (ahead < 2.6))
    assert not between.any(), points[between]
    assert ((ahead > 2.4) & (ahead < 2.6)).sum() > 50  # the pole


def test_the_distance_field_is_zero_on_a_surface_between_cells() -> None:
    # A wall filling x >= 1.0 m on a 5 cm grid: its surface is a cell boundary.
    frame = GridFrame(origin_x=0.0, origin_y=0.0, resolution=0.05, width=40, height=20)
    data = np.zeros((20, 40), dtype=np.int8)
    data[:, 20:] = OCCUPIED
    field = DistanceField(OccupancyGrid(data=data, frame=frame))
    along = np.linspace(0.3, 0.7, 9)

    def at(x: float) -> np.ndarray:
        return field.at(np.stack([np.full_like(along, x), along], axis=1))

    assert np.all(at(1.0) < 0.005)  # on the surface (measured to cell centres: 2.5-5 cm)
    assert np.allclose(at(0.9), 0.1, atol=0.005)  # in front of it
    assert np.allclose(at(1.1), 0.1, atol=0.005)  # inside it counts as much as in front


def test_the_distance_fields_fit_table_scores_as_the_distance_per_cell_does() -> None:
    """The wide search scores points by a table made once per sigma: the same values as
    exp(-(distance / sigma)^2) from the distance of the cell each point lies in, off the map
    too (10 m: nothing fits)."""
    frame = GridFrame(origin_x=-1.0, origin_y=2.0, resolution=0.05, width=40, height=20)
    data = np.zeros((20, 40), dtype=np.int8)
    data[:, 20:] = OCCUPIED
    data[5:9, 3:6] = OCCUPIED
    field = DistanceField(OccupancyGrid(data=data, frame=frame))
    rng = np.random.default_rng(3)
    x = rng.uniform(-1.5, 1.5, (50, 30))  # a quarter of them off the map, either side
    y = rng.uniform(1.7, 3.3, (50, 30))
    cols, rows = np.floor((x + 1.0) / 0.05).astype(int), np.floor((y - 2.0) / 0.05).astype(int)
    inside = (cols >= 0) & (cols < 40) & (rows >= 0) & (rows < 20)
    distance = np.full(x.shape, 10.0, dtype=np.float32)
    distance[inside] = np.abs(field.signed[rows[inside], cols[inside]])
    for sigma in (0.08, 0.2):
        expected = np.exp(-((distance / sigma) ** 2))
        assert np.array_equal(field.fit(x, y, sigma=sigma), expected)
    assert (field.fit(x, y, sigma=0.08)[(x < -1.0) | (x >= 1.0)] == 0.0).all()


def test_a_drifted_start_is_corrected_within_one_scan_match(hall) -> None:
    true = Pose2D(6.5, 1.8, math.radians(150))  # facing the sofa, the cabinet and the wall
    believed = Pose2D(true.x + 0.4, true.y - 0.3, true.yaw + math.radians(10))  # 0.5 m, 10 deg
    localiser, match = _matched(hall, true, believed)
    assert match.accepted, match
    estimate = localiser.correction.compose(believed)
    assert estimate.distance_to(true) < 0.1
    assert abs(math.degrees(estimate.yaw - true.yaw)) < 2.0


class _StartedOff:
    """The sim's base, its odometry begun at `believed` instead of the true start."""

    def __init__(self, base, true: Pose2D, believed: Pose2D) -> None:
        self.base, self.offset = base, believed.compose(true.inverse())

    def pose(self) -> Pose2D:
        return self.offset.compose(self.base.pose())


def test_the_first_fix_moves_the_marks_seen_before_it(hall) -> None:
    """Before its first fix the robot places what it sees with the start pose given: a
    start 0.5 m and 10 degrees off puts the walls in the room as marks. The fix moves them
    onto the walls, where they are the map's own."""
    true = Pose2D(6.5, 1.8, math.radians(150))
    believed = Pose2D(true.x + 0.4, true.y - 0.3, true.yaw + math.radians(10))
    grid = build_map(hall).grid
    sim = Simulator(hall, start=true, robot=RobotSpec(radius=0.3))
    localiser = DepthScanLocaliser(grid)
    layer = ObstacleLayer(grid, LayerSettings(band=(0.08, 1.2)))
    compute = WorkerPool(name="compute")
    sensing = LiveSensing(
        base=LocalisedBase(_StartedOff(sim.base, true, believed), localiser),
        camera=sim.camera, compute=compute, clock=sim.clock, layer=layer,
    )  # fmt: skip
    for _ in range(3):
        compute.end_tick()
        sensing.on_tick(0)
        compute.wait_idle()
        sim.step(0.05)
    compute.shutdown()
    assert localiser.fixed and sensing.moves == 1 and sensing.frames == 1, localiser.last
    now = sim.clock.now()
    # The same frame without the move: its walls lie off the map's.
    unmoved = ObstacleLayer(grid, LayerSettings(band=(0.08, 1.2)))
    unmoved.update(sensing.last.points, now)
    phantom = int(unmoved.marked(now).sum())
    assert phantom > 30, phantom
    assert int(layer.marked(now).sum()) <= 0.1 * phantom


def test_a_robot_standing_still_is_corrected_again_only_once_it_has_moved(hall) -> None:
    """AMCL's update_min_d: a robot standing still sees the same scene again; blended in
    match after match, what moves in that scene (a person it waits for) walked the estimate
    1 m off in a bench episode. A match is applied once the odometry has moved."""
    true = Pose2D(6.5, 1.8, math.radians(150))
    localiser, first = _matched(hall, true, true)
    assert first.accepted
    fixed = localiser.correction
    # From the same spot, a scan that puts the robot 0.15 m off (as a person's points can).
    off = Pose2D(true.x + 0.15, true.y, true.yaw)
    sim = Simulator(hall, start=off, robot=RobotSpec(radius=0.3))
    points = depth_points(sim.camera.capture_depth(4), off, band=(0.08, 1.2))
    match = match_scan(localiser.field, _to_base(points.scan, off), true, fixed, localiser.settings)
    assert match.accepted and match.jump[0] > 0.1, match
    # A real base's odometry jitters at rest (half a millimetre, 0.02 degrees a frame):
    # summed over a minute it would look like travel.
    rng = np.random.default_rng(2)
    for _ in range(300):
        jitter = Pose2D(true.x + rng.normal(0, 0.0005), true.y, true.yaw + rng.normal(0, 0.0003))
        localiser.accept(dataclasses.replace(match, accepted=False, odometry=jitter))
    localiser.accept(match)
    assert localiser.correction == fixed  # standing still: not applied
    moved = Pose2D(true.x - 0.15, true.y, true.yaw)  # the odometry has moved 0.15 m
    localiser.accept(dataclasses.replace(match, odometry=moved))
    assert localiser.correction != fixed


def test_a_featureless_corridor_does_not_make_the_estimate_jump(write_world) -> None:
    world = load_world_file(write_world(CORRIDOR))
    true = Pose2D(12.0, 1.0, 0.0)  # looking down 12 m of identical walls
    believed = Pose2D(12.4, 1.15, 0.0)  # 0.4 m too far along, 0.15 m off the centre line
    localiser, _ = _matched(world, true, believed)
    estimate = localiser.correction.compose(believed)
    assert abs(estimate.x - believed.x) < 0.05  # along the corridor: not observed, not moved
    assert abs(estimate.y - true.y) < abs(believed.y - true.y)  # across it: corrected


def test_match_settings_are_checked_in_a_profile(tmp_path: Path, capsys) -> None:
    profile = tmp_path / "robot.yaml"
    source = Path(__file__).resolve().parents[1] / "drivers/robots/realman-can.yaml"
    profile.write_text(
        source.read_text() + "navigation: {localiser: depth-scan, sensing_period: 9}\n"
    )
    assert main(["robots", str(profile)]) == 2
    err = capsys.readouterr().err
    assert f"{profile}:" in err and "navigation.sensing_period: must be between" in err
    profile.write_text(source.read_text() + "navigation: {localiser: gps}\n")
    assert main(["run", "--robot", str(profile), "--instruction", "coffee"]) == 2
    assert "navigation.localiser: expected one of odometry, base, depth-scan" in (
        capsys.readouterr().err
    )


@TWO_AT_A_TIME
@pytest.mark.realtime
def test_the_can_driver_avoids_an_unmapped_box_in_a_real_time_mission(tmp_path: Path) -> None:
    conditions = tmp_path / "box.yaml"
    conditions.write_text(
        "name: box\nstale_map:\n  obstacles: [1, 1]\n  kinds: [box]\n  obstacle_size: [0.5, 0.5]\n"
    )
    mission = SimMission(
        SimMissionConfig(
            world="office",
            instruction="I want a cup of coffee",
            start=Pose2D(8.7, 5.6, 0.0),
            goal="coffee_machine",
            robot="realman-can",
            conditions=load_conditions(str(conditions)),
            settings=MissionSettings(mission_timeout=150.0),  # real time: keep it bounded
        )
    )
    assert mission.peer_robot is not None and len(mission.stale.unmapped) == 1
    box = mission.stale.unmapped[0].footprint()
    closest, first_contact = [], []
    began = time.monotonic()

    def watch(tick: int) -> None:
        pose = mission.sim.base.true_pose()
        closest.append(box.distance(Point(pose.x, pose.y)) - mission.profile.footprint_radius)
        if mission.sim.base.contacts and not first_contact:
            # What a failure must say (it is real time: a rerun need not repeat it).
            nearest = min(
                mission.world.solids, key=lambda s: s.footprint().distance(Point(pose.x, pose.y))
            )
            first_contact.append(
                f"first contact at tick {tick}, {time.monotonic() - began:.1f} s, true pose "
                f"({pose.x:.2f}, {pose.y:.2f}, {math.degrees(pose.yaw):.0f} deg), nearest solid {nearest.id}"
            )

    report = mission.run(observers=[type("Watch", (), {"on_tick": staticmethod(watch)})()])
    assert report.contacts == 0, f"{report.failure_reason}: {first_contact}"
    assert min(closest) > 0.05  # it went by the box on the way to the tea room, untouched
    assert report.success, report.failure_reason


def test_the_localised_base_keeps_the_simulator_s_truth_from_the_executive() -> None:
    from tests.driver_rig import FloorRig

    base = LocalisedBase(FloorRig().base, OdometryLocaliser())
    assert base.pose() == Pose2D(10.0, 10.0, 0.0)  # the estimate, through the localiser
    assert base.command == (0.0, 0.0, 0.0)  # the driver's other diagnostics pass through
    for truth in ("true_pose", "velocity", "clearance_at", "contacts"):
        with pytest.raises(AttributeError, match=f"'{truth}' is the simulator's truth"):
            getattr(base, truth)
