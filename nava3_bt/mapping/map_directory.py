"""MAPDIR: a map on disk in ROS map_server conventions plus NavA3's own layers.

map.yaml        map_server fields (image, resolution, origin, thresholds, negate, mode)
                and a `nava3:` block with our fields (frame, source, layers, ...)
occupancy.npy   int8 OccupancyGrid values (-1 unknown, 0 free, 100 occupied), row 0 at
                the lowest y
occupancy.png   the same grid as map_server reads it (top row = highest y)
topdown.png     rendered top-down colour view (north-up)
annotated.png   the annotated global view given to the Reasoning-VLM
regions.yaml    labelled room and region polygons in the map frame
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import yaml

from nava3_bt.errors import MapError
from nava3_bt.mapping.annotate import LabelledRegion
from nava3_bt.mapping.grid import FREE, OCCUPIED, UNKNOWN, GridFrame, OccupancyGrid
from nava3_bt.mapping.regions_file import load_regions

FORMAT_VERSION = 1
# map_server's trinary reading: p = (255 - pixel) / 255; occupied if p > 0.65, free if < 0.196.
PIXEL_FREE, PIXEL_OCCUPIED, PIXEL_UNKNOWN = 254, 0, 205
OCCUPIED_THRESH, FREE_THRESH = 0.65, 0.196


@dataclass
class MapBundle:
    """Everything a MAPDIR holds, in memory."""

    grid: OccupancyGrid
    topdown: np.ndarray  # RGB north-up
    annotated: np.ndarray  # RGB north-up
    image_frame: GridFrame  # the grid the two images are drawn on
    regions: list[LabelledRegion]
    source: str
    extra: dict[str, Any] = field(default_factory=dict)


def occupancy_to_pgm(grid: OccupancyGrid) -> np.ndarray:
    image = np.full(grid.data.shape, PIXEL_UNKNOWN, dtype=np.uint8)
    image[grid.data == FREE] = PIXEL_FREE
    image[grid.data == OCCUPIED] = PIXEL_OCCUPIED
    return np.flipud(image)


def write_map_directory(out: Path, bundle: MapBundle) -> list[Path]:
    """Write a MAPDIR; returns the files written."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise MapError(f"cannot create map directory {out}: {exc.strerror or exc}") from None
    grid, frame = bundle.grid, bundle.grid.frame
    files = {
        "occupancy.npy": lambda p: np.save(p, grid.data.astype(np.int8)),
        "occupancy.png": lambda p: _write_image(p, occupancy_to_pgm(grid)),
        "topdown.png": lambda p: _write_image(p, bundle.topdown),
        "annotated.png": lambda p: _write_image(p, bundle.annotated),
        "regions.yaml": lambda p: p.write_text(
            yaml.safe_dump(regions_document(bundle.regions), sort_keys=False)
        ),
    }
    written = []
    for name, write in files.items():
        write(out / name)
        written.append(out / name)
    meta = {
        "image": "occupancy.png",
        "mode": "trinary",
        "resolution": frame.resolution,
        "origin": [frame.origin_x, frame.origin_y, 0.0],
        "negate": 0,
        "occupied_thresh": OCCUPIED_THRESH,
        "free_thresh": FREE_THRESH,
        "nava3": {
            "format_version": FORMAT_VERSION,
            "frame": "map",
            "source": bundle.source,
            "occupancy": "occupancy.npy",
            "topdown": "topdown.png",
            "annotated": "annotated.png",
            "regions": "regions.yaml",
            "image_resolution": bundle.image_frame.resolution,
            "image_origin": [bundle.image_frame.origin_x, bundle.image_frame.origin_y],
            "up_axis": "z",
            "units": "m",
            **bundle.extra,
        },
    }
    (out / "map.yaml").write_text(yaml.safe_dump(meta, sort_keys=False))
    written.insert(0, out / "map.yaml")
    return written


def regions_document(regions: list[LabelledRegion]) -> dict[str, Any]:
    """The regions file: rooms with their finer regions, polygons in the map frame."""
    rooms = []
    for room in (r for r in regions if r.level == "room"):
        entry: dict[str, Any] = {"label": room.label, "polygon": [list(p) for p in room.polygon]}
        subs = [r for r in regions if r.level == "region" and r.room == room.label]
        if subs:
            entry["regions"] = [
                {"label": s.label, "polygon": [list(p) for p in s.polygon]} for s in subs
            ]
        rooms.append(entry)
    return {"frame": "map", "rooms": rooms}


def read_map_directory(path: Path) -> MapBundle:
    """A MAPDIR read back: grid, images, regions (read once), checked for consistency.

    `extra` holds map.yaml itself, for the fields only some commands need.
    """
    meta_path = path / "map.yaml"
    try:
        meta = yaml.safe_load(meta_path.read_text())
    except OSError as exc:
        raise MapError(f"{meta_path}: cannot read ({exc.strerror or exc})") from None
    except yaml.YAMLError as exc:
        raise MapError(f"{meta_path}: malformed YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(meta, dict) or "resolution" not in meta or "origin" not in meta:
        raise MapError(f"{meta_path}: not a map_server map.yaml (needs resolution and origin)")
    ours = meta.get("nava3", {})
    npy = path / ours.get("occupancy", "occupancy.npy")
    try:
        data = np.load(npy)
    except (OSError, ValueError) as exc:
        raise MapError(f"{npy}: cannot read occupancy grid ({exc})") from None
    if (
        data.dtype != np.int8
        or data.ndim != 2
        or not np.isin(data, (UNKNOWN, FREE, OCCUPIED)).all()
    ):
        raise MapError(f"{npy}: expected a 2-D int8 grid of -1/0/100 values")
    frame = GridFrame(
        origin_x=float(meta["origin"][0]),
        origin_y=float(meta["origin"][1]),
        resolution=float(meta["resolution"]),
        width=data.shape[1],
        height=data.shape[0],
    )
    images = {}
    for layer in ("annotated", "topdown"):
        image_path = path / ours.get(layer, f"{layer}.png")
        image = cv2.imread(str(image_path))
        if image is None:
            raise MapError(f"{path}: cannot read {image_path.name}")
        images[layer] = cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
    origin = ours.get("image_origin", meta["origin"][:2])
    height, width = images["annotated"].shape[:2]
    image_frame = GridFrame(
        float(origin[0]),
        float(origin[1]),
        float(ours.get("image_resolution", meta["resolution"])),
        width,
        height,
    )
    regions_path = path / ours.get("regions", "regions.yaml")
    regions = load_regions(regions_path, allow_empty=True) if regions_path.exists() else []
    return MapBundle(
        grid=OccupancyGrid(data=data, frame=frame),
        topdown=images["topdown"],
        annotated=images["annotated"],
        image_frame=image_frame,
        regions=regions,
        source=str(ours.get("source", "")),
        extra=meta,
    )


def _write_image(path: Path, rgb_or_gray: np.ndarray) -> None:
    image = rgb_or_gray if rgb_or_gray.ndim == 2 else cv2.cvtColor(rgb_or_gray, cv2.COLOR_RGB2BGR)
    if not cv2.imwrite(str(path), image):
        raise MapError(f"cannot write image {path}")
