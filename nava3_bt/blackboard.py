"""Every blackboard key of the NavA3 tree: name, type, who writes it, who reads it.

Leaves register exactly the keys listed here for them (`attach_keys`), so this table is
the tree's data flow, and a test checks it against every leaf both ways. "runner" is the
mission assembly: it sets every key's initial value and reads the results for the report.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import py_trees

NAMESPACE = "/nava3"


@dataclass(frozen=True)
class KeySpec:
    name: str
    type: str
    writers: tuple[str, ...]
    readers: tuple[str, ...]
    doc: str
    initial: Any = None  # the value every mission starts with (copied, so lists are fresh)


KEYS: tuple[KeySpec, ...] = (
    KeySpec("instruction", "str", ("runner",), ("ReasonGoal",), "the user's request", initial=""),
    KeySpec(
        "goal",
        "GoalInference",
        # DecideContinueOrSwitch re-ranks the regions left; SelectRegion moves to the next
        # candidate object when the current one's regions are exhausted.
        ("ReasonGoal", "DecideContinueOrSwitch", "SelectRegion"),
        (
            "SelectRegion",
            "PointTarget",
            "ConfirmTarget",
            "DecideContinueOrSwitch",
            "PickExplorationPoint",
            "runner",
        ),
        "target object, pointing query, ranked regions, rationale",
    ),
    KeySpec(
        "region",
        "RegionOption | None",
        ("SelectRegion",),
        (
            "SampleWaypoint",
            "GoToWaypoint",
            "Approach",
            "ApproachToLook",
            "DecideContinueOrSwitch",
            "PickExplorationPoint",
        ),
        "the region being explored",
    ),
    KeySpec(
        "regions_visited",
        "list[str]",
        ("SelectRegion",),
        ("DecideContinueOrSwitch", "runner"),
        "regions entered, in order",
        initial=[],
    ),
    KeySpec(
        "candidate_start",
        "int",
        ("SelectRegion",),
        ("SelectRegion", "DecideContinueOrSwitch"),
        "where in regions_visited the current candidate's search began",
        initial=0,
    ),
    KeySpec(
        "region_waypoints_left",
        "int",
        ("SelectRegion", "SampleWaypoint", "UsePlannedPoint"),
        ("DecideContinueOrSwitch", "SampleWaypoint", "UsePlannedPoint"),
        "waypoints the current region may still get",
        initial=0,
    ),
    KeySpec(
        "switch_region",
        "bool",
        ("SelectRegion", "DecideContinueOrSwitch"),
        ("PickExplorationPoint",),
        "the last decision was to leave the current region",
        initial=False,
    ),
    KeySpec(
        "planned_point",
        "tuple[float, float] | None",
        ("SelectRegion", "UsePlannedPoint", "PickExplorationPoint"),
        ("UsePlannedPoint",),
        "next exploration point the Pointing-VLM chose on the local map",
    ),
    KeySpec(
        "waypoint",
        "tuple[float, float]",
        ("SampleWaypoint", "UsePlannedPoint"),
        ("GoToWaypoint", "DecideContinueOrSwitch"),
        "where to go and scan next",
    ),
    KeySpec(
        "scan",
        "list[ScanView]",
        ("PanoramicScan",),
        ("PointTarget", "DecideContinueOrSwitch"),
        "frames of the last panorama, with poses",
        initial=[],
    ),
    KeySpec(
        "detection",
        "Detection | None",
        ("PointTarget",),
        ("ProjectToWorld", "ApproachToLook", "ConfirmTarget", "DecideContinueOrSwitch", "runner"),
        "pointed pixels in a view",
    ),
    KeySpec(
        "target_position",
        "tuple[float, float] | None",
        ("ProjectToWorld", "ConfirmTarget"),
        (
            "Approach",
            "ApproachToLook",
            "LookAtTarget",
            "ConfirmTarget",
            "DecideContinueOrSwitch",
            "runner",
        ),
        "the pointed target in the map frame",
    ),
    KeySpec(
        "close_views",
        "list[ScanView]",
        ("LookAtTarget",),
        ("ConfirmTarget",),
        "frames of the target from the stand-off, with poses",
        initial=[],
    ),
    KeySpec(
        "rejected_targets",
        "list[RejectedTarget]",
        ("ConfirmTarget",),
        ("ConfirmTarget", "PointTarget", "DecideContinueOrSwitch"),
        "places approached where a close look found no target: not approached again",
        initial=[],
    ),
    KeySpec(
        "history",
        "list[ExplorationRecord]",
        ("GoToWaypoint", "DecideContinueOrSwitch"),
        ("PickExplorationPoint",),
        "waypoints explored and what happened there",
        initial=[],
    ),
    KeySpec(
        "regions_closed",
        "dict[str, float]",
        ("GoToWaypoint", "Approach", "ApproachToLook", "SelectRegion"),
        ("SelectRegion",),
        "regions whose way obstacles the map lacks closed, and when (s): searched again later",
        initial={},
    ),
    KeySpec(
        "seen_floor",
        "SeenFloor | None",
        ("DecideContinueOrSwitch",),
        ("DecideContinueOrSwitch", "SampleWaypoint"),
        "the floor the scans have seen, on the map: regions are left once mostly seen",
    ),
    KeySpec(
        "search_exhausted",
        "bool",
        ("SelectRegion",),
        ("SearchLoop",),
        "no region is left to search",
        initial=False,
    ),
    KeySpec(
        "failure_reason",
        "str",
        ("every leaf",),
        ("runner",),
        "why the mission failed, for people",
        initial="",
    ),
)
KEY_NAMES = frozenset(k.name for k in KEYS)


def attach_keys(
    behaviour: py_trees.behaviour.Behaviour,
    reads: tuple[str, ...] = (),
    writes: tuple[str, ...] = (),
) -> py_trees.blackboard.Client:
    """A blackboard client in the NavA3 namespace with these keys registered."""
    unknown = (set(reads) | set(writes)) - KEY_NAMES
    if unknown:
        raise KeyError(f"{behaviour.name}: keys not in nava3_bt.blackboard.KEYS: {sorted(unknown)}")
    client = behaviour.attach_blackboard_client(name=behaviour.name, namespace=NAMESPACE)
    for key in reads:
        client.register_key(key=key, access=py_trees.common.Access.READ)
    for key in writes:
        client.register_key(key=key, access=py_trees.common.Access.WRITE)
    return client


def fail(client: py_trees.blackboard.Client, reason: str) -> py_trees.common.Status:
    """Record why a leaf failed (Nav2 style: the reason travels on the blackboard)."""
    client.failure_reason = reason
    return py_trees.common.Status.FAILURE


def reset_mission_state(instruction: str) -> py_trees.blackboard.Client:
    """Start a mission: every key at its initial value. Returns the runner's client."""
    client = py_trees.blackboard.Client(name="runner", namespace=NAMESPACE)
    for spec in KEYS:
        client.register_key(key=spec.name, access=py_trees.common.Access.WRITE)
        client.set(spec.name, copy.copy(spec.initial))
    client.instruction = instruction
    return client


def mission_value(name: str) -> Any:
    """A key's current value, for reports and recorders (outside the tree, no client)."""
    if name not in KEY_NAMES:
        raise KeyError(f"{name!r} is not in nava3_bt.blackboard.KEYS")
    return py_trees.blackboard.Blackboard.storage.get(f"{NAMESPACE}/{name}")
