"""The HTML run report (`nava3 run --report DIR`): one self-contained page (images inlined)
with the mission summary, the global view with the trajectory, every panoramic view with
the pointed pixels, every model prompt and reply (secrets redacted) and a leaf timeline."""

from __future__ import annotations

import base64
import html
import json
import math
import re
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from nava3_bt.mapping.grid import GridFrame
from nava3_bt.redaction import redact as redact_registered
from nava3_bt.visualisation.run_recording import Recording

SECRET_PATTERNS = (
    re.compile(r"sk-[A-Za-z0-9_\-]{8,}"),
    re.compile(r"(?i)(bearer\s+)[A-Za-z0-9_\-\.=]{8,}"),
    re.compile(r"(?i)(api[_-]?key\"?\s*[:=]\s*\"?)[^\s\",}]+"),
)


def redact(text: str, secrets: tuple[str, ...] = ()) -> str:
    """`text` without the given secrets, every key a backend registered, and key-like tokens."""
    text = redact_registered(text, secrets)
    for pattern in SECRET_PATTERNS:
        text = pattern.sub(lambda m: (m.group(1) if m.groups() else "") + "[REDACTED]", text)
    return text


def _png_data_uri(image_rgb: np.ndarray) -> str:
    ok, data = cv2.imencode(".png", cv2.cvtColor(image_rgb, cv2.COLOR_RGB2BGR))
    assert ok
    return "data:image/png;base64," + base64.b64encode(data.tobytes()).decode()


def _pixel(frame: GridFrame, height: int, x: float, y: float) -> tuple[int, int]:
    col = (x - frame.origin_x) / frame.resolution
    row = height - 1 - (y - frame.origin_y) / frame.resolution
    return round(col), round(row)


def _draw_truth(image: np.ndarray, frame: GridFrame, recording: Recording) -> None:
    """Simulation only: what the map lacks (unmapped obstacles filled orange, moved furniture
    outlined), the true trajectory (green, beside the estimate in red), the people's last
    places (blue) and each contact (black cross)."""
    height = image.shape[0]
    changes = recording.header.get("scene_changes") or {}

    def polygon(points) -> np.ndarray:
        return np.array([_pixel(frame, height, x, y) for x, y in points], dtype=np.int32)

    for outline in changes.get("unmapped", []):
        cv2.fillPoly(image, [polygon(outline).reshape(-1, 1, 2)], (240, 140, 0))
    for outline in changes.get("moved", []):
        cv2.polylines(image, [polygon(outline).reshape(-1, 1, 2)], True, (240, 140, 0), 1)
    truths = [t["truth"] for t in recording.ticks if t.get("truth")]
    if not truths:
        return
    path = polygon([t["pose"][:2] for t in truths])
    if len(path) > 1:
        cv2.polylines(image, [path.reshape(-1, 1, 2)], False, (0, 170, 60), 2, cv2.LINE_AA)
    for x, y in truths[-1]["people"]:
        cv2.circle(image, _pixel(frame, height, x, y), 9, (40, 90, 220), -1)
    contacts = 0
    for truth in truths:
        if truth["contacts"] > contacts:
            contacts = truth["contacts"]
            x, y = truth["pose"][:2]
            cv2.drawMarker(image, _pixel(frame, height, x, y), (0, 0, 0), cv2.MARKER_CROSS, 16, 3)


LAYER_COLOUR = (150, 40, 170)  # the live layer's unmapped cells, purple


def scan_colour(match: dict[str, Any] | None) -> tuple[int, int, int]:
    """A recorded virtual scan's colour (RGB): teal where its match was accepted, grey
    where rejected, light blue where it was not matched (the `odometry` localiser)."""
    if match is None:
        return (170, 200, 240)
    return (0, 150, 150) if match["accepted"] else (150, 150, 150)


