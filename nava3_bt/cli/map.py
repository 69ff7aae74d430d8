"""`nava3 map build|show`: maps of real buildings from a 3D scan or a ROS map, and a view of
a MAPDIR with grid coordinates for drawing regions."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import cv2
import numpy as np

from nava3_bt.errors import MapError, UserError
from nava3_bt.mapping.annotate import annotate_global_view
from nava3_bt.mapping.grid import GridFrame, OccupancyGrid
from nava3_bt.mapping.map_directory import MapBundle, read_map_directory, write_map_directory
from nava3_bt.mapping.regions_file import check_regions_against_map, load_regions
from nava3_bt.mapping.ros_map import grid_image, read_ros_map
from nava3_bt.mapping.scan_to_map import SCAN_SUFFIXES, ScanSettings, scan_to_bundle


def _band(text: str) -> tuple[float, float]:
    try:
        low, high = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected LOW,HIGH in metres, got {text!r}") from None
    if not 0.0 <= low < high:
        raise argparse.ArgumentTypeError(f"the band needs 0 <= LOW < HIGH, got {text!r}")
    return low, high


def add_map_commands(subparsers: argparse._SubParsersAction) -> None:
    maps = subparsers.add_parser(
        "map",
        help="maps of real buildings: from a 3D scan or a ROS map to a MAPDIR",
        description="Build the robot's maps of a real building. Formats: docs/maps.md.",
    )
    actions = maps.add_subparsers(dest="map_action", metavar="build|show", required=True)
    build = actions.add_parser(
        "build",
        help="a MAPDIR from a scan (.ply .pcd .obj .glb ...), a ROS map.yaml or a ROS 2 map topic",
        description="Build a MAPDIR (occupancy grid in ROS conventions, top-down view, annotated"
        " global view) from SOURCE: a point cloud or mesh as exported by Polycam, 3D Scanner App,"
        " Scaniverse or a SLAM system (units and up axis are detected: y-up scans become z-up with"
        " (x, y, z) -> (x, -z, y), never mirrored), a ROS map_server map.yaml, or (--from-topic"
        " /map, no SOURCE) one nav_msgs/OccupancyGrid received over DDS from a running map_server"
        " or slam_toolbox (extra .[ros2]; docs/ros2.md)."
        " Without --regions the map has no annotation; the local policy can still use it.",
    )
    build.add_argument("source", type=Path, nargs="?", default=None, metavar="SOURCE")
    build.add_argument(
        "--from-topic",
        default=None,
        metavar="TOPIC",
        help="receive the map from this ROS 2 topic instead of SOURCE (reliable, transient local:"
        " a map published before we subscribe arrives)",
    )
    build.add_argument(
        "--domain-id",
        type=int,
        default=None,
        metavar="N",
        help="DDS domain of --from-topic (default ROS_DOMAIN_ID, else 0)",
    )
    build.add_argument(
        "--network-interface",
        default=None,
        metavar="NIC",
        help="the network interface DDS uses for --from-topic, e.g. eth0 (default CYCLONEDDS_URI"
        " or automatic)",
    )
    build.add_argument(
        "--timeout",
        type=float,
        default=10.0,
        metavar="S",
        help="seconds to wait for the map on --from-topic (default 10)",
    )
    build.add_argument(
        "--regions",
        type=Path,
        default=None,
        metavar="REGIONS.yaml",
        help="labelled rooms and regions in the map frame",
    )
    build.add_argument("--out", type=Path, required=True, metavar="MAPDIR")
    defaults = ScanSettings()
    build.add_argument(
        "--resolution",
        type=float,
        default=defaults.resolution,
        metavar="M",
        help=f"occupancy cell size (default {defaults.resolution})",
    )
    build.add_argument(
        "--band",
        type=_band,
        default=defaults.band,
        metavar="LOW,HIGH",
        help="heights above the floor that block the robot (default 0.1,1.2: set HIGH to your robot's height)",
    )
    build.add_argument(
        "--up", choices=("y", "z"), default=None, help="the scan's up axis (default: detect)"
    )
    build.add_argument(
        "--units",
        choices=("m", "cm", "mm"),
        default=None,
        help="the scan's units (default: detect)",
    )
    build.add_argument(
        "--voxel",
        type=float,
        default=defaults.voxel,
        metavar="M",
        help=f"down-sampling voxel (default {defaults.voxel})",
    )
    build.set_defaults(handler=map_build)
    show = actions.add_parser(
        "show",
        help="the annotated view of a MAPDIR with grid coordinates, for drawing regions",
        description="Draw MAPDIR's annotated view with a metric grid and coordinate labels, so a"
        " person can read off the map-frame corners of rooms and regions for a regions file.",
    )
    show.add_argument("mapdir", type=Path, metavar="MAPDIR")
    show.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="FILE.png",
        help="default MAPDIR/annotated_grid.png",
    )
    show.add_argument(
        "--spacing", type=float, default=1.0, metavar="M", help="grid line spacing (default 1 m)"
    )
    show.set_defaults(handler=map_show)


def map_build(args: argparse.Namespace) -> int:
    if args.resolution <= 0 or args.voxel <= 0:
        raise UserError("--resolution and --voxel must be positive")
    if (args.source is None) == (args.from_topic is None):
        raise UserError("give either SOURCE or --from-topic TOPIC")
    if args.from_topic is not None:
        topic = _topic_options(args)  # checked before the regions file is read
    regions = load_regions(args.regions) if args.regions else []
    source: Path = args.source
    if args.from_topic is not None:
        grid, details = _grid_from_topic(topic, args)
        bundle = _grid_bundle(grid, regions, f"ros2:{topic}", {"ros_topic": details})
        print(
            f"map: received {topic} ({grid.frame.width} x {grid.frame.height} cells at"
            f" {grid.frame.resolution} m, origin {grid.frame.origin_x:g}, {grid.frame.origin_y:g})",
            file=sys.stderr,
        )
    elif source.suffix.lower() in (".yaml", ".yml"):
        grid, info = read_ros_map(source)
        bundle = _grid_bundle(grid, regions, str(source), {"ros_map": info})
        print(
            f"map: read ROS map {source} ({grid.frame.width} x {grid.frame.height} cells at {grid.frame.resolution} m)",
            file=sys.stderr,
        )
    elif source.suffix.lower() in SCAN_SUFFIXES or not source.suffix:
        settings = ScanSettings(
            resolution=args.resolution,
            band=args.band,
            voxel=args.voxel,
            up_axis=args.up,
            units=args.units,
        )
        bundle, report = scan_to_bundle(
            source,
            regions,
            settings,
            progress=lambda m: print(f"map: {m}", file=sys.stderr, flush=True),
        )
        bundle.extra["scan"] = {
            "points": report.points_loaded,
            "kept": report.points_kept,
            "floor_tilt_deg": report.floor_normal_deg,
            "steps_s": report.steps,
        }
    else:
        raise MapError(f"{source}: not a scan ({', '.join(SCAN_SUFFIXES)}) or a ROS map .yaml")
    if regions:
        check_regions_against_map(regions, bundle.grid, str(args.regions))
    written = write_map_directory(args.out, bundle)
    counts = bundle.grid.counts()
    print(
        f"map: {args.out}: {bundle.grid.frame.width} x {bundle.grid.frame.height} cells,"
        f" {counts.get('free', 0)} free / {counts.get('occupied', 0)} occupied / {counts.get('unknown', 0)} unknown;"
        f" {len(regions)} regions; {len(written)} files"
    )
    return 0


def _grid_bundle(grid: OccupancyGrid, regions: list, source: str, extra: dict) -> MapBundle:
    """A MAPDIR's contents from a ROS grid: the images are the grid itself, drawn."""
    image = grid_image(grid)
    return MapBundle(
        grid=grid,
        topdown=image,
        annotated=annotate_global_view(image, grid.frame, regions) if regions else image.copy(),
        image_frame=grid.frame,
        regions=regions,
        source=source,
        extra=extra,
    )


