"""Each leaf alone, with stub drivers and stub models (py_trees test helpers)."""

from __future__ import annotations

import dataclasses
import math
import threading

import numpy as np
import py_trees
import pytest
from shapely.geometry import Polygon

from nava3_bt import blackboard
from nava3_bt.behaviours.approach import Approach
from nava3_bt.behaviours.approach_to_look import ApproachToLook, look_distance
from nava3_bt.behaviours.confirm_target import ConfirmTarget, shows
from nava3_bt.behaviours.decide_continue_or_switch import DecideContinueOrSwitch
from nava3_bt.behaviours.go_to_waypoint import GoToWaypoint
from nava3_bt.behaviours.guards import EStopGuard, MissionTimeout
from nava3_bt.behaviours.leaf import MissionLeaf
from nava3_bt.behaviours.look_at_target import LOOK_OFFSETS, LookAtTarget
from nava3_bt.behaviours.panoramic_scan import PanoramicScan
from nava3_bt.behaviours.point_target import PointTarget
from nava3_bt.behaviours.project_to_world import ProjectToWorld, detection_point
from nava3_bt.behaviours.reason_goal import ReasonGoal
from nava3_bt.behaviours.sample_waypoint import SampleWaypoint, UsePlannedPoint
from nava3_bt.behaviours.select_region import CLOSED_RETRIES, CLOSED_RETRY_SECONDS, SelectRegion
from nava3_bt.frames import Pose2D
from nava3_bt.mapping.room_parts import with_room_parts
from nava3_bt.mission.context import MissionSettings
from nava3_bt.models.interfaces import Decision, GoalInference, RegionOption
from nava3_bt.observations import Detection, RejectedTarget, ScanView
from tests.stubs import FixedReasoner, ScriptedPointer, make_context

Status = py_trees.common.Status
GOAL = GoalInference("cup", "cup by the window", ("East", "West"), "scripted")


@pytest.fixture
def state():
    py_trees.tests.clear_blackboard()
    client = blackboard.reset_mission_state("bring me the cup")
    yield client
    py_trees.tests.clear_blackboard()


def run(leaf, context, max_ticks: int = 2000) -> Status:
    """Tick a leaf until it finishes, letting its worker calls complete between ticks."""
    tree = py_trees.trees.BehaviourTree(root=leaf)
    for _ in range(max_ticks):
        tree.tick()
        context.models.end_tick()
        context.compute.end_tick()
        if leaf.status != Status.RUNNING:
            return leaf.status
        context.models.wait_idle(timeout=1.0)
        context.compute.wait_idle(timeout=1.0)
    return leaf.status


def test_reason_goal_writes_the_goal(state) -> None:
    ctx = make_context(reasoner=FixedReasoner(GOAL))
    assert run(ReasonGoal(name="ReasonGoal", context=ctx), ctx) == Status.SUCCESS
    assert state.goal == GOAL
    assert ctx.models.records[0].prompt == "bring me the cup"


def test_reason_goal_keeps_the_place_the_instruction_names_whatever_the_backend(state) -> None:
    ctx = make_context(reasoner=FixedReasoner(GOAL))  # a backend that says nothing of it
    state.instruction = "bring me the cup I left in the west room"
    assert run(ReasonGoal(name="ReasonGoal", context=ctx), ctx) == Status.SUCCESS
    assert state.goal.within == "West" and state.goal.target_object == "cup"


def test_reason_goal_terminate_cancels_the_pending_call(state) -> None:
    gate = threading.Event()
    reasoner = FixedReasoner(GOAL, gate=gate)
    ctx = make_context(reasoner=reasoner)
    ctx.models.latency = 5.0  # a slow remote model
    leaf = ReasonGoal(name="ReasonGoal", context=ctx)
    tree = py_trees.trees.BehaviourTree(root=leaf)
    tree.tick()
    assert leaf.status == Status.RUNNING
    call = leaf._call
    leaf.stop(Status.INVALID)  # pre-empted, as by a guard
    assert call.cancelled.is_set()
    gate.set()
    ctx.models.wait_idle(timeout=2.0)
    assert reasoner.calls == 0  # the model was never asked
    assert state.goal is None