def _draw_sensing(image: np.ndarray, frame: GridFrame, recording: Recording) -> None:
    """What live sensing saw: the virtual scan of every decimated frame where it was placed
    (teal where its match was accepted, grey where rejected, light blue with no matching),
    and the live layer's unmapped cells as last recorded (filled purple)."""
    height = image.shape[0]
    layer = None
    for tick in recording.ticks:
        sensing = tick.get("sensing") or {}
        if "layer" in sensing:
            layer = sensing["layer"]
        colour = scan_colour(sensing.get("match"))
        for x, y in sensing.get("scan", []):
            cv2.circle(image, _pixel(frame, height, x, y), 1, colour, -1)
    for x, y in layer or []:
        cv2.circle(image, _pixel(frame, height, x, y), 2, LAYER_COLOUR, -1)


def global_view_with_trajectory(
    annotated: np.ndarray, frame: GridFrame, recording: Recording, goal_polygon: list | None
) -> np.ndarray:
    image = np.ascontiguousarray(annotated.copy())
    height = image.shape[0]
    _draw_truth(image, frame, recording)
    _draw_sensing(image, frame, recording)
    poses = [t["pose"] for t in recording.ticks if t.get("pose")]
    points = np.array([_pixel(frame, height, x, y) for x, y, _ in poses], dtype=np.int32)
    if len(points) > 1:
        cv2.polylines(image, [points.reshape(-1, 1, 2)], False, (220, 40, 40), 2, cv2.LINE_AA)
    if goal_polygon:
        polygon = np.array([_pixel(frame, height, x, y) for x, y in goal_polygon], dtype=np.int32)
        cv2.polylines(image, [polygon.reshape(-1, 1, 2)], True, (0, 160, 0), 2, cv2.LINE_AA)
    for tick in recording.ticks:
        waypoint = tick.get("blackboard", {}).get("waypoint")
        if waypoint:
            cv2.drawMarker(
                image,
                _pixel(frame, height, *waypoint),
                (40, 40, 220),
                cv2.MARKER_TILTED_CROSS,
                14,
                2,
            )
        target = tick.get("blackboard", {}).get("target_position")
        if target:
            cv2.drawMarker(
                image, _pixel(frame, height, *target), (0, 150, 0), cv2.MARKER_STAR, 18, 2
            )
    if poses:
        x, y, _ = poses[0]
        cv2.circle(image, _pixel(frame, height, x, y), 7, (240, 160, 0), -1)
        x, y, yaw = poses[-1]
        tip = (x + 0.6 * math.cos(yaw), y + 0.6 * math.sin(yaw))
        cv2.arrowedLine(
            image,
            _pixel(frame, height, x, y),
            _pixel(frame, height, *tip),
            (200, 0, 200),
            3,
            cv2.LINE_AA,
            tipLength=0.4,
        )
    return image


def _scan_views(recording: Recording, base: Path) -> list[dict[str, Any]]:
    """Each panoramic scan: its views (image paths) and, if any, the detection drawn on one."""
    scans: list[dict[str, Any]] = []
    for index, tick in enumerate(recording.ticks):
        board = tick.get("blackboard", {})
        scan = board.get("scan")
        if scan:
            scans.append(
                {
                    "time": tick["time"],
                    "views": [v["frame"]["rgb"]["image"] for v in scan],
                    "detection": None,
                }
            )
        detection = board.get("detection")
        if detection and scans:
            target = recording.state_at(index)["blackboard"].get("target_position")
            scans[-1]["detection"] = {**detection, "target": target}
    for scan in scans:
        scan["images"] = []
        for view_index, path in enumerate(scan["views"]):
            image = cv2.cvtColor(cv2.imread(str(base / path)), cv2.COLOR_BGR2RGB)
            detection = scan["detection"]
            pointed = detection is not None and detection["view_index"] == view_index
            if pointed:
                for u, v in detection["points"]:
                    cv2.circle(image, (round(u), round(v)), 6, (255, 0, 255), 2, cv2.LINE_AA)
                u, v = np.mean(np.asarray(detection["points"]), axis=0)
                cv2.drawMarker(image, (round(u), round(v)), (0, 255, 0), cv2.MARKER_CROSS, 22, 2)
            scan["images"].append((_png_data_uri(image), pointed))
    return scans


