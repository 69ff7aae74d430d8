"""Rooms too large for one panorama, split into view-sized parts the search takes in turn.

A map's finer regions ("left side of the tea room") let the search leave a half of a room
once it has been seen. A room the map gives no finer regions, larger than a panorama sees
well, is split here into strips across its long side, each a part of about VIEW_AREA; the
search covers the parts one by one (nearest first), so a single-room world is searched part
by part until it has been seen, not given up after the waypoints of one region.
"""

from __future__ import annotations

import math

from shapely.geometry import Polygon, box

from nava3_bt.models.interfaces import RegionOption

# About what one panoramic scan sees well: the office map's finer regions are 14-20 m^2,
# and a D435i's depth is good to ~4 m. A room under 1.5 parts is searched whole.
VIEW_AREA = 16.0  # m^2
PART = "part"  # the level of an automatic part (a map's own finer regions are "region")


def room_parts(room: RegionOption, view_area: float = VIEW_AREA) -> list[RegionOption]:
    """`room` cut into strips across its long side, or [] when it is small enough whole."""
    shape = Polygon(room.polygon)
    count = round(shape.area / view_area)
    if count < 2:
        return []
    x0, y0, x1, y1 = shape.bounds
    along_x = (x1 - x0) >= (y1 - y0)
    step = ((x1 - x0) if along_x else (y1 - y0)) / count
    parts = []
    for k in range(count):
        strip = (
            box(x0 + k * step, y0, x0 + (k + 1) * step, y1)
            if along_x
            else box(x0, y0 + k * step, x1, y0 + (k + 1) * step)
        )
        piece = shape.intersection(strip)
        if piece.geom_type == "MultiPolygon":
            piece = max(piece.geoms, key=lambda g: g.area)
        if piece.geom_type != "Polygon" or piece.area < 0.25 * view_area:
            continue
        outline = tuple((float(x), float(y)) for x, y in piece.exterior.coords[:-1])
        parts.append(
            RegionOption(f"{room.label} (part {k + 1} of {count})", PART, outline, room.label)
        )
    return parts if len(parts) >= 2 else []


def with_room_parts(regions: list[RegionOption]) -> list[RegionOption]:
    """`regions` and the automatic parts of every large room that has no finer regions."""
    finer = {r.room for r in regions if r.level != "room"}
    parts = [
        part
        for room in regions
        if room.level == "room" and room.label not in finer
        for part in room_parts(room)
    ]
    return [*regions, *parts]


def nearest_part(parts: list[RegionOption], here: tuple[float, float]) -> RegionOption:
    """The part whose centre is nearest `here` (the search goes on where the robot is)."""

    def distance(part: RegionOption) -> float:
        centre = Polygon(part.polygon).centroid
        return math.dist((centre.x, centre.y), here)

    return min(parts, key=distance)
