"""`nava3 point`: ask a Pointing-VLM about one image and draw its answer, to debug it by hand."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import cv2
import numpy as np

from nava3_bt.cli.arguments import add_models_argument
from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.errors import UserError
from nava3_bt.frames import CameraIntrinsics
from nava3_bt.models.point_parsing import PointParseError, parse_points
from nava3_bt.models.registry import POINTERS, build_pointer, load_models_file


def add_point_command(subparsers: argparse._SubParsersAction) -> None:
    point = subparsers.add_parser(
        "point",
        help="ask a Pointing-VLM where something is in an image, and draw the answer",
        description="Send one image and query to a pointing model (configured in --models), print the raw reply "
        "and the parsed points in image pixels, and write the image with the points drawn.",
    )
    point.add_argument("--image", required=True, type=Path, help="an RGB image (png, jpg)")
    point.add_argument(
        "--query",
        required=True,
        metavar="TEXT",
        help="what to point at, e.g. 'the cup by the window'",
    )
    point.add_argument(
        "--pointer",
        choices=[p for p in POINTERS if p != "sim"],
        default=None,
        help="backend (default: the models file's)",
    )
    add_models_argument(point, help="models file (docs/models.md)")
    point.add_argument(
        "--out",
        type=Path,
        default=None,
        metavar="FILE",
        help="where to write the drawn image (default: IMAGE with .points.png)",
    )
    point.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    point.set_defaults(handler=point_command)


def _no_sim_pointer():
    raise UserError(
        "the sim pointer reads a simulator's instance masks, not an image: use --pointer openai or "
        "transformers with --models FILE"
    )


def point_command(args: argparse.Namespace) -> int:
    bgr = cv2.imread(str(args.image), cv2.IMREAD_COLOR)
    if bgr is None:
        raise UserError(f"{args.image}: not an image OpenCV can read")
    if not args.query.strip():
        raise UserError("the query is empty")
    rgb = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    height, width = rgb.shape[:2]
    pointer = build_pointer(args.pointer, load_models_file(args.models), _no_sim_pointer)
    frame = RGBDFrame(
        rgb=rgb,
        depth=np.full((height, width), np.nan, np.float32),
        intrinsics=CameraIntrinsics(
            width=width, height=height, fx=1.0, fy=1.0, cx=width / 2, cy=height / 2
        ),
        base_from_camera=np.eye(4),
        timestamp=0.0,
    )
    reply = pointer.point(frame, args.query)
    preset = getattr(pointer, "preset", None)  # the backend's point convention
    convention = f"{preset.name} ({preset.family})" if preset else pointer.convention
    try:
        parsed = parse_points(reply, width, height, pointer.convention)
        points, error = list(parsed.points), ""
    except PointParseError as exc:
        points, error = [], str(exc)
    drawn = bgr.copy()
    radius = max(3, round(min(width, height) / 80))
    for x, y in points:
        cv2.circle(drawn, (round(x), round(y)), radius, (0, 0, 255), -1, cv2.LINE_AA)
        cv2.circle(drawn, (round(x), round(y)), radius + 2, (255, 255, 255), 1, cv2.LINE_AA)
    out = args.out or args.image.with_suffix(".points.png")
    if not cv2.imwrite(str(out), drawn):
        raise UserError(f"cannot write {out}")
    if args.json:
        print(
            json.dumps(
                {
                    "pointer": pointer.name,
                    "convention": preset.name if preset else pointer.convention,
                    "query": args.query,
                    "reply": reply,
                    "points": points,
                    "error": error,
                    "image": str(out),
                }
            )
        )
    else:
        print(f"{pointer.name} replied: {reply}")
        print(f"point convention: {convention}")
        print(
            f"points (pixels of the {width}x{height} image): {points or 'none'}"
            + (f" ({error})" if error else "")
        )
        print(f"drawn on {out}")
    return 0 if points else 1