def _timeline(recording: Recording) -> str:
    """An SVG: one row per leaf, a bar while it was RUNNING, a tick mark where it finished."""
    leaves = [n["name"] for n in recording.header["tree"] if n["kind"] == "leaf"]
    end = recording.ticks[-1]["time"] if recording.ticks else 1.0
    end = max(end, 1e-3)
    width, row, left = 900, 18, 170
    spans: dict[str, list[tuple[float, float]]] = {leaf: [] for leaf in leaves}
    finishes: dict[str, list[tuple[float, str]]] = {leaf: [] for leaf in leaves}
    started: dict[str, float] = {}
    for tick in recording.ticks:
        for name, status in tick.get("statuses", {}).items():
            if name not in spans:
                continue
            if status == "RUNNING" and name not in started:
                started[name] = tick["time"]
            elif status != "RUNNING":
                if name in started:
                    spans[name].append((started.pop(name), tick["time"]))
                if status in ("SUCCESS", "FAILURE"):
                    finishes[name].append((tick["time"], status))
    for name, begin in started.items():
        spans[name].append((begin, end))
    scale = (width - left - 10) / end
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{row * len(leaves) + 30}">'
    ]
    for i, leaf in enumerate(leaves):
        y = i * row + 4
        parts.append(f'<text x="4" y="{y + 12}" font-size="12">{html.escape(leaf)}</text>')
        for begin, stop in spans[leaf]:
            bar = max(1.5, (stop - begin) * scale)
            parts.append(
                f'<rect x="{left + begin * scale:.1f}" y="{y}" width="{bar:.1f}" height="{row - 6}" fill="#4f8fd6"/>'
            )
        for time, status in finishes[leaf]:
            colour = "#2a9d3a" if status == "SUCCESS" else "#d03030"
            parts.append(
                f'<rect x="{left + time * scale - 1:.1f}" y="{y}" width="2.5" height="{row - 6}" fill="{colour}"/>'
            )
    axis_y = row * len(leaves) + 20
    for k in range(6):
        t = end * k / 5
        parts.append(
            f'<text x="{left + t * scale:.0f}" y="{axis_y}" font-size="11">{t:.0f} s</text>'
        )
    parts.append("</svg>")
    return "".join(parts)


