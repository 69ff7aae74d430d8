"""From a 3D scan (point cloud or mesh: .ply .pcd .obj .glb .gltf) to a MAPDIR: load, find
units and up axis, convert to REP 103 (z up) keeping the scan's horizontal coordinates,
level the floor (RANSAC) to z = 0, remove outliers, down-sample, bin a height band into an
occupancy grid, render a top-down colour image and the annotated global view."""

from __future__ import annotations

import contextlib
import math
import os
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import ndimage

from nava3_bt.errors import MapError
from nava3_bt.limits import MAX_WORLD_SIDE_M
from nava3_bt.mapping.annotate import LabelledRegion, annotate_global_view
from nava3_bt.mapping.grid import FREE, OCCUPIED, UNKNOWN, GridFrame, OccupancyGrid
from nava3_bt.mapping.map_directory import MapBundle

SCAN_SUFFIXES = (".ply", ".pcd", ".obj", ".glb", ".gltf", ".xyz", ".pts")
MESH_SUFFIXES = (".obj", ".glb", ".gltf")
UNIT_SCALES = {"m": 1.0, "cm": 0.01, "mm": 0.001}
CLOSING_CELLS = 7  # fine cells (of resolution / 3): gaps up to ~10 cm in a surface close


@dataclass(frozen=True)
class ScanSettings:
    resolution: float = 0.05  # m per occupancy cell
    image_resolution: float = 0.02  # m per pixel of the top-down images
    band: tuple[float, float] = (0.10, 1.2)  # m above the floor that blocks the robot
    voxel: float = 0.02  # m: down-sampling
    up_axis: str | None = None  # "y" | "z"; None: detect
    units: str | None = None  # "m" | "cm" | "mm"; None: detect
    margin: float = 0.3  # m around the scan's extent


@dataclass
class ScanReport:
    """What the conversion found and how long each step took."""

    points_loaded: int = 0
    points_kept: int = 0
    up_axis: str = ""
    units: str = ""
    floor_normal_deg: float = 0.0  # the floor plane's tilt before levelling
    floor_inliers: int = 0
    steps: dict[str, float] = field(default_factory=dict)


def _o3d():
    import open3d as o3d

    return o3d