def test_select_region_takes_ranked_unvisited_regions_then_fails_with_a_reason(state) -> None:
    ctx = make_context(settings=MissionSettings(waypoints_per_region=1))
    state.goal = GOAL
    assert run(SelectRegion(name="SelectRegion", context=ctx), ctx) == Status.SUCCESS
    assert state.region.label == "East" and state.region_waypoints_left == 1
    state.switch_region = True
    assert run(SelectRegion(name="SelectRegion2", context=ctx), ctx) == Status.SUCCESS
    assert state.region.label == "West" and state.regions_visited == ["East", "West"]
    state.switch_region = True
    assert run(SelectRegion(name="SelectRegion3", context=ctx), ctx) == Status.FAILURE
    assert state.failure_reason == "target not found after exploring 2 regions"
    assert state.search_exhausted


def test_a_region_whose_way_was_closed_is_searched_again_later(state) -> None:
    """Obstacles the map lacks closed the way into East (the drive leaves note it): the
    search goes on in West, comes back to East, its best region, once the closing is
    CLOSED_RETRY_SECONDS old, takes it at once when nothing else is left, and gives it up
    after CLOSED_RETRIES more entries."""
    north = RegionOption("North", "room", ((0.0, 10.0), (10.0, 10.0), (10.0, 12.0), (0.0, 12.0)))
    ctx = make_context(settings=MissionSettings(waypoints_per_region=1))
    ctx.regions.append(north)
    state.goal = GoalInference("cup", "cup", ("East", "West", "North"), "scripted")
    entered = []

    def select(closed: bool) -> Status:
        if closed:  # what GoToWaypoint or Approach writes when live marks close the way
            state.regions_closed = {**state.regions_closed, state.region.label: ctx.clock.now()}
        state.switch_region = True
        status = run(SelectRegion(name=f"Select{len(entered)}", context=ctx), ctx)
        if status == Status.SUCCESS:
            entered.append(state.region.label)
        return status

    assert select(closed=False) == Status.SUCCESS
    assert select(closed=True) == Status.SUCCESS  # East closed: West, not East again at once
    ctx.clock.advance(CLOSED_RETRY_SECONDS)
    assert select(closed=False) == Status.SUCCESS  # East's closing is old: back to it first
    assert select(closed=True) == Status.SUCCESS  # closed again, too recently: North
    assert select(closed=False) == Status.SUCCESS  # nothing else left: East at once
    assert entered == ["East", "West", "East", "North", "East"]
    assert CLOSED_RETRIES == 2  # East has had both its retries
    assert select(closed=True) == Status.FAILURE
    assert state.failure_reason == "target not found after exploring 5 regions"
    assert state.regions_visited == entered


def test_sample_waypoint_is_free_reachable_and_inside_the_region(state) -> None:
    ctx = make_context()
    state.region = ctx.regions[1]
    state.region_waypoints_left = 2
    for k in range(5):
        assert run(SampleWaypoint(name=f"Sample{k}", context=ctx), ctx) == Status.SUCCESS
        x, y = state.waypoint
        assert 5.0 <= x <= 10.0 and ctx.planner.is_traversable((x, y))
    assert (
        run(UsePlannedPoint(name="UsePlanned", context=ctx), ctx) == Status.FAILURE
    )  # none planned
    state.planned_point = (6.0, 6.0)
    assert run(UsePlannedPoint(name="UsePlanned2", context=ctx), ctx) == Status.SUCCESS
    assert state.waypoint == (6.0, 6.0) and state.planned_point is None


def test_go_to_waypoint_arrives_and_stops(state) -> None:
    ctx = make_context()
    state.waypoint = (7.0, 6.0)
    state.region = ctx.regions[1]
    assert run(GoToWaypoint(name="GoToWaypoint", context=ctx), ctx) == Status.SUCCESS
    pose = ctx.base.pose()
    assert math.dist((pose.x, pose.y), (7.0, 6.0)) <= 0.2
    assert ctx.base.stopped


def test_go_to_waypoint_terminate_stops_the_base(state) -> None:
    ctx = make_context()
    state.waypoint = (8.0, 8.0)
    leaf = GoToWaypoint(name="GoToWaypoint", context=ctx)
    tree = py_trees.trees.BehaviourTree(root=leaf)
    for _ in range(20):
        tree.tick()
        ctx.compute.end_tick()
        ctx.compute.wait_idle(timeout=1.0)
    assert leaf.status == Status.RUNNING and not ctx.base.stopped
    leaf.stop(Status.INVALID)
    assert ctx.base.stopped


