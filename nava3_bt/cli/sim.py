"""`nava3 sim ...`: look at simulated worlds (render a view, write a map, list worlds)."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from nava3_bt.cli.arguments import add_seed_argument, add_world_argument, parse_pose
from nava3_bt.errors import UserError
from nava3_bt.frames import CameraIntrinsics, CameraMount, Pose2D, world_from_base
from nava3_bt.images import colorize_depth, colorize_instances, write_rgb
from nava3_bt.mapping.map_directory import write_map_directory
from nava3_bt.sim_stubs.world import World

SIM_NOTE = "SIMULATED: rendered from the world model, not a real sensor"


def add_sim_commands(subparsers: argparse._SubParsersAction) -> None:
    sim = subparsers.add_parser(
        "sim",
        help="look at simulated worlds: render a camera view, write a map, list worlds",
        description="Tools to look at the simulated worlds the executive runs in.",
    )
    commands = sim.add_subparsers(dest="sim_command", metavar="COMMAND", required=True)

    render = commands.add_parser(
        "render",
        help="render RGB, depth and instance ids from a pose",
        description="Render one RGB-D view (plus instance ids) of a world from a robot pose and write "
        "rgb.png, depth.png (colourised), instances.png and frame.json to --out.",
    )
    add_world_argument(render)
    render.add_argument(
        "--pose",
        required=True,
        type=parse_pose,
        metavar="X,Y,YAW",
        help="robot pose in the world frame: metres, metres, yaw in degrees CCW from +x",
    )
    render.add_argument(
        "--out", required=True, type=Path, metavar="DIR", help="output directory (created)"
    )
    render.add_argument(
        "--camera-height",
        type=float,
        default=1.0,
        metavar="M",
        help="camera height above the floor (default 1.0)",
    )
    render.add_argument(
        "--pitch",
        type=float,
        default=10.0,
        metavar="DEG",
        help="camera pitch, positive looks down (default 10)",
    )
    render.add_argument(
        "--width", type=int, default=640, help="image width in pixels (default 640)"
    )
    render.add_argument(
        "--height", type=int, default=480, help="image height in pixels (default 480)"
    )
    render.add_argument(
        "--fx",
        type=float,
        default=606.0,
        help="focal length x in pixels (default 606, the D435i colour stream)",
    )
    render.add_argument(
        "--fy", type=float, default=606.0, help="focal length y in pixels (default 606)"
    )
    render.add_argument(
        "--cx",
        type=float,
        default=None,
        help="principal point x (default 335 at 640 wide, else width/2)",
    )
    render.add_argument(
        "--cy",
        type=float,
        default=None,
        help="principal point y (default 239 at 480 high, else height/2)",
    )
    render.add_argument(
        "--depth-noise", action="store_true", help="add D435-like depth noise and dropouts"
    )
    add_seed_argument(render, help="seed of the depth noise (default 0)")
    render.set_defaults(handler=render_command)

    map_cmd = commands.add_parser(
        "map",
        help="write a map directory (ROS map_server layout) of a world",
        description="Write map.yaml, occupancy.npy, occupancy.png, topdown.png, annotated.png and regions.yaml "
        "for a world (format: docs/map-directory.md).",
    )
    add_world_argument(map_cmd)
    map_cmd.add_argument(
        "--out", required=True, type=Path, metavar="DIR", help="output map directory (created)"
    )
    map_cmd.add_argument(
        "--resolution",
        type=float,
        default=0.05,
        metavar="M",
        help="occupancy cell size (default 0.05)",
    )
    map_cmd.add_argument(
        "--image-resolution",
        type=float,
        default=0.02,
        metavar="M",
        help="metres per pixel of the top-down and annotated images (default 0.02)",
    )
    map_cmd.add_argument(
        "--robot-height",
        type=float,
        default=1.2,
        metavar="M",
        help="geometry from 0.05 m up to this height blocks the robot (default 1.2)",
    )
    map_cmd.set_defaults(handler=map_command)

    worlds = commands.add_parser("worlds", help="list the worlds you can pass to --world")
    worlds.set_defaults(handler=worlds_command)


def _load(name: str) -> World:
    from nava3_bt.sim_stubs.world_file import load_world

    return load_world(name)


def render_command(args: argparse.Namespace) -> int:
    from nava3_bt.sim_stubs.renderer import Renderer
    from nava3_bt.sim_stubs.scene import SceneGeometry
    from nava3_bt.sim_stubs.sim_camera import DepthNoise, add_depth_noise

    if args.width <= 0 or args.height <= 0 or args.fx <= 0 or args.fy <= 0:
        raise UserError("--width, --height, --fx and --fy must be positive")
    world = _load(args.world)
    pose: Pose2D = args.pose
    location = world.locate(pose.x, pose.y)
    if location.area is None:
        x0, y0, x1, y1 = world.bounds()
        raise UserError(
            f"pose ({pose.x:g}, {pose.y:g}) is outside every area of world {world.name!r}"
            f" (the world spans x {x0:.1f}..{x1:.1f}, y {y0:.1f}..{y1:.1f})"
        )
    default_c = CameraIntrinsics.d435i_color_640x480()
    intrinsics = CameraIntrinsics(
        width=args.width,
        height=args.height,
        fx=args.fx,
        fy=args.fy,
        cx=args.cx
        if args.cx is not None
        else (default_c.cx if args.width == 640 else args.width / 2.0),
        cy=args.cy
        if args.cy is not None
        else (default_c.cy if args.height == 480 else args.height / 2.0),
    )
    mount = CameraMount(height=args.camera_height, pitch_deg=args.pitch)
    geometry = SceneGeometry(world)
    world_from_camera = world_from_base(pose) @ mount.base_from_camera()
    view = Renderer(geometry, intrinsics).render(world_from_camera)
    depth = view.depth
    if args.depth_noise:
        rng = np.random.default_rng(args.seed)
        depth = add_depth_noise(depth, DepthNoise(seed=args.seed), rng)
    out: Path = args.out
    _make_dir(out)
    write_rgb(out / "rgb.png", view.rgb)
    write_rgb(out / "depth.png", colorize_depth(depth))
    write_rgb(out / "instances.png", colorize_instances(view.instance_ids))
    np.save(out / "depth.npy", depth)
    np.save(out / "instances.npy", view.instance_ids)
    visible, pixels = np.unique(view.instance_ids, return_counts=True)
    legend = [
        {
            "index": int(i),
            "id": geometry.instance(int(i)).id,
            "category": geometry.instance(int(i)).category,
            "pixels": int(n),
        }
        for i, n in zip(visible, pixels, strict=True)
        if i != 0
    ]
    frame = {
        "note": SIM_NOTE,
        "world": world.name,
        "pose": {"x": pose.x, "y": pose.y, "yaw_rad": pose.yaw, "yaw_deg": math.degrees(pose.yaw)},
        "location": location.label,
        "intrinsics": {
            k: getattr(intrinsics, k) for k in ("width", "height", "fx", "fy", "cx", "cy")
        },
        "mount": {"height": mount.height, "pitch_deg": mount.pitch_deg, "x": mount.x, "y": mount.y},
        "base_from_camera": mount.base_from_camera().round(6).tolist(),
        "world_from_camera": world_from_camera.round(6).tolist(),
        "depth": {
            "units": "m",
            "kind": "planar z",
            "invalid": "NaN in depth.npy, black in depth.png",
            "valid_fraction": float(np.isfinite(depth).mean()),
        },
        "instances": legend,
        "files": ["rgb.png", "depth.png", "instances.png", "depth.npy", "instances.npy"],
    }
    (out / "frame.json").write_text(json.dumps(frame, indent=2))
    print(f"{SIM_NOTE}")
    print(
        f"rendered {world.name} at ({pose.x:g}, {pose.y:g}, {math.degrees(pose.yaw):g} deg) in {location.label}:"
        f" {len(legend)} instances visible -> {out}/"
    )
    return 0


def map_command(args: argparse.Namespace) -> int:
    from nava3_bt.sim_stubs.world_map import MapSettings, build_map

    if args.resolution <= 0 or args.image_resolution <= 0 or args.robot_height <= 0.05:
        raise UserError("--resolution and --image-resolution must be > 0 and --robot-height > 0.05")
    world = _load(args.world)
    settings = MapSettings(
        resolution=args.resolution,
        image_resolution=args.image_resolution,
        band=(0.05, args.robot_height),
    )
    bundle = build_map(world, settings)
    files = write_map_directory(args.out, bundle)
    counts = bundle.grid.counts()
    frame = bundle.grid.frame
    print(
        f"map of {world.name}: {frame.width}x{frame.height} cells at {frame.resolution} m,"
        f" origin ({frame.origin_x:.2f}, {frame.origin_y:.2f}); free {counts['free']}, occupied {counts['occupied']},"
        f" unknown {counts['unknown']}; {len(bundle.regions)} labelled regions"
    )
    for path in files:
        print(f"  {path}")
    return 0


def worlds_command(args: argparse.Namespace) -> int:
    from nava3_bt.sim_stubs.ithor import ithor_scene_names
    from nava3_bt.sim_stubs.world_file import builtin_world_names

    print("built-in worlds:")
    for name in builtin_world_names():
        print(f"  {name}")
    names = ithor_scene_names()
    print(
        f"AI2-THOR rooms from the procthor wheel ({len(names)}): ithor:{names[0]} .. ithor:{names[-1]}"
    )
    print(
        "  kitchens ithor:FloorPlan1-30, living rooms 201-230, bedrooms 301-330, bathrooms 401-430"
    )
    print("or a path to your own world .yaml (format: docs/world-format.md)")
    return 0


def _make_dir(path: Path) -> None:
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserError(f"cannot create output directory {path}: {exc.strerror or exc}") from None