def load_scan(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    """(N, 3) float64 points and (N, 3) colours in 0..1 (or None), as stored in the file."""
    o3d = _o3d()
    # open3d warns on stdout when a .ply holds no faces; our own messages say what matters.
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    if not path.is_file():
        raise MapError(f"{path}: no such scan file")
    suffix = path.suffix.lower()
    if suffix not in SCAN_SUFFIXES:
        raise MapError(f"{path}: unknown scan format {suffix!r}: use {', '.join(SCAN_SUFFIXES)}")
    with _native_stderr() as library_said:
        points, colours = _read_scan(o3d, path, suffix)
    if points.size == 0:
        said = f": {library_said[0]}" if library_said else ""
        raise MapError(
            f"{path}: no points could be read (empty, or not a readable {suffix} file{said})"
        )
    finite = np.isfinite(points).all(axis=1)
    points = points[finite]
    colours = colours[finite] if colours is not None and len(colours) == len(finite) else None
    if len(points) < 100:
        raise MapError(f"{path}: only {len(points)} points: not a scan of a building")
    return points, colours


def _read_scan(o3d, path: Path, suffix: str) -> tuple[np.ndarray, np.ndarray | None]:
    if suffix in MESH_SUFFIXES or (suffix == ".ply" and _ply_has_faces(path)):
        mesh = o3d.io.read_triangle_mesh(str(path))
        if len(mesh.triangles) > 0:
            # A mesh: sample its surfaces evenly (its vertices alone cluster at detail).
            area = mesh.get_surface_area()
            count = int(min(3_000_000, max(len(mesh.vertices), area / 0.0004)))
            cloud = mesh.sample_points_uniformly(number_of_points=max(count, 1000))
            colours = np.asarray(cloud.colors) if cloud.has_colors() else None
            return np.asarray(cloud.points), colours
    cloud = o3d.io.read_point_cloud(str(path))
    return np.asarray(cloud.points), (np.asarray(cloud.colors) if cloud.has_colors() else None)


@contextlib.contextmanager
def _native_stderr() -> Iterator[list[str]]:
    """Hold what C libraries (open3d's RPly, OpenCV) write straight to file descriptor 2, so
    our one-line message comes first; the lines are handed back for that message to quote."""
    said: list[str] = []
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile(mode="w+b") as held:
        os.dup2(held.fileno(), 2)
        try:
            yield said
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            held.seek(0)
            said.extend(line.strip() for line in held.read().decode(errors="replace").splitlines())


def check_extent(path: Path, points: np.ndarray) -> None:
    """The scan fits the map limits (nava3_bt/limits.py): one stray point at 1e30 would make
    the voxel grid overflow and the rasters need more memory than any machine has."""
    low, high = points.min(axis=0), points.max(axis=0)
    span = high - low
    if (span <= MAX_WORLD_SIDE_M).all():
        return
    centre = np.median(points, axis=0)
    far = points[int(np.argmax(np.abs(points - centre).max(axis=1)))]
    raise MapError(
        f"{path}: the points span {span[0]:.3g} x {span[1]:.3g} x {span[2]:.3g} m, over the"
        f" limit of {MAX_WORLD_SIDE_M:g} m a side; the farthest is at"
        f" ({far[0]:.3g}, {far[1]:.3g}, {far[2]:.3g}) m: crop stray points first"
    )


def _ply_has_faces(path: Path) -> bool:
    """Whether a .ply declares faces (a mesh), from its header: reading it twice costs."""
    with path.open("rb") as file:
        header = file.read(4096).split(b"end_header")[0]
    for line in header.splitlines():
        words = line.split()
        if len(words) == 3 and words[:2] == [b"element", b"face"]:
            return words[2] != b"0"
    return False


def detect_up_axis(points: np.ndarray) -> str:
    """y-up (glTF, most phone scanners) or z-up: a storey is far wider than it is tall."""
    extent = np.percentile(points, 99, axis=0) - np.percentile(points, 1, axis=0)
    return "y" if extent[1] < extent[2] else "z"


def detect_units(height_extent: float) -> str:
    """From the storey's height (floor to ceiling or to the tallest furniture): 1.5-15 units
    is metres, 150-1500 centimetres, 1500-15000 millimetres."""
    for units, (low, high) in (
        ("m", (0.5, 15.0)),
        ("cm", (50.0, 1500.0)),
        ("mm", (1500.0, 15000.0)),
    ):
        if low <= height_extent <= high:
            return units
    raise MapError(
        f"cannot tell the scan's units from its height ({height_extent:.3g} units):"
        " give --units m|cm|mm"
    )


def to_rep103(points: np.ndarray, up_axis: str) -> np.ndarray:
    """Robot convention, z up. y-up (x, y, z) -> (x, -z, y): a rotation about x, so the map is
    not mirrored and its x/y are the scan's x and -z (glTF's forward is -z)."""
    if up_axis == "z":
        return points.copy()
    if up_axis == "y":
        return np.column_stack([points[:, 0], -points[:, 2], points[:, 1]])
    raise MapError(f"unknown up axis {up_axis!r}: use y or z")


def level_floor(points: np.ndarray, report: ScanReport, threshold: float = 0.02) -> np.ndarray:
    """Find the floor with RANSAC among the lowest points and rotate/shift it onto z = 0."""
    o3d = _o3d()
    z = points[:, 2]
    low = points[z < np.percentile(z, 2) + 0.4]  # the floor is among the lowest 40 cm
    if len(low) < 50:
        raise MapError("no floor plane found: too few points near the bottom of the scan")
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(low))
    o3d.utility.random.seed(0)  # RANSAC draws at random: the same scan gives the same map
    # A plane through the lowest points; a tilted or non-planar bottom is no floor.
    plane, inliers = cloud.segment_plane(
        distance_threshold=threshold, ransac_n=3, num_iterations=400
    )
    normal = np.asarray(plane[:3], dtype=float)
    normal /= np.linalg.norm(normal)
    if normal[2] < 0:
        normal, plane = -normal, [-v for v in plane]
    tilt = math.degrees(math.acos(min(1.0, abs(normal[2]))))
    report.floor_normal_deg = round(tilt, 2)
    report.floor_inliers = len(inliers)
    # A floor is most of the bottom of a room and spans much of its extent; the bottom cap
    # of a round object, or a shelf board, is neither.
    spread = np.ptp(low[inliers][:, :2], axis=0).prod() if len(inliers) else 0.0
    extent = np.ptp(points[:, :2], axis=0).prod()
    if tilt > 10.0 or len(inliers) < max(200, 0.2 * len(low)) or spread < 0.1 * extent:
        raise MapError(
            f"no floor plane found (best plane near the bottom: {len(inliers)} points, tilted"
            f" {tilt:.0f} deg); is this a scan of a room?"
        )
    # Rotate the floor normal onto +z (Rodrigues), then put the floor at z = 0.
    axis = np.cross(normal, [0.0, 0.0, 1.0])
    sin, cos = np.linalg.norm(axis), normal[2]
    rotation = np.eye(3)
    if sin > 1e-9:
        k = axis / sin
        kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        rotation = np.eye(3) + sin * kx + (1 - cos) * (kx @ kx)
    levelled = points @ rotation.T
    floor_height = np.median((low[inliers] @ rotation.T)[:, 2])
    levelled[:, 2] -= floor_height
    return levelled