def _topic_options(args: argparse.Namespace) -> str:
    """--from-topic's options checked, before anything opens: the topic name."""
    from nava3_bt.limits import within

    within("--timeout", args.timeout, 0.1, 3600.0)
    try:
        import cyclonedds  # noqa: F401
        import rosbags  # noqa: F401  (the message definitions)

        from nava3_bt.ros2.map_topic import check_map_topic, domain_id_from
    except ImportError:
        raise UserError("--from-topic needs the ros2 extra: pip install -e '.[ros2]'") from None
    args.domain_id = domain_id_from(args.domain_id, os.environ.get("ROS_DOMAIN_ID"))
    return check_map_topic(args.from_topic)


def _grid_from_topic(topic: str, args: argparse.Namespace) -> tuple[OccupancyGrid, dict]:
    from nava3_bt.ros2.map_topic import grid_from_message, receive_map

    print(
        f"map: waiting up to {args.timeout:g} s for {topic} on DDS domain {args.domain_id}",
        file=sys.stderr,
        flush=True,
    )
    message = receive_map(
        topic,
        domain_id=args.domain_id,
        network_interface=args.network_interface,
        timeout=args.timeout,
    )
    return grid_from_message(message, topic)


def map_show(args: argparse.Namespace) -> int:
    bundle = read_map_directory(args.mapdir)
    frame = bundle.image_frame
    drawn = draw_coordinate_grid(
        cv2.cvtColor(bundle.annotated, cv2.COLOR_RGB2BGR), frame, args.spacing
    )
    out = args.out or args.mapdir / "annotated_grid.png"
    if not cv2.imwrite(str(out), drawn):
        raise MapError(f"cannot write {out}")
    x0, y0, x1, y1 = frame.bounds
    print(
        f"{out}: map frame x {x0:.2f}..{x1:.2f} m, y {y0:.2f}..{y1:.2f} m; grid every {args.spacing:g} m"
    )
    rooms = [r.label for r in bundle.regions if r.level == "room"]
    if rooms:
        print(f"regions: {', '.join(rooms)}")
    return 0


def draw_coordinate_grid(image: np.ndarray, frame: GridFrame, spacing: float) -> np.ndarray:
    """Grid lines every `spacing` m with their map-frame coordinates (image is north-up BGR)."""
    out = image.copy()
    height = image.shape[0]
    x0, y0, x1, y1 = frame.bounds
    start_x = np.ceil(x0 / spacing) * spacing
    for x in np.arange(start_x, x1, spacing):
        col = round((x - frame.origin_x) / frame.resolution)
        cv2.line(out, (col, 0), (col, height - 1), (200, 60, 60), 1)
        cv2.putText(
            out,
            f"{x:g}",
            (col + 2, height - 6),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.4,
            (160, 30, 30),
            1,
            cv2.LINE_AA,
        )
    start_y = np.ceil(y0 / spacing) * spacing
    for y in np.arange(start_y, y1, spacing):
        row = round(height - 1 - (y - frame.origin_y) / frame.resolution)
        cv2.line(out, (0, row), (image.shape[1] - 1, row), (200, 60, 60), 1)
        cv2.putText(
            out,
            f"{y:g}",
            (2, row - 3),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.4,
            (160, 30, 30),
            1,
            cv2.LINE_AA,
        )
    return out
