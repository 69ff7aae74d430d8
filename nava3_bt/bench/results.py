"""From episode rows to the paper's tables: per-scene NE/SR/SPL, results.json, results.md
(Table 1's layout) and a bar chart of SR per scene and method."""

from __future__ import annotations

import json
import math
from collections import Counter
from pathlib import Path
from typing import Any

from nava3_bt.bench.paper_results import PAPER_ROWS, PAPER_SCENES

SIM_NOTE = "SIMULATED perception (the pointer reads ground-truth instance masks)"


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    if not rows:
        return {"episodes": 0}
    errors = [r["navigation_error_m"] for r in rows if r["navigation_error_m"] is not None]
    return {
        "episodes": len(rows),
        "ne_mean_m": round(sum(errors) / len(errors), 3) if errors else None,
        "sr": round(sum(r["success"] for r in rows) / len(rows), 4),
        "spl": round(sum(r["spl"] for r in rows) / len(rows), 4),
        "path_length_mean_m": round(sum(r["path_length_m"] for r in rows) / len(rows), 2),
        "mission_time_mean_s": round(sum(r["mission_time_s"] for r in rows) / len(rows), 1),
        "failures": dict(Counter(_reason(r) for r in rows if not r["success"]).most_common()),
        **_conditions_figures(rows),
    }


