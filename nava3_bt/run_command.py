"""`nava3 run`: one NavA3 mission, in the bundled simulator by default."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import TextIO

import py_trees

from nava3_bt.clock import Clock
from nava3_bt.drivers.base import Pose2D
from nava3_bt.errors import UserError
from nava3_bt.mission_context import MissionSettings
from nava3_bt.models.registry import POINTERS, REASONERS, load_models_file
from nava3_bt.sim_commands import parse_pose
from nava3_bt.trees.variants import VARIANTS


def add_run_command(subparsers: argparse._SubParsersAction) -> None:
    run = subparsers.add_parser(
        "run",
        help="run one mission: understand the instruction, find the object, go to it",
        description="Run one NavA3 mission. With --robot sim (the default) it runs in the simulated world "
        "with the offline models: the knowledge-base reasoner and SIMULATED perception (the pointer reads "
        "the simulator's ground-truth instance masks). Exit status: 0 success, 1 the mission failed, "
        "2 a usage or configuration error.",
    )
    run.add_argument(
        "--world",
        default="office",
        metavar="WORLD",
        help="built-in world (default office), ithor:FloorPlanN, or a world .yaml file",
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
        " profile .yaml. With a real driver the mission runs through that driver, over its real"
        " transport, against a simulated robot that speaks the protocol, in real time",
    )
    run.add_argument(
        "--start",
        type=parse_pose,
        default=None,
        metavar="X,Y,YAW",
        help="start pose: metres, metres, yaw in degrees (default: sampled from the world's spawn areas)",
    )
    run.add_argument(
        "--seed",
        type=int,
        default=0,
        help="seed for the start pose, waypoints and sensor noise (default 0)",
    )
    run.add_argument(
        "--model-latency",
        type=float,
        default=0.0,
        metavar="SECONDS",
        help="add this delay to every model call, as a remote VLM would (default 0)",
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
        help="ground-truth goal instance id to score against (default: the instance pointed at)",
    )
    run.add_argument(
        "--rate", type=float, default=20.0, metavar="HZ", help="tick rate (default 20)"
    )
    defaults = MissionSettings()
    run.add_argument(
        "--views",
        type=int,
        default=defaults.views_per_scan,
        metavar="N",
        help=f"views per panoramic scan (default {defaults.views_per_scan})",
    )
    run.add_argument(
        "--waypoints-per-region",
        type=int,
        default=defaults.waypoints_per_region,
        metavar="N",
        help=f"waypoints explored in a region before switching (default {defaults.waypoints_per_region})",
    )
    run.add_argument(
        "--timeout",
        type=float,
        default=defaults.mission_timeout,
        metavar="SECONDS",
        help=f"mission time limit on the mission clock (default {defaults.mission_timeout:g})",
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
    run.add_argument(
        "--models",
        type=Path,
        default=None,
        metavar="FILE",
        help="YAML with reasoner/pointer endpoints and prompt overrides (docs/models.md)",
    )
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
    run.set_defaults(handler=run_command)


class ProgressView(py_trees.visitors.VisitorBase):
    """A tree visitor that prints each leaf that finishes and what the running leaf is doing."""

    def __init__(self, clock: Clock, stream: TextIO = sys.stdout) -> None:
        super().__init__(full=False)
        self.clock = clock
        self.stream = stream
        self._running: tuple[str, str] | None = None

    def run(self, behaviour: py_trees.behaviour.Behaviour) -> None:
        Status = py_trees.common.Status
        if behaviour.children:
            return
        message = behaviour.feedback_message or ""
        if behaviour.status == Status.RUNNING:
            key = (behaviour.name, message.split(",")[0].split(":")[0])
            if key != self._running:
                self._running = key
                self._line(behaviour.name, message)
        elif message and behaviour.status in (Status.SUCCESS, Status.FAILURE):
            # Visited and finished: it finished on this tick.
            self._line(
                behaviour.name,
                f"{'done' if behaviour.status == Status.SUCCESS else 'FAILED'}: {message}",
            )
            self._running = None

    def _line(self, leaf: str, message: str) -> None:
        print(f"[{self.clock.now():7.1f} s] {leaf:<22} {message}", file=self.stream, flush=True)


def run_command(args: argparse.Namespace) -> int:
    from nava3_bt.sim_mission import SimMission, SimMissionConfig

    if args.map is not None:
        return _robot_run(args)
    from nava3_bt.sim_stubs.sim_pointer import SimPointer

    if args.model_latency < 0 or not math.isfinite(args.model_latency):
        raise UserError("--model-latency must be a non-negative number of seconds")
    if args.rate <= 0 or args.views < 1 or args.waypoints_per_region < 1 or args.timeout <= 0:
        raise UserError("--rate, --views, --waypoints-per-region and --timeout must be positive")
    settings = MissionSettings(
        views_per_scan=args.views,
        waypoints_per_region=args.waypoints_per_region,
        mission_timeout=args.timeout,
        seed=args.seed,
    )
    config = SimMissionConfig(
        world=args.world,
        instruction=args.instruction,
        start=args.start,
        seed=args.seed,
        model_latency=args.model_latency,
        variant=args.variant,
        goal=args.goal,
        rate_hz=args.rate,
        settings=settings,
        reasoner=args.reasoner,
        pointer=args.pointer,
        models=load_models_file(args.models),
        robot=args.robot,
    )
    mission = SimMission(config)
    view = args.view or ("quiet" if args.json else ("live" if sys.stdout.isatty() else "log"))
    progress = ProgressView(mission.context.clock) if view == "log" else None
    observers: list = []
    if view == "live":
        from nava3_bt.visualisation.live_view import LiveView

        observers.append(
            LiveView(
                root=mission.root, context=mission.context, title=f"nava3 run: {args.instruction!r}"
            )
        )
    recorder = _recorder(args, mission)
    if recorder is not None:
        observers.append(recorder)
    rerun_log = _rerun_logger(args, mission)
    if rerun_log is not None:
        observers.append(rerun_log)
    if view != "quiet":
        start: Pose2D = mission.start
        print(
            f"mission: {args.instruction!r} in {mission.world.name} from ({start.x:.2f}, {start.y:.2f}, "
            f"{math.degrees(start.yaw):.0f} deg); {mission.context.reasoner.name} reasoner, "
            f"{mission.context.pointer.name} pointer; robot {mission.profile.name}"
            + (
                ""
                if mission.peer_robot is None
                else f" (real {mission.profile.driver} driver against a simulated peer, real time)"
            )
        )
        if isinstance(mission.context.pointer, SimPointer):
            print(
                "note: SIMULATED perception (ground-truth instance masks); results are not real-robot results"
            )
    report = mission.run(visitors=[progress] if progress else [], observers=observers)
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
        print(json.dumps(report.as_dict()))
    else:
        _summary(report)
    return 0 if report.success else 1


def _summary(report) -> None:
    verdict = "SUCCESS" if report.success else "FAILURE"
    print(f"\n{verdict}: {report.instruction!r}")
    if report.target_object:
        print(
            f"  target: {report.target_object} (query {report.query!r}); goal instance {report.target_instance} "
            f"[{report.target_instance_source}]"
        )
        print(f"  reasoning: {report.rationale}")
    print(f"  regions visited: {', '.join(report.regions_visited) or 'none'}")
    if report.navigation_error_m is not None:
        print(
            f"  navigation error {report.navigation_error_m:.2f} m,"
            f" line of sight {'yes' if report.line_of_sight else 'no'} (success needs <= 1.00 m and line of sight)"
        )
    print(
        f"  path {report.path_length_m:.1f} m in {report.mission_time_s:.1f} s mission time,"
        f" {report.wall_time_s:.2f} s wall;"
        f" {report.ticks} ticks, p50 {report.tick_p50_ms:.2f} ms, p99 {report.tick_p99_ms:.2f} ms,"
        f" max {report.tick_max_ms:.2f} ms; {report.model_calls} model calls"
    )
    if report.failure_reason:
        print(f"  reason: {report.failure_reason}")
    print(f"  {report.perception}")


def _recorder(args: argparse.Namespace, mission):
    if args.record is None and args.report is None:
        return None
    from nava3_bt.visualisation.run_recording import RunRecorder

    path = args.record or args.report / "run.jsonl"
    meta = {
        "instruction": args.instruction,
        "world": mission.world.name,
        "robot": mission.profile.name,
        "perception": "SIMULATED"
        if mission.context.pointer.name == "sim-perception"
        else mission.context.pointer.name,
    }
    return RunRecorder(path, root=mission.root, context=mission.context, meta=meta)


def _rerun_logger(args: argparse.Namespace, mission):
    if args.rerun is None:
        return None
    from nava3_bt.visualisation.rerun_log import RerunLogger

    return RerunLogger(args.rerun, mission=mission)


def _write_report(args: argparse.Namespace, mission, recorder, report) -> Path:
    from nava3_bt.visualisation.run_recording import recording_from_lines
    from nava3_bt.visualisation.run_report import write_report

    goal_id = report.target_instance
    polygon = None
    if goal_id:
        try:
            polygon = [list(p) for p in mission.world.solid(goal_id).footprint().exterior.coords]
        except KeyError:
            polygon = None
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
        goal_polygon=polygon,
        secrets=tuple(s for s in secrets if s),
    )


def _robot_run(args: argparse.Namespace) -> int:
    from nava3_bt.robot_mission import RobotMission, RobotMissionConfig

    settings = MissionSettings(
        views_per_scan=args.views,
        waypoints_per_region=args.waypoints_per_region,
        mission_timeout=args.timeout,
    )
    mission = RobotMission(
        RobotMissionConfig(
            map_dir=args.map,
            robot=args.robot,
            instruction=args.instruction,
            variant=args.variant,
            reasoner=args.reasoner,
            pointer=args.pointer,
            models=load_models_file(args.models),
            rate_hz=args.rate,
            settings=settings,
        )
    )
    observers: list = []
    if (args.view or ("live" if sys.stdout.isatty() else "log")) == "live" and not args.json:
        from nava3_bt.visualisation.live_view import LiveView

        observers.append(
            LiveView(
                root=mission.root,
                context=mission.context,
                title=f"{mission.profile.name}: {args.instruction!r}",
            )
        )
    print(f"mission on {mission.profile.name} in {args.map}: {args.instruction!r}", file=sys.stderr)
    result = mission.run(observers=observers)
    print(json.dumps(result) if args.json else "\n".join(f"  {k}: {v}" for k, v in result.items()))
    return 0 if result["outcome"] == "success" else 1