def clean(
    points: np.ndarray, colours: np.ndarray | None, voxel: float, sparse: int = 3
) -> tuple[np.ndarray, np.ndarray | None]:
    """Voxel down-sampling, then drop stray points: those alone (fewer than `sparse` points)
    in their 10 cm cell. Stray returns and reflections are isolated; surfaces are not. (A
    grid count is linear in the points; open3d's statistical filter is ~50x slower.)"""
    o3d = _o3d()
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    if colours is not None:
        cloud.colors = o3d.utility.Vector3dVector(colours)
    cloud = cloud.voxel_down_sample(voxel)
    kept = np.asarray(cloud.points)
    kept_colours = np.asarray(cloud.colors) if cloud.has_colors() else None
    keys = np.floor(kept / 0.2).astype(np.int64)
    keys -= keys.min(axis=0)
    span = keys.max(axis=0) + 1
    flat = (keys[:, 0] * span[1] + keys[:, 1]) * span[2] + keys[:, 2]
    _, inverse, counts = np.unique(flat, return_inverse=True, return_counts=True)
    dense = counts[inverse] >= sparse
    return kept[dense], (kept_colours[dense] if kept_colours is not None else None)


def _cells(points: np.ndarray, frame: GridFrame) -> tuple[np.ndarray, np.ndarray]:
    """Flat cell index (row * width + col, row 0 at the lowest y) of each point, and which
    points fall inside the grid."""
    cols = np.floor((points[:, 0] - frame.origin_x) / frame.resolution).astype(np.int64)
    rows = np.floor((points[:, 1] - frame.origin_y) / frame.resolution).astype(np.int64)
    inside = (rows >= 0) & (rows < frame.height) & (cols >= 0) & (cols < frame.width)
    return rows * frame.width + cols, inside