def test_unreachable_waypoint_fails_with_a_reason(state) -> None:
    ctx = make_context()
    state.waypoint = (-5.0, -5.0)  # off the map
    state.region = ctx.regions[0]
    assert run(GoToWaypoint(name="GoToWaypoint", context=ctx), ctx) == Status.FAILURE
    assert state.failure_reason.startswith("no path to")
    assert state.history[-1].outcome.startswith("no path to")


def test_panoramic_scan_covers_360_degrees_with_the_pose_at_each_capture(state) -> None:
    ctx = make_context(settings=MissionSettings(views_per_scan=6))
    assert run(PanoramicScan(name="PanoramicScan", context=ctx), ctx) == Status.SUCCESS
    yaws = sorted(math.degrees(v.pose.yaw) % 360 for v in state.scan)
    assert len(state.scan) == 6 and ctx.camera.captures == 6
    gaps = np.diff([*yaws, yaws[0] + 360])
    assert np.allclose(gaps, 60.0, atol=3.0)
    assert ctx.base.stopped


def _scan(ctx, views: int = 3) -> list[ScanView]:
    return [ScanView(frame=ctx.camera.capture(), pose=Pose2D(1.0, 1.0, 0.0)) for _ in range(views)]


def test_point_target_retries_garbage_then_tries_the_next_view(state) -> None:
    pointer = ScriptedPointer(
        ["I think it is over there", "[(1, 2", "[(320.0, 240.0), (330.0, 250.0)]"]
    )
    ctx = make_context(pointer=pointer, settings=MissionSettings(point_retries=1))
    state.goal, state.scan = GOAL, _scan(ctx)
    assert run(PointTarget(name="PointTarget", context=ctx), ctx) == Status.SUCCESS
    detection = state.detection
    assert detection.view_index == 1  # view 0: two unreadable replies, then view 1 answered
    assert detection.points == ((320.0, 240.0), (330.0, 250.0))
    # Every view is asked (view 2 too): claims are compared across the scan before one is used.
    assert len(pointer.asked) == 4 and set(pointer.asked) == {"cup by the window"}


def test_point_target_fails_when_no_view_shows_the_target(state) -> None:
    ctx = make_context(pointer=ScriptedPointer(["[]"]))
    state.goal, state.scan = GOAL, _scan(ctx, views=4)
    assert run(PointTarget(name="PointTarget", context=ctx), ctx) == Status.FAILURE
    assert state.failure_reason == "cup not seen in 4 views (4 said not visible)"
    assert [r.outcome for r in ctx.models.records] == ["refused"] * 4  # each refusal recorded


class CheckingPointer(ScriptedPointer):
    """Points from a script and answers the presence question from another."""

    verifies = True

    def __init__(self, replies: list[str], answers: list[str]) -> None:
        super().__init__(replies)
        self.answers = list(answers)

    def verify(self, frame, query):
        return self.answers.pop(0)


def _turning_scan(ctx, views: int) -> list[ScanView]:
    """Views from one spot, turned 360/views degrees apart, as a real scan is."""
    return [
        ScanView(frame=ctx.camera.capture(), pose=Pose2D(1.0, 1.0, 2 * math.pi * k / views))
        for k in range(views)
    ]


def test_a_pointer_that_points_in_every_view_is_not_believed(state) -> None:
    # The same pixel in four views turned 90 degrees apart: four places 2.8 m apart.
    ctx = make_context(pointer=ScriptedPointer(["[(320.0, 240.0)]"]))
    state.goal, state.scan = GOAL, _turning_scan(ctx, 4)
    assert run(PointTarget(name="PointTarget", context=ctx), ctx) == Status.FAILURE
    assert state.failure_reason == "cup not seen in 4 views (4 inconsistent detections)"
    assert [r.outcome for r in ctx.models.records] == ["inconsistent"] * 4
    assert state.detection is None


def test_a_detection_is_used_only_once_the_presence_check_says_yes(state) -> None:
    pointer = CheckingPointer(["[]", "[(320.0, 240.0)]", "[]", "[(100.0, 200.0)]"], ["no", "Yes."])
    ctx = make_context(pointer=pointer)
    state.goal, state.scan = GOAL, _turning_scan(ctx, 4)
    assert run(PointTarget(name="PointTarget", context=ctx), ctx) == Status.SUCCESS
    assert state.detection.view_index == 3  # view 1's claim was checked and denied
    outcomes = [(r.method, r.outcome) for r in ctx.models.records]
    assert outcomes[-2:] == [("verify", "absent"), ("verify", "present")]
    assert outcomes.count(("point", "refused")) == 2


