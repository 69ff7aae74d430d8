"""Searching a region until its floor has been seen, and scanning where the least was seen."""

from __future__ import annotations

import math

import numpy as np
import py_trees
import pytest

from nava3_bt import blackboard
from nava3_bt.behaviours.decide_continue_or_switch import DecideContinueOrSwitch
from nava3_bt.behaviours.sample_waypoint import SampleWaypoint
from nava3_bt.frames import Pose2D
from nava3_bt.mapping.seen_floor import SeenFloor
from nava3_bt.mission.context import MissionSettings
from nava3_bt.models.interfaces import Decision, GoalInference, RegionOption
from nava3_bt.observations import ScanView
from tests.stubs import FixedReasoner, make_context
from tests.test_behaviours import run

Status = py_trees.common.Status
GOAL = GoalInference("cup", "cup", ("Small",), "scripted")


def _square(x0: float, y0: float, side: float) -> tuple[tuple[float, float], ...]:
    return ((x0, y0), (x0 + side, y0), (x0 + side, y0 + side), (x0, y0 + side))


def _scan_at(ctx, x: float, y: float, views: int = 8) -> list[ScanView]:
    return [
        ScanView(frame=ctx.camera.capture(), pose=Pose2D(x, y, 2 * math.pi * k / views))
        for k in range(views)
    ]


@pytest.fixture
def state():
    py_trees.tests.clear_blackboard()
    client = blackboard.reset_mission_state("bring me the cup")
    yield client
    py_trees.tests.clear_blackboard()


def test_a_scan_sees_the_floor_around_it_out_to_the_depth() -> None:
    ctx = make_context()  # the stub camera sees a wall 2 m ahead in every view
    seen = SeenFloor(ctx.grid)
    assert seen.coverage(_square(4.0, 4.0, 2.0)) == 0.0
    seen.mark_scan(_scan_at(ctx, 5.0, 5.0))
    assert seen.coverage(_square(4.0, 4.0, 2.0)) > 0.95  # within 1.4 m: all seen
    assert seen.coverage(_square(0.0, 0.0, 2.0)) == 0.0  # 4 m away: nothing
    whole = seen.coverage(_square(0.0, 0.0, 10.0))
    assert 0.1 < whole < 0.25  # a disc of about 2 m in a 10 m room
    assert seen.unseen_near((5.0, 5.0), 1.0) == 0 and seen.unseen_near((1.5, 1.5), 1.0) > 0


@pytest.mark.parametrize(("side", "switch"), [(2.0, True), (10.0, False)])
def test_a_region_is_left_once_its_floor_has_been_seen(state, side, switch) -> None:
    # The reasoner says continue and the budget has waypoints left: only coverage decides.
    region = RegionOption("Small", "room", _square(5.0 - side / 2, 5.0 - side / 2, side))
    reasoner = FixedReasoner(GOAL, Decision("continue", "more to see"))
    ctx = make_context(reasoner=reasoner, regions=[region])
    state.goal, state.region, state.waypoint = GOAL, region, (5.0, 5.0)
    state.region_waypoints_left = 4
    state.scan = _scan_at(ctx, 5.0, 5.0)
    assert run(DecideContinueOrSwitch(name="Decide", context=ctx), ctx) == Status.SUCCESS
    assert state.switch_region is switch


def test_the_next_waypoint_goes_where_the_least_floor_was_seen(state) -> None:
    ctx = make_context(settings=MissionSettings(seed=3))
    seen = SeenFloor(ctx.grid)
    for x in (2.0, 4.0):
        for y in (2.0, 4.0, 6.0, 8.0):
            seen.mark_scan(_scan_at(ctx, x, y))  # the west half of the room, seen
    state.seen_floor = seen
    state.region = RegionOption("Room", "room", _square(0.0, 0.0, 10.0))
    xs = []
    for k in range(5):
        state.region_waypoints_left = 2
        assert run(SampleWaypoint(name=f"Sample{k}", context=ctx), ctx) == Status.SUCCESS
        xs.append(state.waypoint[0])
    assert np.mean(xs) > 6.0  # drawn into the unseen east half
