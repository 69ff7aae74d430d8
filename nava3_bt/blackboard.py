"""Every blackboard key of the NavA3 tree: name, type, who writes it, who reads it.

Leaves register exactly the keys listed here for them (`attach_keys`), so this table is
the tree's data flow, and a test checks it against the leaves.
"""

from __future__ import annotations

from dataclasses import dataclass

import py_trees

NAMESPACE = "/nava3"


@dataclass(frozen=True)
class KeySpec:
    name: str
    type: str
    writers: tuple[str, ...]
    readers: tuple[str, ...]
    doc: str


KEYS: tuple[KeySpec, ...] = (
    KeySpec("instruction", "str", ("runner",), ("ReasonGoal",), "the user's request"),
    KeySpec(
        "goal",
        "GoalInference",
        ("ReasonGoal",),
        ("SelectRegion", "PointTarget", "DecideContinueOrSwitch", "PickExplorationPoint", "runner"),
        "target object, pointing query, ranked regions, rationale",
    ),
    KeySpec(
        "region",
        "RegionOption | None",
        ("SelectRegion",),
        ("SampleWaypoint", "GoToWaypoint", "DecideContinueOrSwitch", "PickExplorationPoint"),
        "the region being explored",
    ),
    KeySpec(
        "regions_visited", "list[str]", ("SelectRegion",), ("runner",), "regions entered, in order"
    ),
    KeySpec(
        "region_waypoints_left",
        "int",
        ("SelectRegion", "SampleWaypoint", "UsePlannedPoint"),
        ("DecideContinueOrSwitch",),
        "waypoints the current region may still get",
    ),
    KeySpec(
        "switch_region",
        "bool",
        ("SelectRegion", "DecideContinueOrSwitch"),
        ("PickExplorationPoint",),
        "the last decision was to leave the current region",
    ),
    KeySpec(
        "planned_point",
        "tuple[float, float] | None",
        ("SelectRegion", "UsePlannedPoint", "PickExplorationPoint"),
        (),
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
        ("PointTarget",),
        "frames of the last panorama, with poses",
    ),
    KeySpec(
        "detection",
        "Detection | None",
        ("PointTarget",),
        ("ProjectToWorld", "runner"),
        "pointed pixels in a view",
    ),
    KeySpec(
        "target_position",
        "tuple[float, float] | None",
        ("ProjectToWorld",),
        ("Approach",),
        "the pointed target in the map frame",
    ),
    KeySpec(
        "history",
        "list[ExplorationRecord]",
        ("GoToWaypoint", "DecideContinueOrSwitch"),
        ("PickExplorationPoint",),
        "waypoints explored and what happened there",
    ),
    KeySpec(
        "search_exhausted",
        "bool",
        ("SelectRegion",),
        ("SearchLoop",),
        "no region is left to search",
    ),
    KeySpec(
        "failure_reason", "str", ("every leaf",), ("runner",), "why the mission failed, for people"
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
    for key in KEY_NAMES:
        client.register_key(key=key, access=py_trees.common.Access.WRITE)
    initial = {
        "instruction": instruction,
        "goal": None,
        "region": None,
        "regions_visited": [],
        "region_waypoints_left": 0,
        "switch_region": False,
        "planned_point": None,
        "waypoint": None,
        "scan": [],
        "detection": None,
        "target_position": None,
        "history": [],
        "search_exhausted": False,
        "failure_reason": "",
    }
    assert set(initial) == KEY_NAMES
    for key, value in initial.items():
        client.set(key, value)
    return client
