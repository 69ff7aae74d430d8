"""Load and validate world YAML files (format: docs/world-format.md).

Every problem is a `WorldError` naming the file, the line and key, and what is wrong, so the
CLI can print one line instead of a traceback.
"""

from __future__ import annotations

import itertools
import math
from importlib import resources
from pathlib import Path
from typing import Any

from shapely.geometry import Point, Polygon
from shapely.strtree import STRtree

from nava3_bt.errors import WorldError
from nava3_bt.limits import MAP_IMAGE_RESOLUTION_M, MAX_MAP_PIXELS, MAX_WORLD_SIDE_M
from nava3_bt.sim_stubs.world import (
    Area,
    Box,
    Color,
    Opening,
    Region,
    Solid,
    SpawnArea,
    Wall,
    World,
)
from nava3_bt.yaml_document import DocumentProblem as WorldProblem
from nava3_bt.yaml_document import Section as _Section
from nava3_bt.yaml_document import choice as _choice
from nava3_bt.yaml_document import flag as _flag
from nava3_bt.yaml_document import items as _list
from nava3_bt.yaml_document import located_problems, read_document
from nava3_bt.yaml_document import non_negative as _non_negative
from nava3_bt.yaml_document import numbers as _numbers
from nava3_bt.yaml_document import polygon as _polygon
from nava3_bt.yaml_document import positive as _positive
from nava3_bt.yaml_document import text as _text

# Named colours keep hand-written worlds readable; anything else is "#rrggbb" or [r, g, b].
NAMED_COLORS: dict[str, str] = {
    "white": "#f2f2f2",
    "black": "#222222",
    "grey": "#8c8c8c",
    "gray": "#8c8c8c",
    "light grey": "#c8c8c8",
    "dark grey": "#4d4d4d",
    "red": "#c0392b",
    "green": "#3f8f3f",
    "blue": "#2e5c9e",
    "yellow": "#e8c547",
    "orange": "#e67e22",
    "brown": "#7b4f2c",
    "beige": "#d9c7a3",
    "wood": "#a0703c",
    "silver": "#b8bcc2",
    "purple": "#7d4e9e",
    "pink": "#e39bb0",
    "teal": "#2a8c8c",
    "cream": "#efe6cf",
}

SHAPES = ("box", "cylinder", "mesh")
BUILTIN_PACKAGE = "nava3_bt.sim_stubs"
BUILTIN_DIR = "worlds"


def _color(value: Any, path: str) -> Color:
    if isinstance(value, str):
        text = NAMED_COLORS.get(value.strip().lower(), value.strip())
        if len(text) == 7 and text.startswith("#"):
            try:
                return tuple(int(text[i : i + 2], 16) / 255.0 for i in (1, 3, 5))  # type: ignore[return-value]
            except ValueError:
                pass
        names = ", ".join(sorted(NAMED_COLORS))
        raise WorldProblem(
            path, f"unknown colour {value!r}: use '#rrggbb', [r, g, b] 0-255 or one of {names}"
        )
    rgb = _numbers(3)(value, path)
    if any(not 0.0 <= c <= 255.0 for c in rgb):
        raise WorldProblem(path, "colour components must be within 0-255")
    return tuple(c / 255.0 for c in rgb)  # type: ignore[return-value]


