"""Reading points out of model text (RoboPoint / NavA3 tuple lists).

The full set of formats (Qwen JSON, XML, boxes, smart_resize) arrives with the real model
backends; this module is the one place they will all live.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass

TUPLE_LIST = re.compile(r"\[\s*\(.*?\)\s*(?:,\s*\(.*?\)\s*)*\]", re.DOTALL)
# "[]" or a bare "none"/"no": a readable answer that the target is not in the image.
NOTHING = re.compile(r"^\W*(?:\[\s*\]|none|no|not found|nothing)\W*$", re.IGNORECASE)


class PointParseError(ValueError):
    """The model's reply holds no points we can read."""


@dataclass(frozen=True)
class ParsedPoints:
    points: tuple[tuple[float, float], ...]  # pixels of the original image
    raw: str


def parse_points(text: str, width: int, height: int, convention: str = "absolute") -> ParsedPoints:
    """Points in original-image pixels; points outside the image are dropped.

    An explicit "nothing here" answer gives no points; text with no points in it raises.

    `convention`: "absolute" (pixels of the original image) or "normalized" (0-1).
    A 4-tuple is a box and contributes its centre.
    """
    if NOTHING.match(text or ""):
        return ParsedPoints(points=(), raw=text)
    match = TUPLE_LIST.search(text or "")
    if match is None:
        raise PointParseError(f"no list of (x, y) tuples in the reply {_clip(text)!r}")
    try:
        values = ast.literal_eval(match.group(0))
    except (ValueError, SyntaxError):
        raise PointParseError(f"malformed tuple list {_clip(match.group(0))!r}") from None
    points: list[tuple[float, float]] = []
    for item in values:
        if (
            not isinstance(item, tuple)
            or len(item) not in (2, 4)
            or not all(isinstance(v, int | float) for v in item)
        ):
            raise PointParseError(f"expected (x, y) or (x1, y1, x2, y2) tuples, got {item!r}")
        x, y = (
            (item[0], item[1])
            if len(item) == 2
            else ((item[0] + item[2]) / 2, (item[1] + item[3]) / 2)
        )
        if convention == "normalized":
            x, y = x * width, y * height
        if 0 <= x < width and 0 <= y < height:
            points.append((float(x), float(y)))
    if not points:
        raise PointParseError(f"every point lies outside the {width}x{height} image")
    return ParsedPoints(points=tuple(points), raw=text)


def format_points(points: list[tuple[float, float]]) -> str:
    """Points as the NavA3 demo's answer format: absolute pixels, two decimals."""
    return "[" + ", ".join(f"({x:.2f}, {y:.2f})" for x, y in points) + "]"


def _clip(text: str | None, limit: int = 80) -> str:
    text = text or ""
    return text if len(text) <= limit else text[: limit - 3] + "..."
