"""`nava3 replay run.jsonl`: step through a recorded run in the terminal; `nava3 replay
--to-bag run.jsonl DIR`: convert it to an MCAP rosbag2."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import Any

from nava3_bt.errors import UserError
from nava3_bt.visualisation.run_recording import Recording, read_recording

MARKS = {"SUCCESS": "+", "FAILURE": "x", "RUNNING": "*", "INVALID": " "}
HELP = (
    "n/Enter next, p previous, m next model call, f next failure, j N jump to line N, e end, q quit"
)


def add_replay_command(subparsers: argparse._SubParsersAction) -> None:
    replay = subparsers.add_parser(
        "replay",
        help="step through a run recorded with `nava3 run --record`, or convert it to a rosbag2",
        description="Show a recorded run one tick at a time: the tree with each node's status on"
        f" that tick, the key blackboard values, the pose and the model calls made. Keys: {HELP}."
        " Commands are read from the terminal, or from --keys. With --to-bag, write the recording"
        " as the MCAP rosbag2 `nava3 run --record-bag` writes instead (extra .[ros2];"
        " docs/ros2.md).",
    )
    replay.add_argument("recording", type=Path, nargs="?", default=None, metavar="RUN.jsonl")
    replay.add_argument(
        "--to-bag",
        nargs=2,
        type=Path,
        default=None,
        metavar=("RUN.jsonl", "DIR"),
        help="convert RUN.jsonl to a rosbag2 in DIR (a new folder): odometry at the recorded"
        " poses, path, markers, scan and pointed views from the frame files, status lines",
    )
    replay.add_argument(
        "--distro",
        choices=("humble", "jazzy"),
        default="humble",
        help="whose message definitions the bag carries (--to-bag; default humble)",
    )
    replay.add_argument(
        "--keys", default=None, metavar="KEYS", help='commands to run, e.g. "m m f q" (no prompt)'
    )
    replay.set_defaults(handler=replay_command)


def tree_lines(recording: Recording, state: dict[str, Any]) -> list[str]:
    lines = []
    for node in recording.header["tree"]:
        status = state["statuses"].get(node["name"], "INVALID")
        message = state["messages"].get(node["name"], "") if status != "INVALID" else ""
        kind = "" if node["kind"] == "leaf" else f" [{node['type']}]"
        lines.append(
            f"{'    ' * node['depth']}{MARKS.get(status, '?')} {node['name']}{kind}"
            + (f" -- {message}" if message else "")
        )
    return lines


def blackboard_lines(state: dict[str, Any]) -> list[str]:
    board = state["blackboard"]
    goal, region = board.get("goal"), board.get("region")
    detection, target = board.get("detection"), board.get("target_position")
    pose = state.get("pose")
    return [
        f"target    {goal['target_object']!r} (query {goal['query']!r})" if goal else "target    -",
        f"region    {region['label']}" if region else "region    -",
        f"waypoint  {board.get('waypoint') or '-'}",
        f"points    {detection['points'][:4]} in view {detection['view_index'] + 1}"
        if detection
        else "points    -",
        f"target at {target}" if target else "target at -",
        f"pose      ({pose[0]:.2f}, {pose[1]:.2f}, {math.degrees(pose[2]):.0f} deg)"
        if pose
        else "pose      -",
    ]


def show(recording: Recording, index: int, out=None) -> None:
    out = out or sys.stdout
    tick = recording.ticks[index]
    state = recording.state_at(index)
    print(
        f"--- line {index + 1}/{len(recording.ticks)}: tick {tick['tick']} at {tick['time']:.2f} s ---",
        file=out,
    )
    print("\n".join(tree_lines(recording, state)), file=out)
    print("\n".join(blackboard_lines(state)), file=out)
    truth = next((t["truth"] for t in reversed(recording.ticks[: index + 1]) if "truth" in t), None)
    navigation = next(
        (t["navigation"] for t in reversed(recording.ticks[: index + 1]) if "navigation" in t), None
    )
    if navigation is not None:
        x, y, yaw = navigation["correction"]
        print(
            f"navigation: {navigation['localiser']} quality {navigation['quality']:.2f},"
            f" map<-odom ({x:.2f}, {y:.2f}, {math.degrees(yaw):.1f} deg),"
            f" {navigation['accepted']}/{navigation['matches']} matches accepted,"
            f" {navigation['unmapped_cells']} unmapped cells in the live layer",
            file=out,
        )
    sensing = tick.get("sensing")
    if sensing is not None:  # what live sensing saw on this line
        parts = []
        if "scan" in sensing:
            match = sensing.get("match")
            parts.append(
                f"scan of {len(sensing['scan'])} points"
                + (
                    f", match quality {match['quality']:.2f}"
                    f" {'accepted' if match['accepted'] else 'rejected'}"
                    if match
                    else ""
                )
            )
        if "layer" in sensing:
            parts.append(f"live layer {len(sensing['layer'])} unmapped cells")
        print(f"sensing: {'; '.join(parts)}", file=out)
    if truth is not None:  # simulation: what only the simulator knows
        x, y, yaw = truth["pose"]
        print(
            f"truth (sim only): pose ({x:.2f}, {y:.2f}, {math.degrees(yaw):.0f} deg),"
            f" {len(truth['people'])} people, {truth['contacts']} contacts",
            file=out,
        )
    for call in tick.get("model_calls", []):
        print(f"model call {call['model']}.{call['method']} ({call['seconds']:.2f} s)", file=out)
        print(f"  prompt: {str(call['prompt'])[:400]}", file=out)
        print(f"  reply:  {str(call['reply'])[:400]}", file=out)
        if call.get("error"):
            print(f"  error:  {call['error']}", file=out)


def perception_label(recording: Recording) -> str:
    """What pointed in the recorded run: SIMULATED (the simulator's masks) or the model's
    backend; a run's outcome is only read alongside it."""
    perception = recording.header.get("perception")
    if perception is None and recording.end:  # the run's report names it too
        perception = recording.end.get("report", {}).get("perception")
    if perception is None:
        return "not recorded"
    if str(perception).startswith("SIMULATED"):
        return "SIMULATED (ground-truth instance masks; not a real-robot result)"
    return str(perception)


def _next(indices: list[int], current: int) -> int | None:
    return next((i for i in indices if i > current), None)


def to_bag(recording_path: Path, out: Path, distro: str) -> int:
    try:
        import rosbags  # noqa: F401  (the bag writer)

        from nava3_bt.ros2.recording_bag import recording_to_bag
    except ImportError:
        raise UserError("--to-bag needs the ros2 extra: pip install -e '.[ros2]'") from None
    counts = recording_to_bag(read_recording(recording_path), out, distro=distro)
    listed = ", ".join(f"{topic} {count}" for topic, count in counts.items())
    print(f"{out}: rosbag2 (MCAP, {distro}) with {sum(counts.values())} messages: {listed}")
    return 0


def replay_command(args: argparse.Namespace) -> int:
    if (args.recording is None) == (args.to_bag is None):
        raise UserError("give either RUN.jsonl or --to-bag RUN.jsonl DIR")
    if args.to_bag is not None:
        return to_bag(*args.to_bag, args.distro)
    recording = read_recording(args.recording)
    if not recording.ticks:
        raise UserError(f"{args.recording}: the recording has no ticks")
    scripted = args.keys is not None
    commands = iter(args.keys.split()) if scripted else None
    index = 0
    print(f"{args.recording}: perception {perception_label(recording)}")
    show(recording, index)
    while True:
        if scripted:
            command = next(commands, "q")
        else:
            try:
                command = input(f"[{HELP}] > ").strip() or "n"
            except EOFError:
                command = "q"
        target: int | None = index
        if command == "q":
            break
        if command == "n":
            target = min(index + 1, len(recording.ticks) - 1)
        elif command == "p":
            target = max(index - 1, 0)
        elif command == "e":
            target = len(recording.ticks) - 1
        elif command == "m":
            target = _next(recording.model_call_lines(), index)
        elif command == "f":
            target = _next(recording.failure_lines(), index)
        elif command.startswith("j"):
            number = command[1:] or (next(commands, "") if scripted else input("line: "))
            try:
                target = min(max(int(number) - 1, 0), len(recording.ticks) - 1)
            except ValueError:
                print(f"not a line number: {number!r}")
                continue
        else:
            print(f"unknown command {command!r}: {HELP}")
            continue
        if target is None:
            print(
                {"m": "no model call after this line", "f": "no failure after this line"}[command]
            )
            continue
        index = target
        show(recording, index)
    if recording.end:
        report = recording.end["report"]
        outcome = "SUCCESS" if report.get("success") else "FAILURE"
        reason = f" {report['failure_reason']}" if report.get("failure_reason") else ""
        print(f"end: {outcome}{reason} (perception {perception_label(recording)})")
    return 0