def test_verification_can_be_switched_off_in_the_settings(state) -> None:
    pointer = CheckingPointer(["[(320.0, 240.0)]", "[]"], [])
    ctx = make_context(pointer=pointer, settings=MissionSettings(verify_detections=False))
    state.goal, state.scan = GOAL, _turning_scan(ctx, 2)
    assert run(PointTarget(name="PointTarget", context=ctx), ctx) == Status.SUCCESS
    assert [r.method for r in ctx.models.records] == ["point", "point"]


def _detection(ctx, pose: Pose2D, points, depth: np.ndarray | None = None) -> Detection:
    frame = ctx.camera.capture()
    if depth is not None:
        frame = type(frame)(**{**frame.__dict__, "depth": depth})
    return Detection(
        view=ScanView(frame, pose), view_index=0, points=tuple(points), query="cup", raw_reply=""
    )


def test_project_to_world_is_the_papers_transform(state) -> None:
    ctx = make_context()
    k = ctx.camera.intrinsics
    # A level camera 1 m up, 2 m from a wall; a pixel 303 px right of centre is 1 m to the right.
    state.detection = _detection(
        ctx, Pose2D(1.0, 2.0, math.pi / 2), [(k.cx + 303, k.cy - 10), (k.cx + 303, k.cy + 10)]
    )
    assert run(ProjectToWorld(name="ProjectToWorld", context=ctx), ctx) == Status.SUCCESS
    # Facing +y: forward 2 m -> y + 2; camera-right 1 m -> x + 1.
    assert state.target_position == pytest.approx((2.0, 4.0), abs=1e-6)


def test_project_to_world_reads_around_depth_holes_and_fails_without_depth(state) -> None:
    ctx = make_context()
    k = ctx.camera.intrinsics
    depth = np.full((k.height, k.width), 3.0, np.float32)
    depth[236:243, 331:340] = np.nan  # a hole right where the points are
    state.detection = _detection(
        ctx, Pose2D(0.0, 0.0, 0.0), [(k.cx - 5, k.cy), (k.cx + 5, k.cy)], depth
    )
    assert run(ProjectToWorld(name="ProjectToWorld", context=ctx), ctx) == Status.SUCCESS
    assert state.target_position == pytest.approx((3.0, 0.0), abs=1e-6)
    state.detection = _detection(
        ctx, Pose2D(0.0, 0.0, 0.0), [(k.cx, k.cy)], np.full((k.height, k.width), np.nan, np.float32)
    )
    assert run(ProjectToWorld(name="ProjectToWorld2", context=ctx), ctx) == Status.FAILURE
    assert state.failure_reason == "no valid depth at the pointed target"


def _close_look(state, replies: list[str], wall: float = 1.0, row: float = 239.0):
    """A cup seen from (1, 1) facing +x at pixel (335, `row`) on a wall `wall` m ahead; the
    robot then 0.7 m short of it (the stand-off), LookAtTarget's views from there, then
    ConfirmTarget with the pointer's `replies`."""
    ctx = make_context(pointer=ScriptedPointer(replies))
    ctx.camera.depth = wall
    state.goal = GOAL
    state.detection = _detection(ctx, Pose2D(1.0, 1.0, 0.0), [(335.0, row)])
    assert run(ProjectToWorld(name="ProjectToWorld", context=ctx), ctx) == Status.SUCCESS
    tx, ty = state.target_position
    ctx.base._pose = Pose2D(tx - 0.7, ty, 0.3)  # Approach's end, not yet quite facing it
    assert run(LookAtTarget(name="LookAtTarget", context=ctx), ctx) == Status.SUCCESS
    yaws = [v.pose.yaw for v in state.close_views]
    assert yaws == pytest.approx(list(LOOK_OFFSETS), abs=0.05)  # facing it, then either side
    return ctx, run(ConfirmTarget(name="ConfirmTarget", context=ctx), ctx)


