"""AI2-THOR rooms as sim worlds, from the layouts that ship inside the PyPI wheel `procthor`.

`procthor/databases/ai2thor-object-metadata.json` holds the human-designed iTHOR rooms
(30 each of kitchens, living rooms, bedrooms, bathrooms): object types, positions and
axis-aligned boxes, no meshes and no scene names. Scenes are named by iTHOR's numbering
in the order the wheel stores them: kitchens FloorPlan1-30, living rooms
FloorPlan201-230, bedrooms FloorPlan301-330, bathrooms FloorPlan401-430. The wheel's 75
RoboTHOR apartments are not offered: they have no floor object and their interior walls
are missing, so walls could not be derived honestly.

Honest import: every object keeps its real position and box size (converted from Unity's
left-handed y-up frame to REP 103 z-up: (x, y, z)_unity -> (x, z, y), which is not a
mirror image: seen from above, x is right and Unity's z is up in both). Walls are derived
from the floor's extent, as the metadata has none. Colours are synthetic, one per category.
"""

from __future__ import annotations

import colorsys
import json
import re
import zlib
from functools import lru_cache
from importlib import resources
from typing import Any

from nava3_bt.errors import WorldError
from nava3_bt.sim_stubs.world import Area, Box, Solid, SpawnArea, Wall, World
from nava3_bt.sim_stubs.world_file import WorldProblem, validate

WALL_THICKNESS = 0.1
MIN_SIZE = 0.01  # m: flat wall-mounted things get a sliver of thickness
# Objects this far outside the floor (beyond the wall thickness) are not in the room.
OUTSIDE_TOLERANCE = 0.3
GROUPS: tuple[tuple[str, str, Any], ...] = (
    ("kitchens", "Kitchen", lambda i: f"FloorPlan{i + 1}"),
    ("living_rooms", "Living Room", lambda i: f"FloorPlan{201 + i}"),
    ("bedrooms", "Bedroom", lambda i: f"FloorPlan{301 + i}"),
    ("bathrooms", "Bathroom", lambda i: f"FloorPlan{401 + i}"),
)


@lru_cache(maxsize=1)
def _metadata() -> dict[str, list[list[dict[str, Any]]]]:
    try:
        path = resources.files("procthor") / "databases" / "ai2thor-object-metadata.json"
        return json.loads(path.read_text())
    except (ModuleNotFoundError, FileNotFoundError) as exc:
        raise WorldError(f"ithor worlds need the 'procthor' package ({exc})") from None


def ithor_scene_names() -> list[str]:
    data = _metadata()
    return [name(i) for group, _, name in GROUPS for i in range(len(data.get(group, [])))]


def _find(scene: str) -> tuple[str, list[dict[str, Any]]]:
    data = _metadata()
    for group, room_type, name in GROUPS:
        for index, objects in enumerate(data.get(group, [])):
            if name(index).lower() == scene.lower():
                return room_type, objects
    if scene.lower().startswith(("floorplan_train", "floorplan_val")):
        raise WorldError(
            f"RoboTHOR scene {scene!r} is not supported: its metadata has no floor or walls"
        )
    raise WorldError(
        f"unknown iTHOR scene {scene!r}: use FloorPlan1-30, 201-230, 301-330 or 401-430 (see `nava3 sim worlds`)"
    )


def _category(object_type: str) -> str:
    # CamelCase words; a run of capitals is one word (CD -> cd, TVStand -> tv stand).
    return " ".join(re.findall(r"[A-Z]+(?![a-z])|[A-Z][a-z]*|[a-z]+|\d+", object_type)).lower()


def _color(category: str) -> tuple[float, float, float]:
    hue = (zlib.crc32(category.encode()) % 360) / 360.0
    return colorsys.hls_to_rgb(hue, 0.55, 0.45)


def _aabb(obj: dict[str, Any]) -> tuple[float, float, float, float, float, float]:
    """(x_min, y_min, z_min, x_max, y_max, z_max) in our frame from the Unity AABB."""
    box = obj["axisAlignedBoundingBox"]
    c, s = box["center"], box["size"]
    return (
        c["x"] - s["x"] / 2,
        c["z"] - s["z"] / 2,
        c["y"] - s["y"] / 2,
        c["x"] + s["x"] / 2,
        c["z"] + s["z"] / 2,
        c["y"] + s["y"] / 2,
    )