def write_report(
    out: Path,
    *,
    recording: Recording,
    report: dict[str, Any],
    annotated: np.ndarray | None,
    image_frame: GridFrame | None,
    goal_polygon: list | None = None,
    secrets: tuple[str, ...] = (),
) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    base = recording.path.parent
    sections = [f"<h1>NavA3 run: {html.escape(report.get('instruction', ''))}</h1>"]
    verdict = "SUCCESS" if report.get("success") else "FAILURE"
    sections.append(f'<p class="verdict {verdict.lower()}">{verdict}</p>')
    perception = report.get("perception", "")
    if perception:
        sections.append(f'<p class="note">{html.escape(perception)}</p>')

    def cell(value: Any) -> str:
        return html.escape(redact(value if isinstance(value, str) else json.dumps(value), secrets))

    rows = "".join(
        f"<tr><th>{html.escape(str(k))}</th><td>{cell(v)}</td></tr>" for k, v in report.items()
    )
    sections.append(f"<h2>Summary and metrics</h2><table class='summary'>{rows}</table>")
    if annotated is not None and image_frame is not None:
        view = global_view_with_trajectory(annotated, image_frame, recording, goal_polygon)
        cv2.imwrite(str(out / "global_view.png"), cv2.cvtColor(view, cv2.COLOR_RGB2BGR))
        sections.append(
            "<h2>Global view</h2><p>Trajectory in red from the orange start to the magenta final pose;"
            " waypoints as blue crosses; the projected target as a green star; the goal instance"
            " outlined in green. Live sensing: the virtual scan of each decimated depth frame"
            " where it was placed (teal: its match accepted, grey: rejected, light blue: not"
            " matched) and the live layer's unmapped cells as last recorded (purple).</p>"
            f'<img class="map" alt="global view with trajectory" src="{_png_data_uri(view)}">'
        )
    scans = _scan_views(recording, base)
    if scans:
        sections.append("<h2>Panoramic scans</h2>")
        for number, scan in enumerate(scans, 1):
            detection = scan["detection"]
            caption = f"Scan {number} at {scan['time']:.1f} s"
            if detection:
                target = detection.get("target")
                where = f", projected to ({target[0]:.2f}, {target[1]:.2f})" if target else ""
                caption += (
                    f": {html.escape(detection['query'])!s} pointed in view {detection['view_index'] + 1}"
                    f" (circles: the points; cross: their mean{where})"
                )
            images = "".join(
                f'<figure class="{"pointed" if pointed else ""}"><img alt="view {i + 1}" src="{uri}">'
                f"<figcaption>view {i + 1}</figcaption></figure>"
                for i, (uri, pointed) in enumerate(scan["images"])
            )
            sections.append(f"<h3>{caption}</h3><div class='views'>{images}</div>")
    calls = [(t["time"], c) for t in recording.ticks for c in t.get("model_calls", [])]
    sections.append(f"<h2>Model calls ({len(calls)})</h2>")
    for time, call in calls:
        error = (
            f"<p class='error'>error: {html.escape(redact(call.get('error', ''), secrets))}</p>"
            if call.get("error")
            else ""
        )
        sections.append(
            f"<details><summary>{time:.1f} s:"
            f" {html.escape(call.get('model', ''))}.{html.escape(call.get('method', ''))}"
            f" ({call.get('seconds', 0):.2f} s)</summary>"
            f"<h4>prompt</h4><pre>{html.escape(redact(str(call.get('prompt', '')), secrets))}</pre>"
            f"<h4>reply</h4><pre>{html.escape(redact(str(call.get('reply', '')), secrets))}</pre>{error}</details>"
        )
    sections.append(
        "<h2>Timeline</h2><p>Which leaf ran when (mission time): blue while RUNNING,"
        " green/red where it succeeded/failed.</p>"
    )
    sections.append(_timeline(recording))
    page = PAGE.format(
        title=html.escape(report.get("instruction", "run")), body="\n".join(sections)
    )
    path = out / "index.html"
    path.write_text(page, encoding="utf-8")
    return path


PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>NavA3 run: {title}</title>
<style>
body {{ font-family: sans-serif; margin: 1.5em; max-width: 1400px; }}
.verdict {{ font-size: 1.4em; font-weight: bold; }} .success {{ color: #1a7f2a; }} .failure {{ color: #b02020; }}
.note {{ background: #fff4d0; padding: .4em; }}
table.summary th {{ text-align: left; padding-right: 1em; vertical-align: top; }}
img.map {{ max-width: 100%; border: 1px solid #999; }}
.views {{ display: flex; flex-wrap: wrap; gap: 6px; }}
.views figure {{ margin: 0; }} .views img {{ width: 320px; }} .views figure.pointed img {{ outline: 4px solid #c0f; }}
pre {{ white-space: pre-wrap; background: #f4f4f4; padding: .5em; }}
</style></head>
<body>
{body}
<script>
window.addEventListener("load", function () {{
  var images = Array.prototype.slice.call(document.images);
  var broken = images.filter(function (img) {{ return !(img.complete && img.naturalWidth > 0); }});
  document.body.setAttribute("data-images", images.length);
  document.body.setAttribute("data-images-broken", broken.length);
  if (broken.length) {{ console.error(broken.length + " image(s) failed to load"); }}
}});
</script>
</body></html>
"""
