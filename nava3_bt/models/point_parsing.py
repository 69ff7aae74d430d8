"""Reading points out of Pointing-VLM replies: one module for every format models answer in.

Formats (see ../shared/reference/vlm-formats.md):
- tuple lists, RoboPoint / NavA3 / RoboBrain: ``[(0.46, 0.52), (0.49, 0.52)]``; a 4-tuple is a box;
- Qwen2.5-VL JSON, in or out of a code fence: ``[{"point_2d": [x, y], "label": "cup"}]`` or
  ``[{"bbox_2d": [x1, y1, x2, y2]}]``;
- Gemini JSON: ``[{"point": [y, x], "label": "cup"}]`` (read with Convention.YX_THOUSANDTHS);
- Qwen XML: ``<points x1="..." y1="..." x2="..." y2="..." alt="...">phrase</points>``, ``<point x=".." y="..">``;
- an explicit "nothing here": ``[]``, "none", "no".

Each backend declares how its coordinates are to be read (`Convention`): normalised 0-1,
pixels of the original image, pixels of the resized model input (Qwen's smart_resize), or
0-1000 (Qwen2-VL). Everything comes out in original-image pixels.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from enum import Enum


class PointParseError(ValueError):
    """The reply holds no points we can read (the leaf retries, then tries the next view)."""


class Convention(str, Enum):
    NORMALIZED = "normalized"  # 0-1 of the image
    ABSOLUTE = "absolute"  # pixels of the original image
    RESIZED = "resized"  # pixels of the image after Qwen's smart_resize
    THOUSANDTHS = "0-1000"  # Qwen2-VL's 0-1000 grid
    PERCENT = "percent"  # Molmo: 0-100 of the image
    YX_THOUSANDTHS = "yx-1000"  # Gemini: [y, x] on a 0-1000 grid, y first


@dataclass(frozen=True)
class ParsedPoints:
    points: tuple[tuple[float, float], ...]  # original-image pixels; box centres included
    boxes: tuple[tuple[float, float, float, float], ...]
    raw: str
    dropped: int = 0  # points outside the image that were rejected


NUMBER = r"-?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?"
TUPLE = re.compile(rf"\(\s*({NUMBER})\s*,\s*({NUMBER})(?:\s*,\s*({NUMBER})\s*,\s*({NUMBER}))?\s*\)")
TUPLE_LIST = re.compile(r"\[\s*\(.*?\)\s*\]", re.DOTALL)
FENCE = re.compile(r"```(?:json)?\s*(.*?)```", re.DOTALL)
XML_POINTS = re.compile(r"<points?\b([^>]*)>", re.IGNORECASE)
XML_ATTR = re.compile(r'\b([xy])(\d*)\s*=\s*"(' + NUMBER + r')"')
NOTHING = re.compile(r"^\W*(?:\[\s*\]|none|no|not found|nothing|not visible)\W*$", re.IGNORECASE)


def smart_resize(
    height: int,
    width: int,
    factor: int = 28,
    min_pixels: int = 4 * 28 * 28,
    max_pixels: int = 16384 * 28 * 28,
) -> tuple[int, int]:
    """Qwen2.5-VL's input size for an image (qwen-vl-utils): sides rounded to multiples of 28,
    scaled to fit [min_pixels, max_pixels]. 640x480 -> 644x476 (width x height)."""
    h = max(factor, round(height / factor) * factor)
    w = max(factor, round(width / factor) * factor)
    if h * w > max_pixels:
        beta = math.sqrt(height * width / max_pixels)
        h = max(factor, math.floor(height / beta / factor) * factor)
        w = max(factor, math.floor(width / beta / factor) * factor)
    elif h * w < min_pixels:
        beta = math.sqrt(min_pixels / (height * width))
        h = math.ceil(height * beta / factor) * factor
        w = math.ceil(width * beta / factor) * factor
    return h, w


def parse_points(
    text: str | None,
    width: int,
    height: int,
    convention: Convention | str = Convention.ABSOLUTE,
    out_of_image: str = "reject",
    input_size: tuple[int, int] | None = None,
) -> ParsedPoints:
    """Points and boxes in original-image pixels.

    `out_of_image`: "reject" drops points outside the image, "clip" moves them onto its edge.
    `input_size`: (height, width) the model saw, for Convention.RESIZED (default smart_resize).
    Raises PointParseError when the reply has no readable points and does not say "none".
    """
    text = text or ""
    convention = Convention(convention)
    if NOTHING.match(text):
        return ParsedPoints(points=(), boxes=(), raw=text)
    raw_points, raw_boxes = _read(text)
    if not raw_points and not raw_boxes:
        raise PointParseError(f"no points in the reply {_clip(text)!r}")
    if convention is Convention.YX_THOUSANDTHS:  # y first: swap into (x, y)
        raw_points = [(b, a) for a, b in raw_points]
        raw_boxes = [(b, a, d, c) for a, b, c, d in raw_boxes]
    scale_x, scale_y = _scale(convention, width, height, input_size)
    points: list[tuple[float, float]] = []
    boxes: list[tuple[float, float, float, float]] = []
    dropped = 0
    for x1, y1, x2, y2 in raw_boxes:
        box = (x1 * scale_x, y1 * scale_y, x2 * scale_x, y2 * scale_y)
        box = (min(box[0], box[2]), min(box[1], box[3]), max(box[0], box[2]), max(box[1], box[3]))
        boxes.append(box)
        raw_points.append(((x1 + x2) / 2.0, (y1 + y2) / 2.0))
    for x, y in raw_points:
        px, py = x * scale_x, y * scale_y
        inside = 0.0 <= px <= width - 1 and 0.0 <= py <= height - 1
        if not inside:
            if out_of_image != "clip":
                dropped += 1
                continue
            px, py = min(max(px, 0.0), width - 1.0), min(max(py, 0.0), height - 1.0)
        points.append((px, py))
    if not points:
        raise PointParseError(f"all {dropped} points lie outside the {width}x{height} image")
    return ParsedPoints(points=tuple(points), boxes=tuple(boxes), raw=text, dropped=dropped)


def _read(text: str) -> tuple[list[tuple[float, float]], list[tuple[float, float, float, float]]]:
    """Raw coordinates in the model's own convention, from whichever format the reply uses."""
    points: list[tuple[float, float]] = []
    boxes: list[tuple[float, float, float, float]] = []
    if "point_2d" in text or "bbox_2d" in text or '"point"' in text:
        _read_json(text, points, boxes)
        if points or boxes:
            return points, boxes
    if "<point" in text.lower():
        for match in XML_POINTS.finditer(text):
            coords: dict[str, dict[str, float]] = {}
            for axis, index, value in XML_ATTR.findall(match.group(1)):
                coords.setdefault(index, {})[axis] = float(value)
            points.extend(
                (c["x"], c["y"]) for _, c in sorted(coords.items()) if "x" in c and "y" in c
            )
        if points:
            return points, boxes
    listing = TUPLE_LIST.search(text)
    if listing is not None:
        for match in TUPLE.finditer(listing.group(0)):
            values = [float(v) for v in match.groups() if v is not None]
            if len(values) == 2:
                points.append((values[0], values[1]))
            else:
                boxes.append((values[0], values[1], values[2], values[3]))
    finite = [p for p in points if all(math.isfinite(v) for v in p)]
    finite_boxes = [b for b in boxes if all(math.isfinite(v) for v in b)]
    return finite, finite_boxes


