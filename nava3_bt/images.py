"""Turning sensor arrays into images people can look at."""

from __future__ import annotations

import zlib
from pathlib import Path

import cv2
import numpy as np

from nava3_bt.errors import UserError


def colorize_depth(depth: np.ndarray) -> np.ndarray:
    """Turbo-coloured depth, nearest (1st percentile) blue to farthest (99th) red; invalid
    pixels black. RGB uint8."""
    valid = np.isfinite(depth) & (depth > 0)
    near, far = np.percentile(depth[valid], (1, 99)) if valid.any() else (0.0, 1.0)
    scaled = np.clip((np.where(valid, depth, near) - near) / max(far - near, 1e-6), 0.0, 1.0)
    bgr = cv2.applyColorMap((scaled * 255).astype(np.uint8), cv2.COLORMAP_TURBO)
    bgr[~valid] = 0
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def instance_color(index: int) -> tuple[int, int, int]:
    """A stable, well-spread colour per instance index (0 = black)."""
    if index == 0:
        return (0, 0, 0)
    code = zlib.crc32(index.to_bytes(4, "little"))
    return (64 + code % 192, 64 + (code >> 8) % 192, 64 + (code >> 16) % 192)


def colorize_instances(instance_ids: np.ndarray) -> np.ndarray:
    indices = np.unique(instance_ids)
    lut = np.zeros((int(indices.max()) + 1, 3), dtype=np.uint8)
    for index in indices:
        lut[index] = instance_color(int(index))
    return lut[instance_ids]


def write_rgb(path: Path, rgb: np.ndarray) -> None:
    if not cv2.imwrite(str(path), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR)):
        raise UserError(f"cannot write image {path}")
