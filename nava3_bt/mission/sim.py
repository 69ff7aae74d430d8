"""The simulated front-end: a world, the sim robot (or a real driver against its protocol
peer), the world's map, offline models by default, and scoring against the ground truth."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from shapely.geometry import Point

from nava3_bt.blackboard import mission_value
from nava3_bt.clock import WallClock
from nava3_bt.drivers.robot_profile import RobotProfile, load_profile
from nava3_bt.errors import UserError
from nava3_bt.frames import Pose2D
from nava3_bt.mapping.map_directory import MapBundle
from nava3_bt.mission.assembly import Mission, MissionConfig, MissionParts
from nava3_bt.mission.report import MissionReport
from nava3_bt.mission.runner import RunOutcome
from nava3_bt.models.object_knowledge import lookup
from nava3_bt.models.registry import build_pointer
from nava3_bt.models.sentence_embeddings import shared_embedder
from nava3_bt.navigation.grid_planner import GridPlanner, PlannerSettings
from nava3_bt.sim_stubs.mission_evaluation import evaluate
from nava3_bt.sim_stubs.peer_robot import PeerRobot
from nava3_bt.sim_stubs.sim_camera import DepthNoise
from nava3_bt.sim_stubs.sim_pointer import SimPointer
from nava3_bt.sim_stubs.simulator import RobotSpec, Simulator
from nava3_bt.sim_stubs.world import World
from nava3_bt.sim_stubs.world_file import load_world
from nava3_bt.sim_stubs.world_map import build_map


@dataclass(frozen=True, kw_only=True)
class SimMissionConfig(MissionConfig):
    world: str
    start: Pose2D | None = None
    model_latency: float = 0.0
    goal: str | None = None  # ground-truth goal instance id, for scoring
    robot: str = "sim"  # profile name or path; a real driver runs against a protocol peer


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


class SimMission(Mission):
    simulated = True

    def __init__(
        self, config: SimMissionConfig, prebuilt: tuple[World, MapBundle] | None = None
    ) -> None:
        """`prebuilt`: the world and its map, already loaded (a benchmark worker's cache)."""
        config.check()
        if config.model_latency < 0 or not math.isfinite(config.model_latency):
            raise UserError("--model-latency must be a non-negative number of seconds")
        self.config = config
        self.world: World = prebuilt[0] if prebuilt else load_world(config.world)
        self.place = self.world.name
        if config.goal is not None:
            try:
                self.world.solid(config.goal)
            except KeyError:
                raise UserError(
                    f"goal instance {config.goal!r} is not in world {self.world.name!r}"
                ) from None
        self.profile = load_profile(config.robot)
        world_map = prebuilt[1] if prebuilt else build_map(self.world)
        planner = GridPlanner(
            world_map.grid, PlannerSettings(robot_radius=self.profile.footprint_radius)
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
        reasoner = config.build_reasoner()
        pointer = build_pointer(
            config.pointer,
            config.models,
            lambda: SimPointer(
                self.sim.geometry,
                robot_regions=world_map.regions,
                seed=config.seed,
                embedder=shared_embedder(),
            ),
        )
        # A real driver needs the sim on wall time and its protocol peer; `close` stops both.
        # They start after the models load: loading holds the interpreter for a while and
        # would starve the driver's command stream.
        self.peer_robot = (
            None
            if self.profile.driver == "sim"
            else PeerRobot(profile=self.profile, sim=self.sim, planner=planner)
        )
        lock_step = self.peer_robot is None
        try:
            self._assemble(
                MissionParts(
                    base=self.sim.base if lock_step else self.peer_robot.base,
                    camera=self.sim.camera,
                    clock=self.sim.clock if lock_step else WallClock(),
                    map=world_map,
                    planner=planner,
                    reasoner=reasoner,
                    pointer=pointer,
                    model_latency=config.model_latency,
                    sim_step=self.sim.step if lock_step else None,
                )
            )
        except BaseException:
            self.close()
            raise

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

    def close(self) -> None:
        """Stop the driver, its peer and the wall-time simulator (nothing to do in lock-step)."""
        if self.peer_robot is not None:
            self.peer_robot.close()

    def final_pose(self) -> Pose2D:
        return self.sim.base.true_pose()

    def path_length(self) -> float:
        return self.sim.base.distance_travelled

    def goal_polygon(self, report: MissionReport) -> list[list[float]] | None:
        if not report.target_instance:
            return None
        try:
            outline = self.world.solid(report.target_instance).footprint().exterior.coords
        except KeyError:
            return None
        return [list(p) for p in outline]

    def report(self, outcome: RunOutcome) -> MissionReport:
        """The common report, scored against the ground truth."""
        report = super().report(outcome)
        final = self.final_pose()
        target_id, source = self._target_instance(final)
        evaluation = (
            evaluate(self.world, self.sim.geometry, target_id, final, self.sim.robot.mount)
            if target_id
            else None
        )
        report.success = (
            outcome.status == "success" and evaluation is not None and evaluation.success
        )
        if outcome.status == "success" and not report.success:
            report.failure_reason = (
                "the tree finished, but not within 1 m of the goal with line of sight"
            )
        report.navigation_error_m = round(evaluation.navigation_error_m, 3) if evaluation else None
        report.line_of_sight = bool(evaluation and evaluation.line_of_sight)
        report.target_instance = target_id
        report.target_instance_source = source
        return report

    def _target_instance(self, final: Pose2D) -> tuple[str | None, str]:
        """The goal the score is measured against, and where it came from."""
        if self.config.goal is not None:
            return self.config.goal, "given (--goal)"
        goal, detection = mission_value("goal"), mission_value("detection")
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
