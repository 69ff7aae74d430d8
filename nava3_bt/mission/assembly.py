"""One mission assembly for simulation and robots: context, tree, runner, workers, teardown.

The front-ends (`mission.sim`, `mission.robot`) supply what differs between them: where
the base, camera, clock and map come from, how the mission is scored and what to close.
Everything else is built here once, so a robot run is the simulated run with other drivers
and every observer (live view, recorder, report, rerun) works on both.
"""

from __future__ import annotations

import abc
import dataclasses
import gc
import math
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import py_trees

from nava3_bt import limits
from nava3_bt.blackboard import mission_value, reset_mission_state
from nava3_bt.clock import Clock
from nava3_bt.drivers.base import Base, NavigatingBase
from nava3_bt.drivers.camera import Camera
from nava3_bt.drivers.motion_limits import BaseLimits
from nava3_bt.drivers.robot_profile import NavigationProfile, RobotProfile
from nava3_bt.errors import UserError
from nava3_bt.frames import Pose2D
from nava3_bt.mapping.map_directory import MapBundle
from nava3_bt.mapping.room_parts import with_room_parts
from nava3_bt.mission.context import MissionContext, MissionSettings
from nava3_bt.mission.report import MissionReport, pose_list
from nava3_bt.mission.runner import MissionRunner, RunOutcome, TickObserver
from nava3_bt.models.candidates import candidate_names
from nava3_bt.models.interfaces import PointingModel, ReasoningModel, RegionOption
from nava3_bt.models.registry import build_reasoner
from nava3_bt.models.sentence_embeddings import shared_embedder
from nava3_bt.navigation.grid_planner import GridPlanner
from nava3_bt.navigation.live_sensing import LiveSensing, SensingView
from nava3_bt.navigation.localisation import LocalisedBase, make_localiser
from nava3_bt.navigation.obstacle_layer import LayerSettings, ObstacleLayer
from nava3_bt.panorama import gap_warning
from nava3_bt.trees.nava3_tree import create_nava3_tree
from nava3_bt.trees.variants import VARIANTS, global_inputs
from nava3_bt.workers import WorkerPool

# Ranges for the numbers a user gives a mission (CLI flags); checked before anything opens.
RATE_HZ, VIEWS, WAYPOINTS_PER_REGION = limits.RATE_HZ, limits.VIEWS, limits.WAYPOINTS_PER_REGION


def check_run_values(rate_hz: float, settings: MissionSettings) -> None:
    """The tick rate and mission settings are usable: one line naming the flag if not."""

    def within(flag: str, value: float, low: float, high: float) -> None:
        if not (math.isfinite(value) and low <= value <= high):
            raise UserError(f"{flag} must be between {low:g} and {high:g}, got {value:g}")

    within("--rate", rate_hz, *RATE_HZ)
    if settings.views_per_scan is not None:  # None: derived from the camera's field of view
        within("--views", settings.views_per_scan, *VIEWS)
    within("the scan overlap", settings.scan_overlap_deg, 0.0, 30.0)
    within("--waypoints-per-region", settings.waypoints_per_region, *WAYPOINTS_PER_REGION)
    if not (math.isfinite(settings.mission_timeout) and settings.mission_timeout > 0):
        raise UserError(
            f"--timeout must be a positive number of seconds, got {settings.mission_timeout:g}"
        )
    budget = settings.model_budget
    if budget is not None and not (math.isfinite(budget) and budget > 0):
        raise UserError(
            f"the model time budget must be a positive number of seconds, got {budget:g}"
        )


def perception_kind(pointer: PointingModel) -> str:
    """ "SIMULATED" or the pointer backend's name, what recordings and topics carry: the one
    place that asks whether perception is simulated."""
    return "SIMULATED" if pointer.simulated else pointer.name


def perception_note(pointer: PointingModel) -> str:
    """How reports name the perception."""
    kind = perception_kind(pointer)
    if kind == "SIMULATED":
        return "SIMULATED perception: the pointer reads the simulator's ground-truth instance masks"
    return kind


def perception_checks(records: Sequence[Any]) -> dict[str, int]:
    """How the pointing and presence calls ended, by outcome (CallRecord.outcome)."""
    counts: dict[str, int] = {}
    for record in records:
        if record.method in ("point", "verify") and record.outcome:
            key = f"{record.method}:{record.outcome}"
            counts[key] = counts.get(key, 0) + 1
    return dict(sorted(counts.items()))


