"""The annotated global view the Reasoning-VLM reads (MapNav's style).

Region outlines over the top-down image, a label on a coloured rounded box at each
region's centroid, and a metric scale bar. Room-level outlines are drawn bold, finer
regions thin and dashed, so the model can tell the two levels apart.
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from shapely.geometry import Polygon

from nava3_bt.mapping.grid import GridFrame

# Colour-blind-safe palette (Okabe-Ito), RGB.
PALETTE: tuple[tuple[int, int, int], ...] = (
    (230, 159, 0),
    (86, 180, 233),
    (0, 158, 115),
    (240, 228, 66),
    (0, 114, 178),
    (213, 94, 0),
    (204, 121, 167),
    (120, 120, 120),
)
FONT = cv2.FONT_HERSHEY_SIMPLEX


@dataclass(frozen=True)
class LabelledRegion:
    """A polygon in the map frame with a label; `level` is "room" or "region"."""

    label: str
    polygon: tuple[tuple[float, float], ...]
    level: str = "room"
    room: str = ""  # for regions: the room label they belong to (shares its colour)


def annotate_global_view(
    topdown: np.ndarray,
    frame: GridFrame,
    regions: Sequence[LabelledRegion],
    room_labels: bool = True,
    region_labels: bool = True,
) -> np.ndarray:
    """Draw outlines, labels and a scale bar on a copy of a north-up top-down image."""
    image = topdown.copy()
    scale = max(0.35, min(image.shape[:2]) / 900.0)
    rooms = [r for r in regions if r.level == "room"]
    colors = {room.label: PALETTE[i % len(PALETTE)] for i, room in enumerate(rooms)}
    for region in regions:
        color = colors.get(region.label if region.level == "room" else region.room, PALETTE[-1])
        pixels = _to_pixels(frame, region.polygon)
        if region.level == "room":
            cv2.polylines(image, [pixels], True, color, max(2, round(3 * scale)), cv2.LINE_AA)
        elif region_labels:
            _dashed_polygon(image, pixels, color, max(1, round(2 * scale)))
    for region in regions:
        wanted = room_labels if region.level == "room" else region_labels
        if not wanted:
            continue
        color = colors.get(region.label if region.level == "room" else region.room, PALETTE[-1])
        has_subregions = (
            region.level == "room"
            and region_labels
            and any(r.room == region.label for r in regions)
        )
        anchor = _label_anchor(frame, region.polygon, near_top=has_subregions)
        width_px = (
            Polygon(region.polygon).bounds[2] - Polygon(region.polygon).bounds[0]
        ) / frame.resolution
        font_scale = 0.55 * scale if region.level == "room" else 0.45 * scale
        _label(
            image, region.label, anchor, color, font_scale, width_px, bold=region.level == "room"
        )
    _scale_bar(image, frame, scale)
    return image


def _to_pixels(frame: GridFrame, polygon: Sequence[tuple[float, float]]) -> np.ndarray:
    cells = frame.to_cells(np.asarray(polygon))
    # North-up image: x -> column, y -> row counted from the top.
    pixels = np.stack([cells[:, 0], frame.height - cells[:, 1]], axis=1)
    return np.round(pixels).astype(np.int32)


def _dashed_polygon(
    image: np.ndarray, pixels: np.ndarray, color: tuple[int, int, int], thickness: int
) -> None:
    dash = 10 * thickness
    for a, b in zip(pixels, np.roll(pixels, -1, axis=0), strict=True):
        length = float(np.hypot(*(b - a)))
        steps = max(1, int(length // dash))
        for k in range(0, steps, 2):
            p = a + (b - a) * (k / steps)
            q = a + (b - a) * (min(k + 1, steps) / steps)
            cv2.line(
                image,
                tuple(int(v) for v in p),
                tuple(int(v) for v in q),
                color,
                thickness,
                cv2.LINE_AA,
            )


def _label_anchor(
    frame: GridFrame, polygon: Sequence[tuple[float, float]], near_top: bool
) -> tuple[int, int]:
    shape = Polygon(polygon)
    point = shape.centroid if shape.contains(shape.centroid) else shape.representative_point()
    x, y = point.x, point.y
    if near_top:
        # Rooms split into regions carry their label near the top edge, clear of the
        # region labels at the region centroids.
        y = shape.bounds[3] - 0.12 * (shape.bounds[3] - shape.bounds[1])
    col, row = frame.to_cells(np.array([[x, y]]))[0]
    return round(col), round(frame.height - row)


def _label(
    image: np.ndarray,
    text: str,
    anchor: tuple[int, int],
    color: tuple[int, int, int],
    font_scale: float,
    max_width_px: float,
    bold: bool,
) -> None:
    thickness = 2 if bold else 1
    char_w = cv2.getTextSize("n", FONT, font_scale, thickness)[0][0]
    wrap = max(8, int(0.9 * max_width_px / max(char_w, 1)))
    lines = textwrap.wrap(text, wrap) or [text]
    sizes = [cv2.getTextSize(line, FONT, font_scale, thickness)[0] for line in lines]
    line_h = max(h for _, h in sizes) + int(8 * font_scale)
    box_w = max(w for w, _ in sizes) + int(16 * font_scale)
    box_h = line_h * len(lines) + int(8 * font_scale)
    x0, y0 = anchor[0] - box_w // 2, anchor[1] - box_h // 2
    x0 = int(np.clip(x0, 0, image.shape[1] - box_w))
    y0 = int(np.clip(y0, 0, image.shape[0] - box_h))
    _rounded_box(image, (x0, y0, x0 + box_w, y0 + box_h), color, radius=int(8 * font_scale) + 2)
    luminance = 0.299 * color[0] + 0.587 * color[1] + 0.114 * color[2]
    ink = (0, 0, 0) if luminance > 140 else (255, 255, 255)
    for i, (line, (w, _)) in enumerate(zip(lines, sizes, strict=True)):
        baseline = y0 + int(4 * font_scale) + line_h * (i + 1) - int(6 * font_scale)
        cv2.putText(
            image,
            line,
            (x0 + (box_w - w) // 2, baseline),
            FONT,
            font_scale,
            ink,
            thickness,
            cv2.LINE_AA,
        )


def _rounded_box(
    image: np.ndarray, rect: tuple[int, int, int, int], color: tuple[int, int, int], radius: int
) -> None:
    x0, y0, x1, y1 = rect
    radius = max(1, min(radius, (x1 - x0) // 2, (y1 - y0) // 2))
    cv2.rectangle(image, (x0 + radius, y0), (x1 - radius, y1), color, -1)
    cv2.rectangle(image, (x0, y0 + radius), (x1, y1 - radius), color, -1)
    for cx, cy in (
        (x0 + radius, y0 + radius),
        (x1 - radius, y0 + radius),
        (x0 + radius, y1 - radius),
        (x1 - radius, y1 - radius),
    ):
        cv2.circle(image, (cx, cy), radius, color, -1, cv2.LINE_AA)
    # A thin dark rim keeps light boxes readable on light floors.
    cv2.rectangle(image, (x0 + radius, y0), (x1 - radius, y0), (40, 40, 40), 1)
    cv2.rectangle(image, (x0 + radius, y1), (x1 - radius, y1), (40, 40, 40), 1)


def _scale_bar(image: np.ndarray, frame: GridFrame, scale: float) -> None:
    """A bar of a round length (1, 2, 5, 10, ... m) about a fifth of the image wide."""
    width_m = frame.width * frame.resolution
    target = width_m / 5.0
    length = max(v for v in (0.5, 1, 2, 5, 10, 20, 50, 100) if v <= max(target, 0.5))
    length_px = round(length / frame.resolution)
    margin = int(12 * scale) + 6
    thickness = max(3, int(6 * scale))
    label = f"{length:g} m"
    font_scale = 0.5 * scale
    text_w, text_h = cv2.getTextSize(label, FONT, font_scale, 1)[0]
    x0, y1 = margin, image.shape[0] - margin
    x1 = x0 + length_px
    y0 = y1 - thickness
    cv2.rectangle(
        image, (x0 - 6, y0 - text_h - 14), (max(x1, x0 + text_w) + 6, y1 + 6), (255, 255, 255), -1
    )
    cv2.rectangle(image, (x0, y0), (x1, y1), (0, 0, 0), -1)
    for tick in (x0, (x0 + x1) // 2, x1):
        cv2.line(image, (tick, y0 - 4), (tick, y1), (0, 0, 0), 1)
    cv2.putText(image, label, (x0, y0 - 8), FONT, font_scale, (0, 0, 0), 1, cv2.LINE_AA)
