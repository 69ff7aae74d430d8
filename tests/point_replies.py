"""Replies as each point-convention preset's prompt asks for them (for scripted test models)."""

from __future__ import annotations

import json

from nava3_bt.models.point_parsing import smart_resize


def reply_in(convention: str, points: list[tuple[float, float]], width: int, height: int) -> str:
    """`points` (original-image pixels) written as a model obeying the preset writes them;
    "not visible" as the preset's prompt says to answer it when there are none."""
    if not points:
        return "none" if convention == "percent" else "[]"
    if convention == "normalized":
        return "[" + ", ".join(f"({x / width:.4f}, {y / height:.4f})" for x, y in points) + "]"
    if convention == "resized":
        rh, rw = smart_resize(height, width)
        items = [
            {"point_2d": [round(x * rw / width), round(y * rh / height)], "label": "object"}
            for x, y in points
        ]
        return "```json\n" + json.dumps(items) + "\n```"
    if convention == "percent":
        return " ".join(
            f'<point x="{100 * x / width:.1f}" y="{100 * y / height:.1f}" alt="o">o</point>'
            for x, y in points
        )
    if convention == "yx-1000":
        items = [
            {"point": [round(1000 * y / height), round(1000 * x / width)], "label": "object"}
            for x, y in points
        ]
        return json.dumps(items)
    if convention == "absolute":
        return "[" + ", ".join(f"({round(x)}, {round(y)})" for x, y in points) + "]"
    if convention == "0-1000":
        return (
            "["
            + ", ".join(
                f"({round(1000 * x / width)}, {round(1000 * y / height)})" for x, y in points
            )
            + "]"
        )
    raise ValueError(f"no writer for the convention {convention!r}")