@dataclass(frozen=True, kw_only=True)
class MissionConfig:
    """What every mission is given, in simulation or on a robot; front-ends extend it."""

    instruction: str
    variant: str = "full"
    reasoner: str | None = None  # backend name; None: the models file's, else offline
    pointer: str | None = None  # backend name; None: the models file's, else sim perception
    models: dict[str, Any] = field(default_factory=dict)  # the models file's content
    rate_hz: float = 20.0
    settings: MissionSettings = field(default_factory=MissionSettings)
    seed: int = 0  # waypoints; in simulation also the start pose and sensor noise

    def check(self) -> None:
        """Usable values, one line naming the problem if not: before anything loads or opens."""
        if not self.instruction.strip():
            raise UserError(
                "the instruction is empty: say what you need, e.g. --instruction 'I want a cup of coffee'"
            )
        if self.variant not in VARIANTS:
            raise UserError(
                f"unknown tree variant {self.variant!r}: use one of {', '.join(VARIANTS)}"
            )
        check_run_values(self.rate_hz, self.settings)

    def build_reasoner(self, *, real_time: bool) -> ReasoningModel:
        """`real_time`: a driver will stream commands beside the mission, so everything the
        reasoner would load on its first call is loaded now (`ReasoningModel.prepare`); in
        lock-step simulation it loads when first asked (a bench worker may never ask)."""
        reasoner = build_reasoner(self.reasoner, self.models, shared_embedder)
        if real_time:
            reasoner.prepare()
        return reasoner


@dataclass(frozen=True)
class MissionParts:
    """What a front-end hands the assembly besides its config."""

    base: Base
    camera: Camera
    clock: Clock
    map: MapBundle
    planner: GridPlanner
    reasoner: ReasoningModel
    pointer: PointingModel
    model_latency: float = 0.0
    sim_step: Callable[[float], None] | None = None  # lock-step simulation; None: wall time
    navigation: NavigationProfile = field(default_factory=NavigationProfile)
    robot_radius: float = 0.3
    robot_height: float = 1.2
    base_limits: BaseLimits | None = None  # the profile's: how fast the base follows a command


class PathLength:
    """Distance along the base's own pose estimate (a robot has no ground truth)."""

    def __init__(self, base: Base) -> None:
        self.base = base
        self.metres = 0.0
        self._last: Pose2D | None = None

    def on_tick(self, tick: int) -> None:
        pose = self.base.pose()
        if self._last is not None:
            self.metres += self._last.distance_to(pose)
        self._last = pose