def _conditions_figures(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Contacts and the pose estimate's error against the truth (rows from before these
    were recorded have none)."""
    contacts = [r["contacts"] for r in rows if r.get("contacts") is not None]
    out: dict[str, Any] = {}
    if contacts:
        out["contacts_per_episode"] = round(sum(contacts) / len(contacts), 3)
        out["episodes_with_contact"] = round(sum(c > 0 for c in contacts) / len(contacts), 4)
    for name in ("pose_error_mean_m", "pose_error_p95_m", "pose_error_final_m"):
        values = [r[name] for r in rows if r.get(name) is not None]
        if values:
            out[name] = round(sum(values) / len(values), 3)
    return out


def _reason(row: dict[str, Any]) -> str:
    reason = row["failure_reason"] or "unknown"
    # Group "no path to (3.21, 4.50)"-style reasons by their words, not their numbers.
    return reason.split(" (")[0].split(":")[0].strip()


def aggregate(
    rows: list[dict[str, Any]], scenes: list[str], meta: dict[str, Any]
) -> dict[str, Any]:
    methods = list(dict.fromkeys(r["method"] for r in rows))
    out: dict[str, Any] = {**meta, "perception": _perception(rows), "methods": {}}
    for method in methods:
        mine = [r for r in rows if r["method"] == method]
        per_scene = {scene: summarise([r for r in mine if r["scene"] == scene]) for scene in scenes}
        srs = [s["sr"] for s in per_scene.values() if s["episodes"]]
        out["methods"][method] = {
            "scenes": per_scene,
            "overall": summarise(mine),
            "avg_sr": round(sum(srs) / len(srs), 4) if srs else None,
            "perception": _perception(mine),  # a run may compare the sim pointer with a VLM
        }
    return out


def _perception(rows: list[dict[str, Any]]) -> str:
    kinds = sorted({r["perception"] for r in rows})
    return "; ".join(SIM_NOTE if k.startswith("SIMULATED") else k for k in kinds)


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100.0 * value:.1f}%"


def _number(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def _metres(value: float | None) -> str:
    return (
        "-" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.2f}"
    )


def markdown(results: dict[str, Any], scenes: list[str]) -> str:
    lines = [
        f"# NavA3-BT benchmark: {results['suite']} ({results['episodes_per_task']} start conditions"
        f" per task, seed {results['seed']})",
        "",
        f"Perception: {results['perception']}. Success: within"
        f" {results['success_radius_m']:g} m of the goal with line of sight. NE in metres (mean),"
        " SR and SPL over all episodes of the scene.",
        "",
    ]
    kinds = {m.get("perception", results["perception"]) for m in results["methods"].values()}
    if len(kinds) > 1:  # mixed: every row says which perception it measured
        lines += [
            f"- {method}: {data['perception']}" for method, data in results["methods"].items()
        ]
        lines.append("")
    header = ["Method"] + [f"{scene} {m}" for scene in scenes for m in ("NE↓", "SR↑")]
    header += ["SPL↑", "Avg. SR↑", "episodes"]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for method, data in results["methods"].items():
        cells = [method]
        for scene in scenes:
            s = data["scenes"][scene]
            cells += [_metres(s.get("ne_mean_m")), _pct(s.get("sr"))]
        cells += [
            f"{data['overall']['spl']:.3f}",
            _pct(data["avg_sr"]),
            str(data["overall"]["episodes"]),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    paper = paper_rows(results, scenes)
    for label, values in paper:
        cells = [f"*{label}*"]
        for scene in scenes:
            ne, sr = values.get(scene, (None, None))
            cells += [_metres(ne), _pct(sr)]
        srs = [values[s][1] for s in scenes if s in values]
        cells += ["-", _pct(sum(srs) / len(srs)) if srs else "-", "-"]
        lines.append("| " + " | ".join(cells) + " |")
    if paper:
        lines += [
            "",
            "Rows in *italics* are the NavA3 paper's published numbers, for orientation only:"
            " they are REAL-WORLD results on the authors' robot and building with GPT-4o and"
            " NaviAfford, not the same experiment as the rows above.",
        ]
    lines += ["", "## Real-world conditions", ""]
    lines += [
        "| Method | Conditions | SR | contacts / episode | episodes with a contact |"
        " pose error mean (m) | pose error p95 (m) | final pose error (m) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    specs = results.get("method_specs", {})
    for method, data in results["methods"].items():
        overall = data["overall"]
        lines.append(
            "| "
            + " | ".join(
                [
                    method,
                    specs.get(method, {}).get("conditions", "ideal"),
                    _pct(overall.get("sr")),
                    _number(overall.get("contacts_per_episode")),
                    _pct(overall.get("episodes_with_contact")),
                    _metres(overall.get("pose_error_mean_m")),
                    _metres(overall.get("pose_error_p95_m")),
                    _metres(overall.get("pose_error_final_m")),
                ]
            )
            + " |"
        )
    lines += [
        "",
        "A contact is any touch of the robot's footprint with an obstacle, wall or person: a"
        " real base has no bumper, so an episode with one fails (reason `collision`) unless its"
        " condition allows contacts. Pose errors are the robot's own estimate against the"
        " simulator's truth, averaged over episodes (docs/conditions.md).",
    ]
    lines += ["", "## Failures", ""]
    for method, data in results["methods"].items():
        failures = data["overall"]["failures"]
        text = ", ".join(f"{reason} ({n})" for reason, n in failures.items()) or "none"
        lines.append(f"- {method}: {text}")
    timing = results.get("timing")
    if timing:
        lines += [
            "",
            f"Ran {timing['episodes_run']} episodes in {timing['wall_s']:.0f} s with"
            f" {timing['workers']} {timing['executor']} worker(s):"
            f" {timing['episodes_per_minute']:.1f} episodes per minute.",
        ]
    return "\n".join(lines) + "\n"


def paper_rows(results: dict[str, Any], scenes: list[str]) -> list[tuple[str, dict]]:
    """The paper's rows for the variants in these results, where the scenes are the paper's."""
    if not set(scenes) & set(PAPER_SCENES):
        return []
    variants = {m["variant"] for m in results.get("method_specs", {}).values()}
    return [(label, values) for variant, label, values in PAPER_ROWS if variant in variants]


def bar_chart(results: dict[str, Any], scenes: list[str], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")  # headless: no display needed
    import matplotlib.pyplot as plt

    methods = list(results["methods"])
    paper = paper_rows(results, scenes)
    groups = len(methods) + len(paper)
    width = 0.8 / max(groups, 1)
    figure, axes = plt.subplots(figsize=(max(6.0, 1.6 * len(scenes) + 2), 4.2))
    xs = range(len(scenes))
    for i, method in enumerate(methods):
        values = [
            100.0 * (results["methods"][method]["scenes"][s].get("sr") or 0.0) for s in scenes
        ]
        perception = results["methods"][method].get("perception", results["perception"])
        kind = "sim" if perception.startswith("SIMULATED") else perception
        axes.bar([x + i * width for x in xs], values, width, label=f"{method} ({kind})")
    for j, (label, values) in enumerate(paper):
        heights = [100.0 * values[s][1] if s in values else 0.0 for s in scenes]
        axes.bar(
            [x + (len(methods) + j) * width for x in xs],
            heights,
            width,
            label=f"{label}",
            hatch="//",
            fill=False,
        )
    axes.set_xticks([x + width * (groups - 1) / 2 for x in xs], scenes, rotation=15, ha="right")
    axes.set_ylabel("success rate (%)")
    axes.set_ylim(0, 100)
    kinds = {m.get("perception", results["perception"]) for m in results["methods"].values()}
    perception = results["perception"].split(" (")[0] if len(kinds) == 1 else "mixed perception"
    axes.set_title(f"SR per scene: {results['suite']} ({perception})")
    axes.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)


def write_results(out: Path, results: dict[str, Any], scenes: list[str]) -> None:
    (out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    (out / "results.md").write_text(markdown(results, scenes))
    bar_chart(results, scenes, out / "sr_per_scene.png")
