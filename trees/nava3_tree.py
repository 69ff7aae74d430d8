"""The NavA3 tree: guards at the root, then the global policy, then the local search loop.

NavA3 (Sequence, no memory: the guards are re-checked every tick)
├── Guards (Sequence, no memory): EStopGuard, BaseHealthGuard, MissionTimeout
└── Mission (Sequence, memory)
    ├── ReasonGoal                                  global policy
    └── SearchLoop "search until found"             local policy
        └── Explore one waypoint (Sequence, memory)
            ├── SelectRegion
            ├── Choose waypoint (Selector, memory): UsePlannedPoint | SampleWaypoint
            ├── GoToWaypoint
            ├── PanoramicScan
            └── Found or decide (Selector, memory)
                ├── Localise target (Sequence, memory): PointTarget, ProjectToWorld,
                │   Confirm close by (Sequence, memory: FailureIsSuccess(ApproachToLook),
                │   LookAtTarget, ConfirmTarget), Approach
                └── Decide next (SuccessIsFailure ∘ Sequence): DecideContinueOrSwitch, PickExplorationPoint
"""

from __future__ import annotations

import py_trees

from nava3_bt.behaviours.approach import Approach
from nava3_bt.behaviours.approach_to_look import ApproachToLook
from nava3_bt.behaviours.confirm_target import ConfirmTarget
from nava3_bt.behaviours.decide_continue_or_switch import (
    DecideContinueOrSwitch,
    PickExplorationPoint,
)
from nava3_bt.behaviours.go_to_waypoint import GoToWaypoint
from nava3_bt.behaviours.guards import BaseHealthGuard, EStopGuard, MissionTimeout
from nava3_bt.behaviours.look_at_target import LookAtTarget
from nava3_bt.behaviours.panoramic_scan import PanoramicScan
from nava3_bt.behaviours.point_target import PointTarget
from nava3_bt.behaviours.project_to_world import ProjectToWorld
from nava3_bt.behaviours.reason_goal import ReasonGoal
from nava3_bt.behaviours.sample_waypoint import SampleWaypoint, UsePlannedPoint
from nava3_bt.behaviours.search_loop import SearchLoop
from nava3_bt.behaviours.select_region import SelectRegion
from nava3_bt.mission.context import MissionContext

Sequence = py_trees.composites.Sequence
Selector = py_trees.composites.Selector


def guards(context: MissionContext) -> py_trees.behaviour.Behaviour:
    return Sequence(
        name="Guards",
        memory=False,
        children=[
            EStopGuard(name="EStopGuard", context=context),
            BaseHealthGuard(name="BaseHealthGuard", context=context),
            MissionTimeout(name="MissionTimeout", context=context),
        ],
    )


def localise_target(context: MissionContext) -> py_trees.behaviour.Behaviour:
    return Sequence(
        name="Localise target",
        memory=True,
        children=[
            PointTarget(name="PointTarget", context=context),
            ProjectToWorld(name="ProjectToWorld", context=context),
            confirm_close_by(context),
            Approach(name="Approach", context=context),
        ],
    )


def confirm_close_by(context: MissionContext) -> py_trees.behaviour.Behaviour:
    # No place to look from (blocked, none in sight): look from where the robot stands;
    # ConfirmTarget then rejects nothing it could not see.
    look_from = py_trees.decorators.FailureIsSuccess(
        name="Look from where it can",
        child=ApproachToLook(name="ApproachToLook", context=context),
    )
    return Sequence(
        name="Confirm close by",
        memory=True,
        children=[
            look_from,
            LookAtTarget(name="LookAtTarget", context=context),
            ConfirmTarget(name="ConfirmTarget", context=context),
        ],
    )


def decide_next(context: MissionContext) -> py_trees.behaviour.Behaviour:
    decide = Sequence(
        name="Decide next",
        memory=True,
        children=[
            DecideContinueOrSwitch(name="DecideContinueOrSwitch", context=context),
            PickExplorationPoint(name="PickExplorationPoint", context=context),
        ],
    )
    # Deciding is not finding: the step fails so the search loop takes the next one.
    return py_trees.decorators.SuccessIsFailure(name="Not found here", child=decide)


def explore_waypoint(context: MissionContext) -> py_trees.behaviour.Behaviour:
    return Sequence(
        name="Explore one waypoint",
        memory=True,
        children=[
            SelectRegion(name="SelectRegion", context=context),
            Selector(
                name="Choose waypoint",
                memory=True,
                children=[
                    UsePlannedPoint(name="UsePlannedPoint", context=context),
                    SampleWaypoint(name="SampleWaypoint", context=context),
                ],
            ),
            GoToWaypoint(name="GoToWaypoint", context=context),
            PanoramicScan(name="PanoramicScan", context=context),
            Selector(
                name="Found or decide",
                memory=True,
                children=[localise_target(context), decide_next(context)],
            ),
        ],
    )


def create_nava3_tree(context: MissionContext) -> py_trees.behaviour.Behaviour:
    """The root of the NavA3 tree for one mission (variants change the context's inputs)."""
    mission = Sequence(
        name="Mission",
        memory=True,
        children=[
            ReasonGoal(name="ReasonGoal", context=context),
            SearchLoop(name="SearchLoop", child=explore_waypoint(context)),
        ],
    )
    return Sequence(name="NavA3", memory=False, children=[guards(context), mission])