class _Parser:
    def __init__(self, path: Path) -> None:
        self.path = path

    def world(self, data: Any) -> tuple[World, float, bool]:
        """The world, its overlap tolerance and whether overlaps are checked."""
        top = _Section(data, "")
        name = top.get("name", _text)
        description = top.get("description", _text, "")
        defaults = _Section(top.get("defaults", lambda v, p: v, {}), top.key_path("defaults"))
        wall_height = defaults.get("wall_height", _positive, 2.7)
        wall_thickness = defaults.get("wall_thickness", _positive, 0.12)
        defaults.done()
        tolerance = top.get("overlap_tolerance", _non_negative, 0.02)
        check_overlaps = top.get("check_overlaps", _flag, True)
        notes = top.get(
            "notes", lambda v, p: {str(k): str(x) for k, x in _Section(v, p).data.items()}, {}
        )
        areas = tuple(self.area(a, f"areas[{i}]") for i, a in enumerate(top.get("areas", _list)))
        walls = tuple(
            self.wall(w, f"walls[{i}]", wall_height, wall_thickness)
            for i, w in enumerate(top.get("walls", _list, []))
        )
        solids = tuple(
            self.solid(
                o, f"{section}[{i}]", section.rstrip("s") if section == "objects" else "furniture"
            )
            for section in ("furniture", "objects")
            for i, o in enumerate(top.get(section, _list, []))
        )
        spawn = tuple(
            self.spawn(s, f"spawn_areas[{i}]")
            for i, s in enumerate(top.get("spawn_areas", _list, []))
        )
        top.done()
        if not areas:
            raise WorldProblem("areas", "a world needs at least one area")
        world = World(
            name=name,
            description=description,
            areas=areas,
            walls=walls,
            solids=solids,
            spawn_areas=spawn,
            wall_height=wall_height,
            source=str(self.path),
            notes=notes,
        )
        return world, tolerance, check_overlaps

    def area(self, data: Any, path: str) -> Area:
        section = _Section(data, path)
        area_id = section.get("id", _text)
        label = section.get("label", _text)
        polygon = section.get("polygon", _polygon)
        regions = tuple(
            self.region(r, f"{path}.regions[{i}]", area_id)
            for i, r in enumerate(section.get("regions", _list, []))
        )
        section.done()
        return Area(id=area_id, label=label, polygon=polygon, regions=regions)

    def region(self, data: Any, path: str, area_id: str) -> Region:
        section = _Section(data, path)
        region = Region(
            label=section.get("label", _text),
            polygon=section.get("polygon", _polygon),
            area_id=area_id,
        )
        section.done()
        return region

    def wall(self, data: Any, path: str, height: float, thickness: float) -> Wall:
        section = _Section(data, path)
        wall = Wall(
            id=section.get("id", _text, path),
            start=section.get("from", _numbers(2)),
            end=section.get("to", _numbers(2)),
            thickness=section.get("thickness", _positive, thickness),
            height=section.get("height", _positive, height),
            openings=tuple(
                self.opening(o, f"{path}.{kind}s[{i}]", kind)
                for kind in ("door", "window")
                for i, o in enumerate(section.get(f"{kind}s", _list, []))
            ),
        )
        section.done()
        if wall.length <= 0.0:
            raise WorldProblem(path, "wall has zero length ('from' equals 'to')")
        spans = sorted((o.at - o.width / 2.0, o.at + o.width / 2.0) for o in wall.openings)
        for (_, s1), (t0, _) in itertools.pairwise(spans):
            if t0 < s1:
                raise WorldProblem(
                    path, f"openings overlap between {t0:.2f} m and {s1:.2f} m along the wall"
                )
        for o in wall.openings:
            if o.at - o.width / 2.0 < 0.0 or o.at + o.width / 2.0 > wall.length:
                raise WorldProblem(
                    path,
                    f"{o.kind} at {o.at} m (width {o.width} m) does not fit in the {wall.length:.2f} m wall",
                )
            if o.sill + o.height > wall.height:
                raise WorldProblem(
                    path, f"{o.kind} at {o.at} m is taller than the wall ({wall.height} m)"
                )
        return wall

    def opening(self, data: Any, path: str, kind: str) -> Opening:
        section = _Section(data, path)
        opening = Opening(
            kind=kind,
            at=section.get("at", _non_negative),
            width=section.get("width", _positive, 0.9 if kind == "door" else 1.2),
            height=section.get("height", _positive, 2.1 if kind == "door" else 1.2),
            sill=section.get("sill", _non_negative, 0.0 if kind == "door" else 0.9),
        )
        section.done()
        return opening

    def solid(self, data: Any, path: str, kind: str) -> Solid:
        section = _Section(data, path)
        instance_id = section.get("id", _text)
        category = section.get("category", _text)
        x, y, yaw_deg = section.get("pose", _numbers(3))
        z = section.get("z", _non_negative, 0.0)
        shape = section.get("shape", _choice(SHAPES), "box")
        mesh = section.get("mesh", lambda v, p: self.mesh_path(v, p), None)
        size = section.get("size", _numbers(3), None)
        color = section.get("color", _color, (0.6, 0.6, 0.6))
        inside = section.get("inside", _text, None)
        section.done()
        if shape == "mesh":
            if mesh is None:
                raise WorldProblem(path, "shape 'mesh' needs a 'mesh' file")
            if size is None:
                size = _mesh_size(mesh, section.key_path("mesh"))
        elif mesh is not None:
            raise WorldProblem(
                section.key_path("mesh"), f"'mesh' is only for shape 'mesh', not {shape!r}"
            )
        if size is None:
            raise WorldProblem(path, "missing required key 'size'")
        if any(s <= 0.0 for s in size):
            raise WorldProblem(section.key_path("size"), f"sizes must be > 0, got {list(size)}")
        if shape == "cylinder" and not math.isclose(size[0], size[1], rel_tol=1e-6):
            raise WorldProblem(
                section.key_path("size"), "a cylinder needs equal x and y sizes (its diameter)"
            )
        box = Box(x=x, y=y, yaw=math.radians(yaw_deg), z=z, size=size)
        return Solid(
            id=instance_id,
            category=category.lower(),
            kind=kind,
            box=box,
            color=color,
            shape=shape,
            mesh=mesh,
            inside=inside,
        )

    def spawn(self, data: Any, path: str) -> SpawnArea:
        section = _Section(data, path)
        spawn = SpawnArea(
            label=section.get("label", _text), polygon=section.get("polygon", _polygon)
        )
        section.done()
        return spawn

    def mesh_path(self, value: Any, path: str) -> Path:
        mesh = (self.path.parent / _text(value, path)).resolve()
        if not mesh.is_file():
            raise WorldProblem(path, f"mesh file {str(value)!r} not found (looked for {mesh})")
        return mesh


