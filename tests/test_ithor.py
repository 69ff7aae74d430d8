"""AI2-THOR rooms from the procthor wheel: real rooms, real positions, not mirrored."""

from __future__ import annotations

import json
from importlib import resources

import pytest
from shapely.geometry import Point

from nava3_bt.errors import WorldError
from nava3_bt.sim_stubs.ithor import ithor_scene_names, load_ithor_world
from nava3_bt.sim_stubs.scene import SceneGeometry
from nava3_bt.sim_stubs.world_file import load_world

ROOMS = ["FloorPlan1", "FloorPlan205", "FloorPlan311", "FloorPlan428"]


def _raw(group: str, index: int) -> list[dict]:
    path = resources.files("procthor") / "databases" / "ai2thor-object-metadata.json"
    return json.loads(path.read_text())[group][index]


@pytest.mark.parametrize("scene", ROOMS)
def test_real_rooms_load_with_their_objects_inside_the_room(scene: str) -> None:
    world = load_world(f"ithor:{scene}")
    assert len(world.solids) >= 20
    room = world.areas[0].shape
    for solid in world.solids:
        # Wall-mounted things may sit in the wall, which is 0.1 m thick around the floor.
        assert room.buffer(0.3).covers(Point(solid.box.x, solid.box.y)), solid.id
        assert solid.box.z >= 0.0 and min(solid.box.size) > 0.0
    SceneGeometry(world)  # every room builds into ray-castable geometry


def test_positions_and_sizes_are_the_metadatas_own() -> None:
    world = load_ithor_world("FloorPlan1")
    raw = {o["objectId"]: o for o in _raw("kitchens", 0)}
    machine = next(s for s in world.solids if s.category == "coffee machine")
    box = raw[machine.id]["axisAlignedBoundingBox"]
    # Unity (x, y-up, z) -> ours (x, y=z, z=y): seen from above nothing is mirrored.
    assert machine.box.x == pytest.approx(box["center"]["x"])
    assert machine.box.y == pytest.approx(box["center"]["z"])
    assert machine.box.size == pytest.approx(
        (box["size"]["x"], box["size"]["z"], box["size"]["y"]), abs=1e-6
    )


def test_scene_names_and_room_types() -> None:
    names = ithor_scene_names()
    assert len(names) == 120 and names[0] == "FloorPlan1" and names[-1] == "FloorPlan430"
    assert load_ithor_world("FloorPlan230").areas[0].label == "Living Room"
    assert load_ithor_world("FloorPlan301").areas[0].label == "Bedroom"
    categories = {s.category for s in load_ithor_world("FloorPlan402").solids}
    assert "toilet" in categories


def test_unknown_and_unsupported_scenes_are_clear_errors() -> None:
    with pytest.raises(WorldError, match=r"unknown iTHOR scene 'FloorPlan99'"):
        load_world("ithor:FloorPlan99")
    with pytest.raises(WorldError, match=r"RoboTHOR scene .* not supported"):
        load_world("ithor:FloorPlan_Train1_1")
