"""`nava3 run`: one NavA3 mission, in the bundled simulator by default or on a robot (--map).

Both paths build the mission through one assembly (nava3_bt/mission/assembly.py) and share
every observer: the live and log views, --record, --report, --rerun and --json.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
from pathlib import Path
from typing import Protocol, runtime_checkable

from nava3_bt.cli.arguments import (
    add_models_argument,
    add_seed_argument,
    add_world_argument,
    parse_pose,
)
from nava3_bt.errors import UserError
from nava3_bt.mission.assembly import Mission, check_run_values, perception_kind
from nava3_bt.mission.context import MissionSettings
from nava3_bt.mission.report import MissionReport
from nava3_bt.models.registry import POINTERS, REASONERS, load_models_file
from nava3_bt.redaction import redact, redact_value
from nava3_bt.terminal_text import printable
from nava3_bt.trees.variants import VARIANTS


@runtime_checkable
class Closing(Protocol):
    """An observer that holds something open (a publisher) until the run ends."""

    def close(self) -> None: ...


# Flags that describe the simulated world; a robot run refuses them (dest -> flag).
SIM_ONLY_FLAGS = {
    "world": "--world",
    "start": "--start",
    "goal": "--goal",
    "model_latency": "--model-latency",
    "conditions": "--conditions",
}


def add_run_command(subparsers: argparse._SubParsersAction) -> None:
    run = subparsers.add_parser(
        "run",
        help="run one mission: understand the instruction, find the object, go to it",
        description="Run one NavA3 mission. With --robot sim (the default) it runs in the simulated world "
        "with the offline models: the knowledge-base reasoner and SIMULATED perception (the pointer reads "
        "the simulator's ground-truth instance masks). With --map MAPDIR it runs on a real robot "
        "(--robot PROFILE, --models FILE); every view and recording works the same there. Exit status: "
        "0 success, 1 the mission failed, 2 a usage or configuration error, 130 interrupted by SIGINT,"
        " 143 by SIGTERM (docs/reliability.md).",
    )
    add_world_argument(
        run,
        default=None,
        help="simulated world: built in (default office), ithor:FloorPlanN, or a world .yaml file",
    )
    run.add_argument(
        "--map",
        type=Path,
        default=None,
        metavar="MAPDIR",
        help="run on a real robot in the building of this MAPDIR (nava3 map build), with --robot's"
        " drivers and --models' backends, instead of in a simulated world",
    )
    run.add_argument(
        "--instruction",
        required=True,
        metavar="TEXT",
        help="what the user wants, e.g. 'I want a cup of coffee'",
    )
    run.add_argument(
        "--robot",
        default="sim",
        metavar="PROFILE",
        help="robot profile: sim (default), realman-can, realman-tcp, go2 (see `nava3 robots`) or a"
        " profile .yaml. Without --map, a real driver runs the mission over its real transport"
        " against a simulated robot that speaks the protocol, in real time",
    )
    run.add_argument(
        "--start",
        type=parse_pose,
        default=None,
        metavar="X,Y,YAW",
        help="simulation: start pose, metres, metres, yaw in degrees (default: sampled from the"
        " world's spawn areas)",
    )
    add_seed_argument(
        run,
        help="seed for the waypoints, and in simulation the start pose and sensor noise (default 0)",
    )
    run.add_argument(
        "--conditions",
        default=None,
        metavar="NAME|FILE",
        help="simulation: real-world conditions, built in (ideal, realistic, realistic-navigation,"
        " harsh) or a conditions .yaml (docs/conditions.md); default ideal: the world is the map",
    )
    run.add_argument(
        "--model-latency",
        type=float,
        default=None,
        metavar="SECONDS",
        help="simulation: add this delay to every model call, as a remote VLM would (default 0)",
    )
    run.add_argument(
        "--variant",
        default="full",
        choices=VARIANTS,
        help="tree variant: the paper's ablations (default full)",
    )
    run.add_argument(
        "--goal",
        default=None,
        metavar="INSTANCE",
        help="simulation: ground-truth goal instance id to score against (default: the instance"
        " pointed at)",
    )
    run.add_argument(
        "--rate", type=float, default=20.0, metavar="HZ", help="tick rate, 1-200 (default 20)"
    )
    defaults = MissionSettings()
    run.add_argument(
        "--views",
        type=int,
        default=defaults.views_per_scan,
        metavar="N",
        help="views per panoramic scan, 1-72 (default: as many as the camera's field of view"
        f" needs with {defaults.scan_overlap_deg:g} degrees of overlap; fewer warn of gaps)",
    )
    run.add_argument(
        "--waypoints-per-region",
        type=int,
        default=defaults.waypoints_per_region,
        metavar="N",
        help="most waypoints explored in a region before switching; it is left sooner once"
        f" {defaults.region_coverage * 100:.0f}%% of its floor has been seen (default"
        f" {defaults.waypoints_per_region})",
    )
    run.add_argument(
        "--timeout",
        type=float,
        default=defaults.mission_timeout,
        metavar="SECONDS",
        help=f"mission time limit on the mission clock (default {defaults.mission_timeout:g})",
    )
    run.add_argument(
        "--model-budget",
        type=float,
        default=None,
        metavar="SECONDS",
        help="simulation: wall-clock seconds the models may hold the mission clock still, in all,"
        " before the mission fails (default: as long as --timeout; docs/reliability.md)",
    )
    run.add_argument(
        "--reasoner",
        choices=REASONERS,
        default=None,
        help="Reasoning-VLM backend (default: the models file's, else offline)",
    )
    run.add_argument(
        "--pointer",
        choices=POINTERS,
        default=None,
        help="Pointing-VLM backend (default: the models file's, else sim = SIMULATED perception)",
    )
    add_models_argument(run)
    run.add_argument(
        "--json", action="store_true", help="print one JSON object with the result last on stdout"
    )
    run.add_argument(
        "--view",
        choices=("live", "log", "quiet"),
        default=None,
        help="live: the tree with statuses redrawn in place (default on a terminal); log: a line per"
        " leaf step (default otherwise); quiet: the summary only",
    )
    run.add_argument(
        "--record",
        type=Path,
        default=None,
        metavar="FILE.jsonl",
        help="record every tick that changed something (statuses, blackboard, model calls, pose) and"
        " the camera frames; step through it with `nava3 replay FILE.jsonl`",
    )
    run.add_argument(
        "--report",
        type=Path,
        default=None,
        metavar="DIR",
        help="write DIR/index.html: a self-contained page with the summary, the map with the"
        " trajectory, every scan with the pointed pixels, every model call and a timeline",
    )
    run.add_argument(
        "--rerun",
        type=Path,
        default=None,
        metavar="FILE.rrd",
        help="also log poses, frames, points and the map to a rerun recording (extra .[rerun])",
    )
    run.add_argument(
        "--groot2",
        type=int,
        nargs="?",
        const=1667,  # BT.CPP's Groot2Publisher default, where Groot2 connects
        default=None,
        metavar="PORT",
        help="serve the running tree to Groot2 through BT.CPP's Groot2Publisher on PORT and"
        " PORT+1 (default 1667; needs behaviortreepy: pip install -e '.[dev]'; docs/debugging.md)",
    )
    run.add_argument(
        "--record-bag",
        type=Path,
        default=None,
        metavar="DIR",
        help="also record the run as an MCAP rosbag2 in DIR (path, markers, views, status, odometry,"
        " cmd_vel) for Foxglove or ros2 bag (extra .[ros2]; docs/ros2.md)",
    )
    run.add_argument(
        "--ros2-publish",
        action="store_true",
        help="publish the mission on ROS 2 topics over DDS while it runs (also on with the"
        " profile's ros2.publish; extra .[ros2]; docs/ros2.md)",
    )
    run.set_defaults(handler=run_command)


def run_command(args: argparse.Namespace) -> int:
    settings = MissionSettings(
        views_per_scan=args.views,
        waypoints_per_region=args.waypoints_per_region,
        mission_timeout=args.timeout,
        seed=args.seed,
        model_budget=args.model_budget,
    )
    # Checked before anything loads or opens, the same on both paths.
    check_run_values(args.rate, settings)
    for flag, path in (
        ("--record", args.record),
        ("--rerun", args.rerun),
        ("--report", args.report),
    ):
        _check_output(flag, path)
    common = {
        "instruction": args.instruction,
        "variant": args.variant,
        "reasoner": args.reasoner,
        "pointer": args.pointer,
        "models": load_models_file(args.models),
        "rate_hz": args.rate,
        "settings": settings,
        "seed": args.seed,
    }
    mission = _robot_mission(args, common) if args.map else _sim_mission(args, common)
    return run_mission(args, mission)


def run_mission(args: argparse.Namespace, mission: Mission) -> int:
    """Run an assembled mission with the views and recordings `args` ask for; exit status."""
    view = args.view or ("quiet" if args.json else ("live" if sys.stdout.isatty() else "log"))
    try:
        visitors, observers, recorder, rerun_log = _observers(args, mission, view)
    except BaseException:
        mission.close()  # a robot's drivers are open already
        raise
    if view != "quiet":
        _header(args, mission)
    try:
        report = mission.run(visitors=visitors, observers=observers)
    finally:
        for observer in observers:
            if isinstance(observer, Closing):
                observer.close()
    if recorder is not None:
        recorder.finish(report.as_dict())
        if args.record:
            print(f"recorded {len(recorder.lines)} lines to {args.record}", file=sys.stderr)
    if rerun_log is not None:
        rerun_log.finish()
    if args.report is not None:
        page = _write_report(args, mission, recorder, report)
        print(f"report: {page}", file=sys.stderr)
    if args.json:
        print(json.dumps(redact_value(report.as_dict())))
    else:
        _summary(report)
    outcome = getattr(mission, "outcome", None)
    if report.outcome == "interrupted":
        signum = (outcome.signal if outcome else None) or signal.SIGINT
        print(f"nava3: interrupted ({signal.Signals(signum).name})", file=sys.stderr)
        return 128 + int(signum)  # the shell's convention: 130 SIGINT, 143 SIGTERM
    return 0 if report.success else 1


def _check_output(flag: str, path: Path | None) -> None:
    """An output's folder exists, or is the one folder to create: a typo must not create a
    tree of folders somewhere, nor fail after the mission."""
    if path is None:
        return
    folder = path if flag == "--report" else path.parent
    if not folder.parent.is_dir() and not folder.is_dir():
        raise UserError(f"{flag} {path}: the folder {folder.parent} does not exist")
    if path.is_dir() and flag != "--report":
        raise UserError(f"{flag} {path}: is a folder, not a file")


def _say(text: str) -> None:
    """Print a line of the summary: no configured key, no escape bytes from an instruction
    or a reply."""
    print(printable(redact(text)))


def _sim_mission(args: argparse.Namespace, common: dict) -> Mission:
    from nava3_bt.mission.sim import SimMission, SimMissionConfig
    from nava3_bt.sim_stubs.conditions import IDEAL, load_conditions

    return SimMission(
        SimMissionConfig(
            **common,
            world=args.world or "office",
            start=args.start,
            model_latency=args.model_latency or 0.0,
            conditions=load_conditions(args.conditions) if args.conditions else IDEAL,
            goal=args.goal,
            robot=args.robot,
        )
    )


def _robot_mission(args: argparse.Namespace, common: dict) -> Mission:
    from nava3_bt.mission.robot import RobotMission, RobotMissionConfig

    for dest, flag in SIM_ONLY_FLAGS.items():
        if getattr(args, dest) is not None:
            raise UserError(
                f"{flag} describes the simulated world: a robot run (--map) takes no {flag}"
            )
    return RobotMission(RobotMissionConfig(**common, map_dir=args.map, robot=args.robot))


def _observers(args: argparse.Namespace, mission: Mission, view: str):
    """The views and recorders the flags ask for: (visitors, observers, recorder, rerun)."""
    visitors: list = []
    observers: list = []
    if view == "log":
        from nava3_bt.visualisation.progress_view import ProgressView

        visitors.append(ProgressView(mission.context.clock))
    elif view == "live":
        from nava3_bt.visualisation.live_view import LiveView

        observers.append(
            LiveView(
                root=mission.root,
                context=mission.context,
                title=f"nava3 run ({mission.profile.name}): {args.instruction!r}",
            )
        )
    recorder = None
    if args.record is not None or args.report is not None:
        from nava3_bt.visualisation.run_recording import RunRecorder

        pointer = mission.context.pointer
        meta = {
            "instruction": args.instruction,
            "world": mission.place,
            "robot": mission.profile.name,
            "perception": perception_kind(pointer),
        }
        if mission.simulated:  # the truth beside the estimate, and what the map lacks
            meta["conditions"] = mission.config.conditions.name
            meta["scene_changes"] = mission.scene_changes()
        recorder = RunRecorder(
            args.record or args.report / "run.jsonl",
            root=mission.root,
            context=mission.context,
            meta=meta,
            truth=mission.truth if mission.simulated else None,
            navigation=mission.navigation_summary,
            sensing=mission.sensing_view(),
        )
        observers.append(recorder)
    rerun_log = None
    if args.rerun is not None:
        from nava3_bt.visualisation.rerun_log import RerunLogger

        rerun_log = RerunLogger(args.rerun, mission=mission)
        observers.append(rerun_log)
    # ROS 2 (docs/ros2.md): closed by run_mission like every observer with close().
    profile_ros2 = mission.profile.ros2
    if args.record_bag is not None:
        from nava3_bt.ros2.bag import BagRecorder

        distro = profile_ros2.distro if profile_ros2 else "humble"
        observers.append(BagRecorder(args.record_bag, mission=mission, distro=distro))
    if args.ros2_publish or (profile_ros2 is not None and profile_ros2.publish):
        from nava3_bt.ros2.publisher import Ros2Publisher, publish_settings

        observers.append(Ros2Publisher(mission=mission, settings=publish_settings(mission)))
    # Last: a publisher opened here is closed by run_mission, and nothing after it can fail.
    if args.groot2 is not None:
        if not 0 < args.groot2 < 65535:
            raise UserError(
                f"--groot2 {args.groot2}: a port from 1 to 65534 (it also binds PORT+1)"
            )
        from nava3_bt.visualisation.groot2_mirror import Groot2Mirror

        observers.append(Groot2Mirror(root=mission.root, port=args.groot2))
    return visitors, observers, recorder, rerun_log


def _header(args: argparse.Namespace, mission: Mission) -> None:
    start = mission.start
    context = mission.context
    where = (
        ""
        if mission.simulated and mission.profile.driver == "sim"
        else f" (real {mission.profile.driver} driver"
        + (" against a simulated peer, real time)" if mission.simulated else ")")
    )
    print(
        f"mission: {args.instruction!r} in {mission.place} from ({start.x:.2f}, {start.y:.2f}, "
        f"{math.degrees(start.yaw):.0f} deg); {context.reasoner.name} reasoner, "
        f"{context.pointer.name} pointer; robot {mission.profile.name}{where}"
    )
    if context.pointer.simulated:
        print(
            "note: SIMULATED perception (ground-truth instance masks); results are not real-robot results"
        )


def _summary(report: MissionReport) -> None:
    verdict = "SUCCESS" if report.success else "FAILURE"
    if report.outcome == "interrupted":
        verdict = "INTERRUPTED"
    judged = "" if report.simulated else " (the tree's own verdict: a robot has no ground truth)"
    _say(f"\n{verdict}: {report.instruction!r}{judged}")
    if report.target_object:
        goal = (
            f"; goal instance {report.target_instance} [{report.target_instance_source}]"
            if report.simulated
            else ""
        )
        _say(f"  target: {report.target_object} (query {report.query!r}){goal}")
        _say(f"  reasoning: {report.rationale}")
    if report.target_position is not None:
        x, y = report.target_position
        _say(f"  target projected to the map at ({x:.2f}, {y:.2f})")
    _say(f"  regions visited: {', '.join(report.regions_visited) or 'none'}")
    if report.navigation_error_m is not None:
        _say(
            f"  navigation error {report.navigation_error_m:.2f} m,"
            f" line of sight {'yes' if report.line_of_sight else 'no'} (success needs <= 1.00 m and line of sight)"
        )
    _say(
        f"  path {report.path_length_m:.1f} m in {report.mission_time_s:.1f} s mission time,"
        f" {report.wall_time_s:.2f} s wall;"
        f" {report.ticks} ticks, p50 {report.tick_p50_ms:.2f} ms, p99 {report.tick_p99_ms:.2f} ms,"
        f" max {report.tick_max_ms:.2f} ms; {report.model_calls} model calls"
    )
    if report.conditions is not None:
        pose = (
            f"; pose error mean {report.pose_error_mean_m:.2f} m, p95 {report.pose_error_p95_m:.2f} m,"
            f" final {report.pose_error_final_m:.2f} m"
            if report.pose_error_mean_m is not None
            else ""
        )
        _say(f"  conditions {report.conditions}: {report.contacts} contacts{pose}")
    if report.failure_reason:
        _say(f"  reason: {report.failure_reason}")
    _say(f"  {report.perception}")


def _write_report(args: argparse.Namespace, mission: Mission, recorder, report) -> Path:
    from nava3_bt.visualisation.run_recording import recording_from_lines
    from nava3_bt.visualisation.run_report import write_report

    secrets = []
    for section in mission.config.models.values():
        if isinstance(section, dict):
            secrets.append(str(section.get("api_key", "")))
            secrets.append(os.environ.get(str(section.get("api_key_env", "")), ""))
    return write_report(
        args.report,
        recording=recording_from_lines(recorder.path, recorder.lines),  # no second read
        report=report.as_dict(),
        annotated=mission.map.annotated,
        image_frame=mission.map.image_frame,
        goal_polygon=mission.goal_polygon(report),
        secrets=tuple(s for s in secrets if s),
    )