def _mesh_size(mesh: Path, path: str) -> tuple[float, float, float]:
    import open3d as o3d  # deferred: loading a world without meshes needs no open3d

    legacy = o3d.io.read_triangle_mesh(str(mesh))
    if len(legacy.triangles) == 0:
        raise WorldProblem(path, f"mesh file {mesh.name!r} has no triangles open3d can read")
    extent = legacy.get_axis_aligned_bounding_box().get_extent()
    return (float(extent[0]), float(extent[1]), float(extent[2]))


def validate(world: World, tolerance: float = 0.02, check_overlaps: bool = True) -> None:
    """Check the world's consistency; raises `WorldProblem` with the offending key path."""
    seen_ids: dict[str, str] = {}
    for index, area in enumerate(world.areas):
        _unique(seen_ids, area.id, f"areas[{index}].id", "area id")
    labels: dict[str, str] = {}
    for index, area in enumerate(world.areas):
        _unique(labels, area.label.lower(), f"areas[{index}].label", "region label")
        for r_index, region in enumerate(area.regions):
            key = f"areas[{index}].regions[{r_index}]"
            _unique(labels, region.label.lower(), f"{key}.label", "region label")
            if not area.shape.buffer(tolerance).covers(region.shape):
                raise WorldProblem(
                    f"{key}.polygon",
                    f"region {region.label!r} reaches outside its area {area.label!r}",
                )
    for i, a in enumerate(world.areas):
        for b in world.areas[i + 1 :]:
            if a.shape.buffer(-tolerance).intersects(b.shape.buffer(-tolerance)):
                raise WorldProblem(
                    f"areas[{i}].polygon", f"areas {a.label!r} and {b.label!r} overlap"
                )
    footprint = world.footprint.buffer(tolerance)
    solid_paths = _solid_paths(world)
    instance_ids: dict[str, str] = {}
    all_ids = {s.id for s in world.solids}
    for solid, path in zip(world.solids, solid_paths, strict=True):
        _unique(instance_ids, solid.id, f"{path}.id", "instance id")
        if not footprint.covers(Point(solid.box.x, solid.box.y)):
            raise WorldProblem(
                f"{path}.pose",
                f"{solid.id!r} at ({solid.box.x:g}, {solid.box.y:g}) is outside every area",
            )
        if solid.inside is not None and solid.inside not in all_ids:
            raise WorldProblem(
                f"{path}.inside", f"{solid.id!r} is inside unknown instance {solid.inside!r}"
            )
    for index, spawn in enumerate(world.spawn_areas):
        if not footprint.covers(spawn.shape):
            raise WorldProblem(
                f"spawn_areas[{index}].polygon",
                f"spawn area {spawn.label!r} reaches outside every area",
            )
    if check_overlaps:
        _check_overlaps(world, tolerance, solid_paths)


def _unique(seen: dict[str, str], value: str, path: str, what: str) -> None:
    if value in seen:
        raise WorldProblem(path, f"{what} {value!r} is used twice (first at {seen[value]})")
    seen[value] = path


def _solid_paths(world: World) -> list[str]:
    """The key path of each solid in the file ("furniture[3]"), aligned with world.solids."""
    counters = {"furniture": 0, "object": 0}
    paths: list[str] = []
    for solid in world.solids:
        section = "furniture" if solid.kind == "furniture" else "objects"
        paths.append(f"{section}[{counters[solid.kind]}]")
        counters[solid.kind] += 1
    return paths