def load_ithor_world(scene: str) -> World:
    room_type, objects = _find(scene)
    floors = [o for o in objects if o["objectType"] == "Floor"]
    if not floors:
        raise WorldError(f"iTHOR scene {scene!r} has no Floor object to derive its walls from")
    fx0, fy0, floor_top = (
        min(_aabb(f)[0] for f in floors),
        min(_aabb(f)[1] for f in floors),
        max(_aabb(f)[5] for f in floors),
    )
    fx1, fy1 = max(_aabb(f)[3] for f in floors), max(_aabb(f)[4] for f in floors)
    solids: list[Solid] = []
    skipped = 0
    for obj in objects:
        if obj["objectType"] == "Floor":
            continue
        x0, y0, z0, x1, y1, z1 = _aabb(obj)
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        if not (
            fx0 - OUTSIDE_TOLERANCE <= cx <= fx1 + OUTSIDE_TOLERANCE
            and fy0 - OUTSIDE_TOLERANCE <= cy <= fy1 + OUTSIDE_TOLERANCE
        ):
            skipped += 1
            continue
        category = _category(obj["objectType"])
        parents = obj.get("parentReceptacles") or []
        solids.append(
            Solid(
                id=obj["objectId"],
                category=category,
                kind="object" if obj.get("pickupable") else "furniture",
                box=Box(
                    x=cx,
                    y=cy,
                    yaw=0.0,
                    z=max(0.0, z0 - floor_top),
                    size=(
                        max(x1 - x0, MIN_SIZE),
                        max(y1 - y0, MIN_SIZE),
                        max(z1 - max(z0, floor_top), MIN_SIZE),
                    ),
                ),
                color=_color(category),
                inside=parents[0] if parents else None,
            )
        )
    ids = {s.id for s in solids}
    solids = [s if s.inside in ids else Solid(**{**s.__dict__, "inside": None}) for s in solids]
    height = max([2.5] + [s.box.top + 0.3 for s in solids])
    t = WALL_THICKNESS / 2.0
    corners = [(fx0 - t, fy0 - t), (fx1 + t, fy0 - t), (fx1 + t, fy1 + t), (fx0 - t, fy1 + t)]
    walls = tuple(
        Wall(
            id=f"wall{i + 1}",
            start=corners[i],
            end=corners[(i + 1) % 4],
            thickness=WALL_THICKNESS,
            height=height,
        )
        for i in range(4)
    )
    area = Area(id=scene, label=room_type, polygon=((fx0, fy0), (fx1, fy0), (fx1, fy1), (fx0, fy1)))
    margin = 0.4
    spawn = ()
    if fx1 - fx0 > 2 * margin and fy1 - fy0 > 2 * margin:
        spawn = (
            SpawnArea(
                label="floor",
                polygon=(
                    (fx0 + margin, fy0 + margin),
                    (fx1 - margin, fy0 + margin),
                    (fx1 - margin, fy1 - margin),
                    (fx0 + margin, fy1 - margin),
                ),
            ),
        )
    world = World(
        name=f"ithor:{scene}",
        description=f"AI2-THOR {room_type.lower()} {scene} (object boxes from the procthor wheel)",
        areas=(area,),
        walls=walls,
        solids=tuple(solids),
        spawn_areas=spawn,
        wall_height=height,
        source=f"procthor:ai2thor-object-metadata.json#{scene}",
        notes={"skipped_outside_floor": str(skipped), "colours": "synthetic, one per category"},
    )
    try:
        # AI2-THOR nests things (drawers in counters, cups on shelves inside cabinets), so
        # overlaps are real data here and not checked; everything else is.
        validate(world, tolerance=OUTSIDE_TOLERANCE, check_overlaps=False)
    except WorldProblem as problem:
        raise WorldError(f"iTHOR scene {scene}: {problem.path}: {problem.message}") from None
    return world