def test_a_target_the_pointer_points_at_again_close_by_is_confirmed(state) -> None:
    ctx, status = _close_look(state, ["[]", "[(335.0, 239.0)]"])
    assert status == Status.SUCCESS
    assert [r.outcome for r in ctx.models.records] == ["refused", "confirmed"]
    assert state.rejected_targets == []


def test_a_confirmed_target_is_placed_where_the_close_look_points(state) -> None:
    """From afar the cup was placed 0.3 m short of where it stands (from across a room the
    depth and the pose are the worse: bal-10); the close look points at it, and the target
    is placed there, for the Approach after it."""
    k = make_context().camera.intrinsics
    centre = f"[({k.cx}, {k.cy})]"  # the image's centre: what is straight ahead
    ctx = make_context(pointer=ScriptedPointer([centre]))
    ctx.camera.depth = 1.0
    state.goal = GOAL
    state.detection = _detection(ctx, Pose2D(1.0, 1.0, 0.0), [(k.cx, k.cy)])
    assert run(ProjectToWorld(name="ProjectToWorld", context=ctx), ctx) == Status.SUCCESS
    far = state.target_position
    ctx.base._pose = Pose2D(far[0] - 0.7, far[1], 0.0)
    ctx.camera.depth = 1.0  # the cup's face: 1.0 m ahead of the robot, 0.3 m beyond `far`
    assert run(LookAtTarget(name="LookAtTarget", context=ctx), ctx) == Status.SUCCESS
    assert run(ConfirmTarget(name="ConfirmTarget", context=ctx), ctx) == Status.SUCCESS
    assert [r.outcome for r in ctx.models.records] == ["confirmed"]
    assert state.target_position == pytest.approx((far[0] + 0.3, far[1]), abs=0.02)


def test_a_target_not_there_close_by_is_rejected_and_not_approached_again(state) -> None:
    ctx, status = _close_look(state, ["[]"])
    assert status == Status.FAILURE
    assert state.failure_reason == (
        "cup not confirmed close by at (2.00, 1.00) in 3 views (3 said not visible)"
    )
    assert state.rejected_targets == [
        RejectedTarget("cup by the window", (2.0, 1.0), state.failure_reason)
    ]
    # The next scan's pointer claims the same place from afar: not acted on again.
    ctx = make_context(pointer=ScriptedPointer(["[(335.0, 239.0)]", "[]"]))
    ctx.camera.depth = 1.0
    state.scan = [ScanView(ctx.camera.capture(), Pose2D(1.0, 1.0, 0.0))]
    assert run(PointTarget(name="PointTarget", context=ctx), ctx) == Status.FAILURE
    assert (
        state.failure_reason == "cup not seen in 1 views (1 where a close look found none before)"
    )


def test_a_pointer_pointing_elsewhere_close_by_rejects_the_target(state) -> None:
    # The target was projected at 1 m; close by, every reply points at the wall, 3 m off.
    ctx = make_context(pointer=ScriptedPointer(["[(335.0, 239.0)]"]))
    state.goal = GOAL
    ctx.camera.depth = 1.0
    state.detection = _detection(ctx, Pose2D(1.0, 1.0, 0.0), [(335.0, 239.0)])
    assert run(ProjectToWorld(name="ProjectToWorld", context=ctx), ctx) == Status.SUCCESS
    assert run(LookAtTarget(name="LookAtTarget", context=ctx), ctx) == Status.SUCCESS
    ctx.camera.depth = 4.0
    state.close_views = [
        ScanView(ctx.camera.capture(), v.pose) for v in state.close_views
    ]  # what the views show: the wall 4 m away, nothing at the target
    assert run(ConfirmTarget(name="ConfirmTarget", context=ctx), ctx) == Status.FAILURE
    assert [r.outcome for r in ctx.models.records] == ["elsewhere"] * 3
    assert "3 pointed elsewhere" in state.failure_reason


def test_a_target_out_of_the_close_views_or_unreadable_replies_leave_the_approach(state) -> None:
    # A cup on the floor 0.7 m ahead of a level camera 1 m up: below the image from there.
    ctx, status = _close_look(state, ["[]"], wall=3.0, row=239.0 + 606.0 / 3.0)
    assert status == Status.SUCCESS and ctx.models.records == []
    assert state.target_position == pytest.approx((4.0, 1.0), abs=1e-6)
    # A cup in view: replies nobody can read confirm and reject nothing.
    ctx, status = _close_look(state, ["no idea"], wall=1.0)
    assert status == Status.SUCCESS and state.rejected_targets == []
    assert [r.outcome for r in ctx.models.records] == ["unreadable"] * 3


