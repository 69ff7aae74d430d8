"""A whole NavA3 mission in simulation: world, sim robot, offline models, tree, runner, score."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import py_trees
from shapely.geometry import Point

from nava3_bt.blackboard import NAMESPACE, reset_mission_state
from nava3_bt.clock import WallClock
from nava3_bt.drivers.base import Pose2D
from nava3_bt.drivers.robot_profile import RobotProfile, load_profile
from nava3_bt.errors import UserError
from nava3_bt.mapping.map_directory import MapBundle
from nava3_bt.mission_context import MissionContext, MissionSettings
from nava3_bt.models.interfaces import RegionOption
from nava3_bt.models.object_knowledge import lookup
from nava3_bt.models.registry import build_pointer, build_reasoner
from nava3_bt.models.sentence_embeddings import shared_embedder
from nava3_bt.planning import GridPlanner, PlannerSettings
from nava3_bt.runner import MissionRunner, RunOutcome, TickObserver
from nava3_bt.sim_stubs.mission_evaluation import evaluate
from nava3_bt.sim_stubs.peer_robot import PeerRobot
from nava3_bt.sim_stubs.sim_camera import DepthNoise
from nava3_bt.sim_stubs.sim_pointer import SimPointer
from nava3_bt.sim_stubs.simulator import RobotSpec, Simulator
from nava3_bt.sim_stubs.world import World
from nava3_bt.sim_stubs.world_file import load_world
from nava3_bt.sim_stubs.world_map import build_map, labelled_regions
from nava3_bt.trees.nava3_tree import create_nava3_tree
from nava3_bt.trees.variants import VARIANTS, global_inputs
from nava3_bt.workers import WorkerPool

PERCEPTION_NOTE = (
    "SIMULATED perception: the pointer reads the simulator's ground-truth instance masks"
)


@dataclass(frozen=True)
class SimMissionConfig:
    world: str
    instruction: str
    start: Pose2D | None = None
    seed: int = 0
    model_latency: float = 0.0
    variant: str = "full"
    goal: str | None = None  # ground-truth goal instance id, for scoring
    reasoner: str | None = None  # backend name; None: the models file's, else offline
    pointer: str | None = None  # backend name; None: the models file's, else sim perception
    models: dict[str, Any] = field(default_factory=dict)  # the models file's content
    rate_hz: float = 20.0
    settings: MissionSettings = field(default_factory=MissionSettings)
    robot: str = "sim"  # profile name or path; a real driver runs against a protocol peer


@dataclass
class MissionReport:
    success: bool
    navigation_error_m: float | None
    line_of_sight: bool
    target_object: str | None
    target_instance: str | None
    target_instance_source: str
    query: str | None
    regions_visited: list[str]
    path_length_m: float
    ticks: int
    tick_p50_ms: float
    tick_p99_ms: float
    tick_max_ms: float
    wall_time_s: float
    mission_time_s: float
    failure_reason: str
    outcome: str
    instruction: str
    world: str
    variant: str
    start: list[float]
    final_pose: list[float]
    model_calls: int
    rationale: str
    robot: str = "sim"
    driver: str = "sim"
    perception: str = PERCEPTION_NOTE

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def robot_spec(profile: RobotProfile) -> RobotSpec:
    """The simulated robot a profile describes (the profile's limits are its hardware)."""
    return RobotSpec(
        model=profile.kinematics,
        radius=profile.footprint_radius,
        height=profile.height,
        limits=profile.limits,
        mount=profile.camera.mount,
        intrinsics=profile.camera.nominal_intrinsics(),
    )


class SimMission:
    def __init__(
        self, config: SimMissionConfig, prebuilt: tuple[World, MapBundle] | None = None
    ) -> None:
        """`prebuilt`: the world and its map, already loaded (a benchmark worker's cache)."""
        if not config.instruction.strip():
            raise UserError(
                "the instruction is empty: say what you need, e.g. --instruction 'I want a cup of coffee'"
            )
        if config.variant not in VARIANTS:
            raise UserError(
                f"unknown tree variant {config.variant!r}: use one of {', '.join(VARIANTS)}"
            )
        self.config = config
        self.world: World = prebuilt[0] if prebuilt else load_world(config.world)
        if config.goal is not None:
            try:
                self.world.solid(config.goal)
            except KeyError:
                raise UserError(
                    f"goal instance {config.goal!r} is not in world {self.world.name!r}"
                ) from None
        self.profile = load_profile(config.robot)
        self.map = prebuilt[1] if prebuilt else build_map(self.world)
        planner = GridPlanner(
            self.map.grid, PlannerSettings(robot_radius=self.profile.footprint_radius)
        )
        start = config.start or self._sample_start(planner, config.seed)
        if not planner.is_traversable((start.x, start.y)):
            raise UserError(
                f"start pose ({start.x:g}, {start.y:g}) is not free space the robot fits in"
            )
        self.start = start
        self.sim = Simulator(
            self.world,
            start=start,
            robot=robot_spec(self.profile),
            depth_noise=DepthNoise(seed=config.seed),
        )
        regions = [
            RegionOption(r.label, r.level, r.polygon, r.room) for r in labelled_regions(self.world)
        ]
        inputs = global_inputs(config.variant, regions, self.map.annotated, self.map.topdown)
        settings = config.settings
        if inputs.waypoints_per_region is not None:
            settings = dataclasses.replace(
                settings, waypoints_per_region=inputs.waypoints_per_region
            )
        reasoner = build_reasoner(config.reasoner, config.models, shared_embedder)
        pointer = build_pointer(
            config.pointer,
            config.models,
            lambda: SimPointer(
                self.world, self.sim.geometry, seed=config.seed, embedder=shared_embedder()
            ),
        )
        # A real driver needs the sim on wall time and its protocol peer; `run` stops both.
        # They start after the models load: loading holds the interpreter for a while and
        # would starve the driver's command stream.
        self.peer_robot = (
            None
            if self.profile.driver == "sim"
            else PeerRobot(profile=self.profile, sim=self.sim, planner=planner)
        )
        base = self.sim.base if self.peer_robot is None else self.peer_robot.base
        clock = self.sim.clock if self.peer_robot is None else WallClock()
        self.models = WorkerPool(latency=config.model_latency)
        self.compute = WorkerPool()
        self.context = MissionContext(
            base=base,
            camera=self.sim.camera,
            reasoner=reasoner,
            pointer=pointer,
            models=self.models,
            compute=self.compute,
            clock=clock,
            grid=self.map.grid,
            planner=planner,
            regions=inputs.regions,
            global_view=inputs.global_view,
            topdown=self.map.topdown,
            topdown_frame=self.map.image_frame,
            settings=settings,
            rng=np.random.default_rng(config.seed),
        )
        py_trees.blackboard.Blackboard.clear()
        self.root = create_nava3_tree(self.context)
        self.state = reset_mission_state(config.instruction)

    def _sample_start(self, planner: GridPlanner, seed: int) -> Pose2D:
        rng = np.random.default_rng(seed + 7919)
        areas = [s.shape for s in self.world.spawn_areas] or [self.world.footprint]
        for _ in range(2000):
            area = areas[int(rng.integers(len(areas)))]
            x0, y0, x1, y1 = area.bounds
            x, y = float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1))
            if area.contains(Point(x, y)) and planner.is_traversable((x, y)):
                return Pose2D(x, y, float(rng.uniform(-math.pi, math.pi)))
        raise UserError(f"no free start pose found in world {self.world.name!r}")

    def run(
        self,
        visitors: list[py_trees.visitors.VisitorBase] | None = None,
        observers: list[TickObserver] | None = None,
    ) -> MissionReport:
        lock_step = self.peer_robot is None
        runner = MissionRunner(
            root=self.root,
            base=self.context.base,
            clock=self.context.clock,
            rate_hz=self.config.rate_hz,
            sim_step=self.sim.step if lock_step else None,
            workers=(self.models,),
            compute=(self.compute,),
            visitors=visitors or [],
            observers=observers or [],
        )
        try:
            outcome = runner.run()
        finally:
            self.models.shutdown()
            self.compute.shutdown()
            self.close()
        return self._report(outcome)

    def close(self) -> None:
        """Stop the driver, its peer and the wall-time simulator (nothing to do in lock-step)."""
        if self.peer_robot is not None:
            self.peer_robot.close()

    def _report(self, outcome: RunOutcome) -> MissionReport:
        state = py_trees.blackboard.Blackboard.storage
        goal = state.get(f"{NAMESPACE}/goal")
        detection = state.get(f"{NAMESPACE}/detection")
        final = self.sim.base.true_pose()
        target_id, source = self._target_instance(goal, detection, final)
        evaluation = (
            evaluate(self.world, self.sim.geometry, target_id, final, self.sim.robot.mount)
            if target_id
            else None
        )
        succeeded = outcome.status == "success" and evaluation is not None and evaluation.success
        reason = state.get(f"{NAMESPACE}/failure_reason", "") if outcome.status != "success" else ""
        if outcome.status == "success" and not succeeded:
            reason = "the tree finished, but not within 1 m of the goal with line of sight"
        if outcome.status == "interrupted":
            reason = "interrupted"
        return MissionReport(
            success=succeeded,
            navigation_error_m=round(evaluation.navigation_error_m, 3) if evaluation else None,
            line_of_sight=bool(evaluation and evaluation.line_of_sight),
            target_object=goal.target_object if goal else None,
            target_instance=target_id,
            target_instance_source=source,
            query=goal.query if goal else None,
            regions_visited=list(state.get(f"{NAMESPACE}/regions_visited", [])),
            path_length_m=round(self.sim.base.distance_travelled, 3),
            ticks=outcome.ticks,
            tick_p50_ms=round(outcome.tick_ms(0.5), 3),
            tick_p99_ms=round(outcome.tick_ms(0.99), 3),
            tick_max_ms=round(outcome.tick_max_ms, 3),
            wall_time_s=round(outcome.wall_time, 3),
            mission_time_s=round(outcome.mission_time, 2),
            failure_reason=reason,
            outcome=outcome.status,
            instruction=self.config.instruction,
            world=self.world.name,
            variant=self.config.variant,
            start=[
                round(self.start.x, 3),
                round(self.start.y, 3),
                round(math.degrees(self.start.yaw), 1),
            ],
            final_pose=[round(final.x, 3), round(final.y, 3), round(math.degrees(final.yaw), 1)],
            model_calls=len(self.models.records),
            rationale=goal.rationale if goal else "",
            robot=self.profile.name,
            driver=self.profile.driver,
            perception=PERCEPTION_NOTE
            if isinstance(self.context.pointer, SimPointer)
            else self.context.pointer.name,
        )

    def _target_instance(self, goal, detection, final: Pose2D) -> tuple[str | None, str]:
        """The goal the score is measured against, and where it came from."""
        if self.config.goal is not None:
            return self.config.goal, "given (--goal)"
        if detection is not None and detection.view.frame.instance_ids is not None:
            u, v = np.mean(np.asarray(detection.points), axis=0)
            index = int(detection.view.frame.instance_ids[round(v), round(u)])
            instance_id = self.sim.geometry.instance(index).id
            if any(s.id == instance_id for s in self.world.solids):
                return (
                    instance_id,
                    "pointed at (not ground truth: pass --goal to score against one)",
                )
        if goal is not None:
            entry = lookup(goal.target_object)
            matches = [
                s
                for s in self.world.solids
                if (
                    entry.matches_category(s.category)
                    if entry
                    else s.category == goal.target_object
                )
            ]
            if matches:
                nearest = min(
                    matches, key=lambda s: s.footprint().distance(Point(final.x, final.y))
                )
                return nearest.id, "nearest instance of the target category"
        return None, "none"
