"""The paper's ablations (Table 2) as variants of what the global policy is given."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from shapely.geometry import Polygon
from shapely.ops import unary_union

from nava3_bt.models.interfaces import RegionOption

VARIANTS = ("full", "no-annotation", "no-room-annotation", "no-map")
NO_MAP_WAYPOINTS = 12  # without a map the robot can only wander, at more random waypoints


@dataclass(frozen=True)
class GlobalInputs:
    regions: list[RegionOption]
    global_view: np.ndarray | None
    waypoints_per_region: int | None = None  # None: the mission's setting


def global_inputs(
    variant: str,
    regions: list[RegionOption],
    annotated: np.ndarray | None,
    topdown: np.ndarray | None,
) -> GlobalInputs:
    """Regions and view the Reasoning-VLM gets under a variant."""
    if variant == "full":
        return GlobalInputs(regions, annotated)
    rooms = [r for r in regions if r.level == "room"]
    if variant == "no-annotation":
        # The same rooms, with no names: the reasoner can only take them in order.
        return GlobalInputs(
            [RegionOption(f"region {i + 1}", "room", r.polygon) for i, r in enumerate(rooms)],
            topdown,
        )
    if variant == "no-room-annotation":
        # Only the finer regions keep their labels; rooms become anonymous.
        fine = [r for r in regions if r.level == "region"]
        anonymous = [
            RegionOption(f"region {i + 1}", "room", r.polygon)
            for i, r in enumerate(rooms)
            if not any(f.room == r.label for f in fine)
        ]
        return GlobalInputs(
            [*(RegionOption(f.label, "room", f.polygon) for f in fine), *anonymous], topdown
        )
    if variant == "no-map":
        # No map: the whole floor is one region, wandered at more random waypoints.
        floor = unary_union([Polygon(r.polygon) for r in rooms])
        hull = floor.convex_hull if floor.geom_type != "Polygon" else floor
        anywhere = RegionOption("anywhere", "room", tuple(hull.exterior.coords)[:-1])
        return GlobalInputs([anywhere], None, waypoints_per_region=NO_MAP_WAYPOINTS)
    raise ValueError(f"unknown tree variant {variant!r}: use one of {', '.join(VARIANTS)}")