def test_a_look_no_nearer_than_the_scan_that_found_the_target_rejects_nothing(state) -> None:
    # The way to a look pose was closed: the looks are taken where the robot stands, 2 m
    # from the target, no closer than the scan that found it (a small cup found once from
    # there is easily missed three times from there).
    ctx = make_context(pointer=ScriptedPointer(["[]"]))
    ctx.camera.depth = 2.0
    state.goal = GOAL
    state.detection = _detection(ctx, Pose2D(1.0, 1.0, 0.0), [(335.0, 239.0)])
    assert run(ProjectToWorld(name="ProjectToWorld", context=ctx), ctx) == Status.SUCCESS
    assert run(LookAtTarget(name="LookAtTarget", context=ctx), ctx) == Status.SUCCESS
    leaf = ConfirmTarget(name="ConfirmTarget", context=ctx)
    assert run(leaf, ctx) == Status.SUCCESS
    assert ctx.models.records == [] and state.rejected_targets == []
    assert leaf.feedback_message == "cup not checkable close by (3 out of view or too far); kept"


def test_a_target_found_close_by_is_looked_at_from_there_and_one_miss_keeps_it(state) -> None:
    """Found from 1.2 m, where a look already counts: no drive, the robot only turns. One
    "not visible" (a pointer misses a small cup often) and unreadable replies reject nothing."""
    ctx = make_context(pointer=ScriptedPointer(["[]", "no idea"]))
    ctx.camera.depth = 1.2
    state.goal = GOAL
    state.detection = _detection(ctx, Pose2D(1.0, 1.0, 0.0), [(335.0, 239.0)])
    assert run(ProjectToWorld(name="ProjectToWorld", context=ctx), ctx) == Status.SUCCESS
    assert run(ApproachToLook(name="ApproachToLook", context=ctx), ctx) == Status.SUCCESS
    pose = ctx.base.pose()
    assert (pose.x, pose.y) == pytest.approx((1.0, 1.0))
    assert run(LookAtTarget(name="LookAtTarget", context=ctx), ctx) == Status.SUCCESS
    assert run(ConfirmTarget(name="ConfirmTarget", context=ctx), ctx) == Status.SUCCESS
    assert [r.outcome for r in ctx.models.records] == ["refused", "unreadable", "unreadable"]
    assert state.rejected_targets == []


def test_a_low_target_is_checked_from_where_the_camera_can_see_it(state) -> None:
    """A bag 0.3 m up, 3 m ahead of a level camera 1 m up: from the 0.7 m stand-off it is
    below the image, so the close look is made from about 2 m, where it is in view."""
    ctx = make_context(pointer=ScriptedPointer(["[]"]))
    ctx.camera.depth = 3.0
    state.goal = GOAL
    state.detection = _detection(ctx, Pose2D(1.0, 1.0, 0.0), [(335.0, 239.0 + 606.0 * 0.7 / 3.0)])
    point, _ = detection_point(state.detection)
    assert point == pytest.approx((4.0, 1.0, 0.3), abs=1e-6)
    frame = state.detection.view.frame
    assert look_distance(point, frame, 0.7) == pytest.approx(1.95, abs=0.05)
    assert look_distance(np.array([4.0, 1.0, 1.0]), frame, 0.7) == pytest.approx(0.7)
    assert run(ProjectToWorld(name="ProjectToWorld", context=ctx), ctx) == Status.SUCCESS
    assert run(ApproachToLook(name="ApproachToLook", context=ctx), ctx) == Status.SUCCESS
    pose = ctx.base.pose()
    assert 1.95 + 0.2 - 0.1 <= math.dist((pose.x, pose.y), (4.0, 1.0)) <= 1.95 + 0.5 + 0.1
    assert run(LookAtTarget(name="LookAtTarget", context=ctx), ctx) == Status.SUCCESS
    assert all(shows(v.pose, v.frame, point) for v in state.close_views)
    # The pointer says it is not there: the bag is rejected (from 0.7 m nothing was checkable).
    assert run(ConfirmTarget(name="ConfirmTarget", context=ctx), ctx) == Status.FAILURE
    assert "3 said not visible" in state.failure_reason


