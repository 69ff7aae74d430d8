"""Arguments that several `nava3` commands share: worlds, models files, seeds, poses."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from nava3_bt.frames import Pose2D

WORLD_HELP = "built-in world name (default office), ithor:FloorPlanN, or a world .yaml file"


def add_world_argument(
    parser: argparse.ArgumentParser, *, default: str | None = "office", help: str = WORLD_HELP
) -> None:
    parser.add_argument("--world", default=default, metavar="WORLD", help=help)


def add_models_argument(
    parser: argparse.ArgumentParser,
    *,
    help: str = "YAML with reasoner/pointer endpoints and prompt overrides (docs/models.md)",
) -> None:
    parser.add_argument("--models", type=Path, default=None, metavar="FILE", help=help)


def add_seed_argument(parser: argparse.ArgumentParser, *, help: str) -> None:
    parser.add_argument("--seed", type=seed, default=0, help=help)


def seed(text: str) -> int:
    """argparse type for a seed: a whole number from 0 (numpy refuses negative seeds)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"a seed is 0 or more, got {value}")
    return value


def parse_pose(text: str) -> Pose2D:
    """argparse type for X,Y,YAW with yaw in degrees."""
    parts = text.split(",")
    try:
        x, y, yaw = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected X,Y,YAW (three numbers), got {text!r}"
        ) from None
    if not all(math.isfinite(v) for v in (x, y, yaw)):
        raise argparse.ArgumentTypeError(f"pose values must be finite, got {text!r}")
    return Pose2D(x, y, math.radians(yaw))
