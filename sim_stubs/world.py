"""The world model: areas with regions, walls with openings, solids, spawn areas.

Values only; `world_file` loads and validates them from YAML, `scene` turns them into
ray-castable geometry.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from shapely.geometry import Point, Polygon
from shapely.ops import unary_union

Point2 = tuple[float, float]
Color = tuple[float, float, float]


@dataclass(frozen=True)
class Region:
    """A finer, labelled part of an area ("left side of the tea room")."""

    label: str
    polygon: tuple[Point2, ...]
    area_id: str

    @cached_property
    def shape(self) -> Polygon:
        return Polygon(self.polygon)


@dataclass(frozen=True)
class Area:
    """A room-level area ("Tea Room") and its finer regions."""

    id: str
    label: str
    polygon: tuple[Point2, ...]
    regions: tuple[Region, ...] = ()

    @cached_property
    def shape(self) -> Polygon:
        return Polygon(self.polygon)


@dataclass(frozen=True)
class Opening:
    """A door or window in a wall; `at` is the distance of its centre from the wall start."""

    kind: str  # "door" | "window"
    at: float
    width: float
    height: float
    sill: float = 0.0


@dataclass(frozen=True)
class Box:
    """An upright box: centre (x, y), yaw (rad), bottom z, size (along its x, y, z)."""

    x: float
    y: float
    yaw: float
    z: float
    size: tuple[float, float, float]

    def footprint(self) -> Polygon:
        hx, hy = self.size[0] / 2.0, self.size[1] / 2.0
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        corners = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
        return Polygon([(self.x + c * u - s * v, self.y + s * u + c * v) for u, v in corners])

    @property
    def top(self) -> float:
        return self.z + self.size[2]


@dataclass(frozen=True)
class Wall:
    id: str
    start: Point2
    end: Point2
    thickness: float
    height: float
    openings: tuple[Opening, ...] = ()

    @property
    def length(self) -> float:
        return math.dist(self.start, self.end)

    def pieces(self) -> Iterator[tuple[str, Box]]:
        """Solid parts of the wall as boxes, and a glass pane per window ("wall" | "window")."""
        length = self.length
        yaw = math.atan2(self.end[1] - self.start[1], self.end[0] - self.start[0])
        ux, uy = math.cos(yaw), math.sin(yaw)

        def box(s0: float, s1: float, z0: float, z1: float, thickness: float) -> Box:
            mid = (s0 + s1) / 2.0
            return Box(
                x=self.start[0] + ux * mid,
                y=self.start[1] + uy * mid,
                yaw=yaw,
                z=z0,
                size=(s1 - s0, thickness, z1 - z0),
            )

        cursor = 0.0
        for opening in sorted(self.openings, key=lambda o: o.at):
            s0, s1 = opening.at - opening.width / 2.0, opening.at + opening.width / 2.0
            if s0 > cursor:
                yield "wall", box(cursor, s0, 0.0, self.height, self.thickness)
            top = opening.sill + opening.height
            if opening.sill > 0.0:
                yield "wall", box(s0, s1, 0.0, opening.sill, self.thickness)
            if top < self.height:
                yield "wall", box(s0, s1, top, self.height, self.thickness)
            if opening.kind == "window":
                yield "window", box(s0, s1, opening.sill, top, self.thickness * 0.3)
            cursor = s1
        if cursor < length:
            yield "wall", box(cursor, length, 0.0, self.height, self.thickness)


@dataclass(frozen=True)
class Solid:
    """A piece of furniture or an object: one instance with a unique id and a category."""

    id: str
    category: str
    kind: str  # "furniture" | "object"
    box: Box  # pose and extent; for meshes, the box the mesh is scaled into
    color: Color
    shape: str = "box"  # "box" | "cylinder" | "mesh"
    mesh: Path | None = None
    inside: str | None = None  # id of a container it sits inside (overlap allowed)

    def footprint(self) -> Polygon:
        if self.shape == "cylinder":
            return Point(self.box.x, self.box.y).buffer(self.box.size[0] / 2.0, quad_segs=16)
        return self.box.footprint()


@dataclass(frozen=True)
class SpawnArea:
    label: str
    polygon: tuple[Point2, ...]

    @cached_property
    def shape(self) -> Polygon:
        return Polygon(self.polygon)


@dataclass(frozen=True)
class Location:
    """Where a point falls: its area and, if any, the finer region."""

    area: Area | None
    region: Region | None

    @property
    def label(self) -> str | None:
        if self.region is not None:
            return self.region.label
        return self.area.label if self.area is not None else None


@dataclass(frozen=True)
class World:
    name: str
    description: str
    areas: tuple[Area, ...]
    walls: tuple[Wall, ...]
    solids: tuple[Solid, ...]
    spawn_areas: tuple[SpawnArea, ...] = ()
    wall_height: float = 2.7
    source: str = ""
    notes: dict[str, str] = field(default_factory=dict)

    @cached_property
    def footprint(self) -> Polygon:
        """Union of all areas: the floor the robot may be on."""
        return unary_union([a.shape for a in self.areas])

    @cached_property
    def _solids_by_id(self) -> dict[str, Solid]:
        return {s.id: s for s in self.solids}

    def solid(self, instance_id: str) -> Solid:
        try:
            return self._solids_by_id[instance_id]
        except KeyError:
            raise KeyError(f"world {self.name!r} has no instance {instance_id!r}") from None

    def regions(self) -> Iterator[Region]:
        for area in self.areas:
            yield from area.regions

    def locate(self, x: float, y: float) -> Location:
        point = Point(x, y)
        for area in self.areas:
            if area.shape.covers(point):
                region = next((r for r in area.regions if r.shape.covers(point)), None)
                return Location(area=area, region=region)
        return Location(area=None, region=None)

    def bounds(self, margin: float = 0.0) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) of the areas and walls, grown by `margin`."""
        shapes = [self.footprint] + [box.footprint() for w in self.walls for _, box in w.pieces()]
        x0, y0, x1, y1 = unary_union(shapes).bounds
        return (x0 - margin, y0 - margin, x1 + margin, y1 + margin)