def test_a_claim_outside_the_place_the_instruction_named_is_another_object(state) -> None:
    """ "The cup in West": a cup the pointer finds in East, seen through the door, is not it."""
    ctx = make_context(pointer=ScriptedPointer(["[(335.0, 239.0)]"]))
    state.goal = dataclasses.replace(GOAL, within="West")
    # From (4, 5) facing +x and -x, the wall 2 m away: East at (6, 5), West at (2, 5).
    state.scan = [
        ScanView(ctx.camera.capture(), Pose2D(4.0, 5.0, 0.0)),
        ScanView(ctx.camera.capture(), Pose2D(4.0, 5.0, math.pi)),
    ]
    assert run(PointTarget(name="PointTarget", context=ctx), ctx) == Status.SUCCESS
    assert state.detection.view_index == 1
    assert [r.outcome for r in ctx.models.records] == ["outside the place named", "points"]
    state.scan = state.scan[:1]
    assert run(PointTarget(name="PointTarget2", context=ctx), ctx) == Status.FAILURE
    assert state.failure_reason == "cup not seen in 1 views (1 outside West)"


def test_approach_ends_within_a_metre_facing_the_target(state) -> None:
    ctx = make_context()
    state.target_position = (6.0, 7.0)
    assert run(Approach(name="Approach", context=ctx), ctx) == Status.SUCCESS
    pose = ctx.base.pose()
    assert math.dist((pose.x, pose.y), (6.0, 7.0)) <= 1.0
    bearing = math.atan2(7.0 - pose.y, 6.0 - pose.x)
    assert abs(math.remainder(bearing - pose.yaw, math.tau)) < 0.1
    assert ctx.base.stopped


def test_a_large_room_without_finer_regions_is_searched_part_by_part(state) -> None:
    hall = RegionOption("Hall", "room", ((0.0, 0.0), (10.0, 0.0), (10.0, 5.0), (0.0, 5.0)))
    regions = with_room_parts([hall])
    parts = [r for r in regions if r.level == "part"]
    assert [p.label for p in parts] == [
        "Hall (part 1 of 3)",
        "Hall (part 2 of 3)",
        "Hall (part 3 of 3)",
    ]
    assert sum(Polygon(p.polygon).area for p in parts) == pytest.approx(50.0)
    ctx = make_context(regions=regions)  # the robot stands at (1, 1), in part 1
    state.goal = GoalInference("cup", "cup", ("Hall",), "scripted")
    entered = []
    for k in range(3):
        assert run(SelectRegion(name=f"SelectRegion{k}", context=ctx), ctx) == Status.SUCCESS
        entered.append(state.region.label)
        state.switch_region = True  # this part seen: the decision leaf says switch
        ctx.base._pose = Pose2D(*Polygon(state.region.polygon).centroid.coords[0], 0.0)
    assert entered == [p.label for p in parts]  # nearest first, then on along the room
    assert run(SelectRegion(name="SelectRegionEnd", context=ctx), ctx) == Status.FAILURE
    assert state.failure_reason == "target not found after exploring 3 regions"
    # The reasoner ranks the map's rooms; a room small enough for one scan is not split.
    small = RegionOption("Nook", "room", ((0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)))
    assert with_room_parts([small]) == [small]


@pytest.mark.parametrize(
    ("action", "left", "switch"),
    [("continue", 1, False), ("continue", 0, True), ("switch", 2, True)],
)
def test_decide_continue_or_switch(state, action: str, left: int, switch: bool) -> None:
    ctx = make_context(reasoner=FixedReasoner(GOAL, decision=Decision(action, "scripted")))
    state.goal, state.region, state.waypoint, state.region_waypoints_left = (
        GOAL,
        ctx.regions[1],
        (7.0, 6.0),
        left,
    )
    assert run(DecideContinueOrSwitch(name="Decide", context=ctx), ctx) == Status.SUCCESS
    assert state.switch_region is switch
    assert state.history[-1].outcome == "not seen" and state.history[-1].region == "East"


def test_estop_guard_fails_with_the_reason_and_stops_the_base(state) -> None:
    ctx = make_context()
    guard = EStopGuard(name="EStopGuard", context=ctx)
    assert run(guard, ctx) == Status.SUCCESS
    ctx.base.estop = True
    ctx.base.set_velocity(0.5, 0.0)
    assert run(EStopGuard(name="EStopGuard2", context=ctx), ctx) == Status.FAILURE
    assert state.failure_reason == "e-stop" and ctx.base.stopped