class Mission(abc.ABC):
    """An assembled mission. Front-ends set `config` (checked), `profile`, `place` and
    `start`, then call `_assemble`; `run` ticks the tree to its end and always calls `close`."""

    profile: RobotProfile
    place: str  # the world's name, or the MAPDIR
    start: Pose2D
    simulated: bool
    map: MapBundle

    config: MissionConfig

    def _assemble(self, parts: MissionParts) -> None:
        config = self.config
        self.parts = parts
        self.map = parts.map
        regions = [RegionOption(r.label, r.level, r.polygon, r.room) for r in parts.map.regions]
        inputs = global_inputs(config.variant, regions, parts.map.annotated, parts.map.topdown)
        settings = config.settings
        if inputs.waypoints_per_region is not None:
            settings = dataclasses.replace(
                settings, waypoints_per_region=inputs.waypoints_per_region
            )
        self.models = WorkerPool(name="models", latency=parts.model_latency)
        self.compute = WorkerPool(name="compute")
        base, layer, self.sensing = self._live_navigation(parts)
        self.context = MissionContext(
            base=base,
            camera=parts.camera,
            reasoner=parts.reasoner,
            pointer=parts.pointer,
            models=self.models,
            compute=self.compute,
            clock=parts.clock,
            grid=parts.map.grid,
            planner=parts.planner,
            regions=with_room_parts(inputs.regions),
            global_view=inputs.global_view,
            topdown=parts.map.topdown,
            topdown_frame=parts.map.image_frame,
            settings=settings,
            rng=np.random.default_rng(config.seed),
            layer=layer,
            robot_radius=parts.robot_radius,
            base_limits=parts.base_limits,
        )
        if warning := gap_warning(settings, parts.camera.intrinsics):
            print(f"nava3: warning: {warning}", file=sys.stderr)  # allowed, but said
        py_trees.blackboard.Blackboard.clear()
        self.root = create_nava3_tree(self.context)
        reset_mission_state(config.instruction)
        self._trail = PathLength(parts.base)
        self._internal: list[TickObserver] = [self._trail]  # front-ends may add their own
        if self.sensing is not None:
            self._internal.insert(0, self.sensing)

    def _live_navigation(self, parts: MissionParts):
        """The base the tree sees (localised), the live obstacle layer and the sensing that
        feeds both; a base with its own navigation keeps its own pose and avoidance."""
        navigation = parts.navigation
        if isinstance(parts.base, NavigatingBase) or not navigation.live_sensing:
            return parts.base, None, None
        base = LocalisedBase(parts.base, make_localiser(navigation.localiser, parts.map.grid))
        layer = ObstacleLayer(
            parts.map.grid,
            LayerSettings(decay=navigation.layer_decay, band=(0.08, parts.robot_height)),
        )
        sensing = LiveSensing(
            base=base,
            camera=parts.camera,
            compute=self.compute,
            clock=parts.clock,
            layer=layer,
            period=navigation.sensing_period,
        )
        return base, layer, sensing

    def run(
        self,
        visitors: Sequence[py_trees.visitors.VisitorBase] = (),
        observers: Sequence[TickObserver] = (),
    ) -> MissionReport:
        real_time = self.parts.sim_step is None
        if real_time:
            # Everything loaded so far (models, maps; in a test run, earlier tests' objects)
            # is put out of the collector's reach: a full collection of it stops every
            # thread for up to a second, longer than a driver's feedback watchdog (0.5 s)
            # waits before it calls the base stale. (Freezing moves, it does not collect:
            # a collection now would itself stall the driver's stream.)
            gc.freeze()
        try:
            runner = MissionRunner(
                root=self.root,
                base=self.parts.base,
                clock=self.parts.clock,
                rate_hz=self.config.rate_hz,
                sim_step=self.parts.sim_step,
                workers=(self.models,),
                compute=(self.compute,),
                visitors=list(visitors),
                observers=[*self._internal, *observers],
                abort=lambda: self.context.abort_reason,
                model_budget=self._model_budget(),
            )
            outcome = runner.run()
            self.outcome = outcome
        finally:
            self.models.shutdown()
            self.compute.shutdown()
            self.close()
            if real_time:
                gc.unfreeze()
        return self.report(outcome)

    def _model_budget(self) -> float | None:
        """Simulation bounds the wall time models may hold the sim clock still (lock-step
        only: on wall time the mission timeout bounds them already)."""
        if self.parts.sim_step is None:
            return None
        settings = self.config.settings
        return (
            settings.model_budget if settings.model_budget is not None else settings.mission_timeout
        )

    def navigation_summary(self) -> dict[str, Any] | None:
        """The localiser's state and the live layer's size, for recordings (None: the base
        navigates by itself)."""
        if self.sensing is None:
            return None
        localiser = self.sensing.base.localiser
        correction = localiser.correction
        last = localiser.last
        return {
            "localiser": localiser.name,
            "quality": round(float(localiser.quality), 2),
            "correction": [
                round(correction.x, 3),
                round(correction.y, 3),
                round(correction.yaw, 4),
            ],
            "matches": getattr(localiser, "matches", 0),
            "accepted": getattr(localiser, "accepted", 0),
            # Odometry's learnt angular scale error (depth-scan only).
            "turn_scale_error": round(float(localiser.turn_scale.error), 4)
            if hasattr(localiser, "turn_scale")
            else None,
            "last_match": None
            if last is None
            else {"quality": round(last.quality, 2), "accepted": last.accepted},
            **self.sensing.layer.summary(self.context.clock.now()),
        }

    def sensing_view(self) -> SensingView | None:
        """A new reader of what live sensing sees, for one recording, report or rerun log
        (None: the base navigates by itself)."""
        return None if self.sensing is None else SensingView(self.sensing, self.context.clock)

    @abc.abstractmethod
    def close(self) -> None:
        """Leave the base stopped and the drivers closed (every exit path calls it)."""

    def final_pose(self) -> Pose2D:
        return self.context.base.pose()

    def path_length(self) -> float:
        return self._trail.metres

    def goal_polygon(self, report: MissionReport) -> list[list[float]] | None:
        """The true outline of the goal, for drawing (simulation only)."""
        return None

    def report(self, outcome: RunOutcome) -> MissionReport:
        goal = mission_value("goal")
        target = mission_value("target_position")
        reason = mission_value("failure_reason") if outcome.status != "success" else ""
        return MissionReport(
            success=outcome.status == "success",
            outcome=outcome.status,
            failure_reason="interrupted"
            if outcome.status == "interrupted"
            else (outcome.reason or reason),
            instruction=self.config.instruction,
            world=self.place,
            variant=self.config.variant,
            robot=self.profile.name,
            driver=self.profile.driver,
            simulated=self.simulated,
            target_object=goal.target_object if goal else None,
            query=goal.query if goal else None,
            rationale=goal.rationale if goal else "",
            target_position=[round(float(c), 3) for c in target] if target else None,
            regions_visited=list(mission_value("regions_visited")),
            start=pose_list(self.start),
            final_pose=pose_list(self.final_pose()),
            path_length_m=round(self.path_length(), 3),
            ticks=outcome.ticks,
            tick_p50_ms=round(outcome.tick_ms(0.5), 3),
            tick_p99_ms=round(outcome.tick_ms(0.99), 3),
            tick_max_ms=round(outcome.tick_max_ms, 3),
            wall_time_s=round(outcome.wall_time, 3),
            mission_time_s=round(outcome.mission_time, 2),
            model_calls=len(self.models.records),
            perception=perception_note(self.context.pointer),
            perception_checks=perception_checks(self.models.records),
            candidates=candidate_names(goal) if goal else None,
        )