def _check_overlaps(world: World, tolerance: float, solid_paths: list[str]) -> None:
    """Solids may touch (a cup on a table) but not interpenetrate by more than `tolerance`."""
    boxes: list[tuple[str, str, Box, Polygon]] = [
        (s.id, path, s.box, s.footprint())
        for s, path in zip(world.solids, solid_paths, strict=True)
    ]
    boxes += [
        (f"wall {w.id!r}", f"walls[{i}]", b, b.footprint())
        for i, w in enumerate(world.walls)
        for _, b in w.pieces()
    ]
    shrunk = [shape.buffer(-tolerance / 2.0) for *_, shape in boxes]
    if not shrunk:
        return  # nothing to overlap (and shapely's tree refuses an empty query)
    tree = STRtree(shrunk)
    containers = {s.id: s.inside for s in world.solids if s.inside}
    for i, j in zip(*tree.query(shrunk, predicate="intersects"), strict=True):
        if i >= j:
            continue
        (id_a, path_a, a, _), (id_b, path_b, b, _) = boxes[i], boxes[j]
        if id_a.startswith("wall ") and id_b.startswith("wall "):
            continue  # wall pieces meet at corners by design
        if containers.get(id_a) == id_b or containers.get(id_b) == id_a:
            continue
        z_overlap = min(a.top, b.top) - max(a.z, b.z)
        if z_overlap > tolerance:
            # Name the solid declared later: it is the one most likely just added.
            path = path_a if id_b.startswith("wall ") else path_b
            raise WorldProblem(path, f"{id_a} and {id_b} overlap by more than {tolerance} m")


def world_path(name_or_path: str) -> Path:
    """A built-in world name ("office") or a path to a world YAML file."""
    candidate = Path(name_or_path)
    if candidate.suffix in (".yaml", ".yml") or candidate.exists():
        return candidate
    builtin = resources.files(BUILTIN_PACKAGE) / BUILTIN_DIR / f"{name_or_path}.yaml"
    if builtin.is_file():
        return Path(str(builtin))
    names = ", ".join(sorted(builtin_world_names()))
    raise WorldError(
        f"unknown world {name_or_path!r}: built-in worlds are {names}, 'ithor:<room>', or a .yaml path"
    )


def builtin_world_names() -> list[str]:
    folder = resources.files(BUILTIN_PACKAGE) / BUILTIN_DIR
    return sorted(p.name[: -len(".yaml")] for p in folder.iterdir() if p.name.endswith(".yaml"))


def load_world_file(path: Path) -> World:
    """Parse and validate a world YAML file; every problem is one `WorldError` line."""
    data, lines = read_document(path, "world file", WorldError)
    with located_problems(path, lines, WorldError):
        parser = _Parser(path)
        world, tolerance, check_overlaps = parser.world(data)
        check_size(world)
        validate(world, tolerance, check_overlaps=check_overlaps)
    return world


def check_size(world: World) -> None:
    """The world's maps fit the memory budget (nava3_bt/limits.py): the simulator rasterises
    the whole floor, so a 60 km area would ask for terabytes before anything ran."""
    x0, y0, x1, y1 = world.bounds(margin=1.0)
    width, height = x1 - x0, y1 - y0
    if max(width, height) > MAX_WORLD_SIDE_M:
        raise WorldProblem(
            "areas",
            f"the world spans {width:.0f} x {height:.0f} m: at most {MAX_WORLD_SIDE_M:g} m a side",
        )
    pixels = (width / MAP_IMAGE_RESOLUTION_M) * (height / MAP_IMAGE_RESOLUTION_M)
    if pixels > MAX_MAP_PIXELS:
        raise WorldProblem(
            "areas",
            f"the world spans {width:.0f} x {height:.0f} m: its maps would need {pixels:.2g}"
            f" pixels at {MAP_IMAGE_RESOLUTION_M * 100:g} cm, over the limit of {MAX_MAP_PIXELS:.2g}"
            " (about 16000 m2 of bounding box)",
        )


def load_world(name_or_path: str) -> World:
    """A world by built-in name, `ithor:<room>` or YAML path."""
    if name_or_path.startswith("ithor:"):
        from nava3_bt.sim_stubs.ithor import load_ithor_world

        return load_ithor_world(name_or_path.partition(":")[2])
    return load_world_file(world_path(name_or_path))