def _read_json(text: str, points: list, boxes: list) -> None:
    candidates = [m.group(1) for m in FENCE.finditer(text)] or [text]
    for candidate in candidates:
        start = min((i for i in (candidate.find("["), candidate.find("{")) if i >= 0), default=-1)
        if start < 0:
            continue
        try:
            data = json.loads(candidate[start:].strip())
        except json.JSONDecodeError:
            continue
        for item in data if isinstance(data, list) else [data]:
            if not isinstance(item, dict):
                continue
            value = item.get("point_2d", item.get("point"))
            if _numbers(value, 2):
                points.append((float(value[0]), float(value[1])))
            value = item.get("bbox_2d")
            if _numbers(value, 4):
                boxes.append(tuple(float(v) for v in value))


def _numbers(value: object, count: int) -> bool:
    return (
        isinstance(value, list)
        and len(value) == count
        and all(
            isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
            for v in value
        )
    )


def _scale(
    convention: Convention, width: int, height: int, input_size: tuple[int, int] | None
) -> tuple[float, float]:
    if convention is Convention.ABSOLUTE:
        return 1.0, 1.0
    if convention is Convention.NORMALIZED:
        return float(width), float(height)
    if convention in (Convention.THOUSANDTHS, Convention.YX_THOUSANDTHS):
        return width / 1000.0, height / 1000.0
    if convention is Convention.PERCENT:
        return width / 100.0, height / 100.0
    input_h, input_w = input_size or smart_resize(height, width)
    return width / input_w, height / input_h


def format_points(points: list[tuple[float, float]]) -> str:
    """Points as the NavA3 demo's answer format: absolute pixels, two decimals."""
    return "[" + ", ".join(f"({x:.2f}, {y:.2f})" for x, y in points) + "]"


def _clip(text: str, limit: int = 80) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


PRESENCE = re.compile(r"^\W*(yes|no)\b", re.IGNORECASE)


def parse_presence(text: str | None) -> bool | None:
    """A yes/no presence answer: True, False, or None when the reply says neither first
    (the caller counts that as unconfirmed: a detection needs a yes)."""
    match = PRESENCE.match(text or "")
    return None if match is None else match.group(1).lower() == "yes"
