"""Region files: labelled rooms and finer regions as polygons (or rectangles) in the map
frame, checked against the map they annotate. Format: docs/maps.md."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from shapely.geometry import Polygon, box

from nava3_bt.errors import MapError
from nava3_bt.mapping.annotate import LabelledRegion
from nava3_bt.mapping.grid import FREE, OccupancyGrid
from nava3_bt.mapping.raycast_views import polygon_mask
from nava3_bt.yaml_document import (
    DocumentProblem,
    Section,
    items,
    located_problems,
    polygon,
    read_document,
    text,
)

MIN_FREE_FRACTION = 0.05  # of a region's cells: a region with no free floor is a mistake


def load_regions(path: Path, *, allow_empty: bool = False) -> list[LabelledRegion]:
    """The file's rooms and regions; `allow_empty`: a file with no rooms gives [] (a MAPDIR
    without labels), instead of an error (a regions file given to be used)."""
    data, lines = read_document(path, "regions file", MapError)
    with located_problems(path, lines, MapError):
        top = Section(data, "")
        frame = top.get("frame", text, "map")
        if frame != "map":
            raise DocumentProblem("frame", f"regions must be in the map frame, not {frame!r}")
        rooms = top.get("rooms", items)
        top.done()
        regions: list[LabelledRegion] = []
        seen: dict[str, str] = {}
        for i, entry in enumerate(rooms):
            where = f"rooms[{i}]"
            room = Section(entry, where)
            label = room.get("label", text)
            shape = room.get("polygon", polygon)
            subs = room.get("regions", items, [])
            room.done()
            _unique(seen, label, f"{where}.label")
            regions.append(LabelledRegion(label, shape, "room"))
            for j, sub_entry in enumerate(subs):
                sub_where = f"{where}.regions[{j}]"
                sub = Section(sub_entry, sub_where)
                sub_label = sub.get("label", text)
                sub_shape = sub.get("polygon", polygon)
                sub.done()
                _unique(seen, sub_label, f"{sub_where}.label")
                if Polygon(sub_shape).difference(Polygon(shape).buffer(0.05)).area > 0.01:
                    raise DocumentProblem(
                        f"{sub_where}.polygon",
                        f"region {sub_label!r} reaches outside its room {label!r}",
                    )
                regions.append(LabelledRegion(sub_label, sub_shape, "region", room=label))
    if not allow_empty and not any(r.level == "room" for r in regions):
        raise MapError(f"{path}: no rooms")
    return regions


def _unique(seen: dict[str, str], label: str, path: str) -> None:
    key = label.strip().lower()
    if key in seen:
        raise DocumentProblem(path, f"label {label!r} is used twice (first at {seen[key]})")
    seen[key] = path


def check_regions_against_map(
    regions: list[LabelledRegion], grid: OccupancyGrid, source: str
) -> None:
    """Every polygon inside the map's bounds and over some free floor."""
    x0, y0, x1, y1 = grid.frame.bounds
    extent = box(x0, y0, x1, y1)
    for region in regions:
        shape = Polygon(region.polygon)
        if not extent.buffer(1e-6).contains(shape):
            bx0, by0, bx1, by1 = shape.bounds
            raise MapError(
                f"{source}: {region.level} {region.label!r} ({bx0:g}, {by0:g})-({bx1:g}, {by1:g}) lies"
                f" outside the map ({x0:g}, {y0:g})-({x1:g}, {y1:g}); are the coordinates in the map frame?"
            )
        mask = polygon_mask(grid.frame, [region.polygon])
        cells = grid.data[mask]
        free = float(np.mean(cells == FREE)) if cells.size else 0.0
        if free < MIN_FREE_FRACTION:
            raise MapError(
                f"{source}: {region.level} {region.label!r} covers no free floor ({100 * free:.0f}% of"
                " its cells are free): it may be drawn on a wall or outside the building"
            )