def test_mission_timeout_counts_from_its_first_tick(state) -> None:
    ctx = make_context(settings=MissionSettings(mission_timeout=1.0))
    guard = MissionTimeout(name="MissionTimeout", context=ctx)
    assert run(guard, ctx) == Status.SUCCESS
    ctx.clock.advance(1.5)
    assert run(guard, ctx) == Status.FAILURE
    assert state.failure_reason == "mission timeout after 1 s"


def test_blackboard_table_and_the_leaves_agree_both_ways() -> None:
    """Every key a behaviour declares is in the table under it, and every behaviour the
    table names declares that key: behaviours found by importing the package, not listed."""
    import importlib
    import pkgutil

    import nava3_bt.behaviours as package

    behaviours = {}
    for module in pkgutil.iter_modules(package.__path__):
        loaded = importlib.import_module(f"{package.__name__}.{module.name}")
        for value in vars(loaded).values():
            if (
                isinstance(value, type)
                and issubclass(value, py_trees.behaviour.Behaviour)
                and value.__module__ == loaded.__name__
                and hasattr(value, "READS")
                and value is not MissionLeaf
            ):
                behaviours[value.__name__] = value
    missing = {
        cls.__name__ for cls in MissionLeaf.__subclasses__() if cls.__name__ not in behaviours
    }
    assert not missing, missing
    pseudo = {"runner", "every leaf"}
    for spec in blackboard.KEYS:
        writers = {n for n, cls in behaviours.items() if spec.name in cls.WRITES}
        readers = {n for n, cls in behaviours.items() if spec.name in cls.READS}
        assert set(spec.writers) - pseudo == writers, (spec.name, spec.writers, writers)
        assert set(spec.readers) - pseudo == readers, (spec.name, spec.readers, readers)
    declared = {k for cls in behaviours.values() for k in (*cls.READS, *cls.WRITES)}
    assert declared <= blackboard.KEY_NAMES
    assert len(behaviours) >= 15


def test_every_key_starts_each_mission_at_its_table_value() -> None:
    client = blackboard.reset_mission_state("bring me a cup")
    client.regions_visited.append("Tea Room")
    blackboard.reset_mission_state("again")
    for spec in blackboard.KEYS:
        expected = "again" if spec.name == "instruction" else spec.initial
        assert blackboard.mission_value(spec.name) == expected, spec.name


def _jam_turning(ctx) -> None:
    """The stub base drives but never turns (a jammed wheel, turn commands ignored)."""
    drive = ctx.base.set_velocity

    def no_turning(linear: float, angular: float, lateral: float = 0.0) -> None:
        drive(linear, 0.0, lateral)

    ctx.base.set_velocity = no_turning


def test_a_scan_that_cannot_turn_fails_on_its_own_timeout(state) -> None:
    ctx = make_context()
    _jam_turning(ctx)
    assert run(PanoramicScan(name="PanoramicScan", context=ctx), ctx, 5000) == Status.FAILURE
    assert state.failure_reason.startswith("could not turn to view 2/8 within 15 s")
    assert ctx.clock.now() < 20.0 and ctx.base.stopped  # not the 900 s mission timeout


def test_an_approach_that_cannot_face_the_target_fails_on_its_own_timeout(state) -> None:
    ctx = make_context()
    _jam_turning(ctx)
    state.target_position = (1.0, 1.7)  # 0.7 m to the robot's left: already at stand-off
    assert run(Approach(name="Approach", context=ctx), ctx, 5000) == Status.FAILURE
    assert state.failure_reason == "could not turn to face the target within 15 s"
    assert ctx.clock.now() < 20.0


def test_a_planner_that_raises_fails_the_leaf_with_the_reason(state) -> None:
    ctx = make_context()

    def broken(start, goal):
        raise RuntimeError("grid corrupted")

    ctx.planner.plan = broken
    state.waypoint = (7.0, 6.0)
    state.region = ctx.regions[1]
    assert run(GoToWaypoint(name="GoToWaypoint", context=ctx), ctx) == Status.FAILURE
    assert state.failure_reason == "planning failed: RuntimeError: grid corrupted"
    assert ctx.base.stopped