def occupancy_from_points(
    points: np.ndarray, frame: GridFrame, settings: ScanSettings, ceiling: float, sub: int = 3
) -> OccupancyGrid:
    """Occupied where points lie in the height band, or where a surface between the band and
    the ceiling hides the floor (the top of a cabinet or of a wall); free where the floor
    was seen and nothing blocks; unknown elsewhere.

    Obstacles are found on a grid `sub` times finer and a cell is occupied when its centre
    is, as in a ray-cast grid: binning straight into 5 cm cells would mark every cell a wall
    face touches and make each obstacle about a cell wider than it is.
    """
    fine = GridFrame(
        frame.origin_x,
        frame.origin_y,
        frame.resolution / sub,
        frame.width * sub,
        frame.height * sub,
    )
    flat, inside = _cells(points, fine)
    flat, z = flat[inside], points[inside, 2]
    low, high = settings.band
    shape = (fine.height, fine.width)
    size = fine.width * fine.height

    def count(mask: np.ndarray) -> np.ndarray:
        return np.bincount(flat[mask], minlength=size).reshape(shape)

    blocking = count((z >= low) & (z <= high)) > 0
    floor = count(np.abs(z) < 0.05) > 0
    overhead = count((z > high) & (z < ceiling)) > 0
    occupied = blocking | (overhead & ~ndimage.maximum_filter(floor, size=3))
    # Surfaces are sampled sparsely on the fine grid: close gaps up to about 10 cm.
    closing = np.ones((CLOSING_CELLS, CLOSING_CELLS), dtype=bool)
    occupied = ndimage.binary_closing(occupied, structure=closing, border_value=0) | occupied
    centres = occupied[sub // 2 :: sub, sub // 2 :: sub]
    # A scan samples the floor sparsely too: floor seen in a cell or next to it counts.
    floor_cells = floor.reshape(frame.height, sub, frame.width, sub).any(axis=(1, 3))
    data = np.full((frame.height, frame.width), UNKNOWN, dtype=np.int8)
    data[ndimage.maximum_filter(floor_cells, size=3)] = FREE
    data[centres] = OCCUPIED
    return OccupancyGrid(data, frame)


def topdown_image(
    points: np.ndarray, colours: np.ndarray | None, frame: GridFrame, ceiling: float
) -> np.ndarray:
    """North-up RGB: each pixel the colour of its highest point below the ceiling cut."""
    keep = points[:, 2] < ceiling
    pts = points[keep]
    cols = colours[keep] if colours is not None else None
    flat, inside = _cells(pts, frame)
    flat, pts = flat[inside], pts[inside]
    if cols is None:
        # No colours in the scan: shade by height, so furniture still reads.
        shade = np.clip(0.35 + 0.5 * pts[:, 2] / max(ceiling, 1e-6), 0, 1)
        cols = np.column_stack([shade, shade, shade])
    else:
        cols = cols[inside]
    order = np.lexsort((pts[:, 2], flat))  # per cell, the highest point last
    image = np.full((frame.height * frame.width, 3), 255, dtype=np.uint8)
    ranked = flat[order]
    top = np.append(ranked[1:] != ranked[:-1], True)  # the last (highest) point of each cell
    image[ranked[top]] = (np.clip(cols[order][top], 0, 1) * 255).astype(np.uint8)
    return np.flipud(image.reshape(frame.height, frame.width, 3))


def scan_to_bundle(
    path: Path,
    regions: list[LabelledRegion],
    settings: ScanSettings | None = None,
    progress: Callable[[str], None] = lambda message: None,
) -> tuple[MapBundle, ScanReport]:
    settings = settings or ScanSettings()
    report = ScanReport()

    def step(name: str, began: float) -> float:
        now = time.perf_counter()
        report.steps[name] = round(now - began, 3)
        progress(f"{name}: {now - began:.2f} s")
        return now

    began = time.perf_counter()
    points, colours = load_scan(path)
    report.points_loaded = len(points)
    began = step(f"load {len(points):,} points", began)
    up = settings.up_axis or detect_up_axis(points)
    points = to_rep103(points, up)
    height = float(np.percentile(points[:, 2], 99.5) - np.percentile(points[:, 2], 0.5))
    units = settings.units or detect_units(height)
    points *= UNIT_SCALES[units]
    report.up_axis, report.units = up, units
    check_extent(path, points)
    began = step(f"axes and units (up {up}, {units})", began)
    points, colours = clean(points, colours, settings.voxel)
    report.points_kept = len(points)
    began = step(f"down-sample and remove outliers ({len(points):,} kept)", began)
    points = level_floor(points, report)
    began = step(
        f"floor (tilt {report.floor_normal_deg:.1f} deg, {report.floor_inliers:,} inliers)", began
    )
    # The grid's origin on a round multiple of its cell size: maps of one building line up.
    x0, y0 = (
        np.floor((points[:, :2].min(axis=0) - settings.margin) / settings.resolution)
        * settings.resolution
    )
    x1, y1 = points[:, :2].max(axis=0) + settings.margin
    frame = GridFrame.covering((float(x0), float(y0), float(x1), float(y1)), settings.resolution)
    ceiling = float(np.percentile(points[:, 2], 99.0)) - 0.25
    grid = occupancy_from_points(points, frame, settings, ceiling)
    began = step("occupancy grid", began)
    image_frame = GridFrame.covering(
        (float(x0), float(y0), float(x1), float(y1)), settings.image_resolution
    )
    topdown = topdown_image(points, colours, image_frame, ceiling)
    annotated = annotate_global_view(topdown, image_frame, regions) if regions else topdown.copy()
    step("top-down and annotated views", began)
    bundle = MapBundle(
        grid=grid,
        topdown=topdown,
        annotated=annotated,
        image_frame=image_frame,
        regions=regions,
        source=str(path),
        extra={
            "up_axis": up,
            "units": units,
            "band": list(settings.band),
            "scan": {"points": report.points_loaded},
        },
    )
    return bundle, report
