"""The simulated front-end: a world, the sim robot (or a real driver against its protocol
peer), the world's map, offline models by default, and scoring against the ground truth."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from shapely.geometry import Point

from nava3_bt.blackboard import mission_value
from nava3_bt.clock import WallClock
from nava3_bt.drivers.robot_profile import NavigationProfile, RobotProfile, load_profile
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
from nava3_bt.sim_stubs.conditions import IDEAL, Conditions
from nava3_bt.sim_stubs.kinematic_base import OdometryDrift
from nava3_bt.sim_stubs.mission_evaluation import evaluate
from nava3_bt.sim_stubs.peer_robot import PeerRobot
from nava3_bt.sim_stubs.people import Crowd
from nava3_bt.sim_stubs.sim_camera import DepthNoise
from nava3_bt.sim_stubs.sim_pointer import SimPointer
from nava3_bt.sim_stubs.simulator import RobotSpec, Simulator
from nava3_bt.sim_stubs.stale_map import stale_world
from nava3_bt.sim_stubs.world import World
from nava3_bt.sim_stubs.world_file import load_world
from nava3_bt.sim_stubs.world_map import build_map

# Random streams of an episode's conditions, apart from each other and from the mission's.
STALE_MAP_STREAM, PEOPLE_STREAM, ODOMETRY_STREAM = 1301, 1302, 1303


@dataclass(frozen=True, kw_only=True)
class SimMissionConfig(MissionConfig):
    world: str
    start: Pose2D | None = None
    model_latency: float = 0.0
    goal: str | None = None  # ground-truth goal instance id, for scoring
    robot: str = "sim"  # profile name or path; a real driver runs against a protocol peer
    conditions: Conditions = IDEAL  # the real world's imperfections (docs/conditions.md)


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


class PoseError:
    """The robot's own pose estimate against the simulator's truth, every tick."""

    def __init__(self, estimate, truth) -> None:
        self.estimate, self.truth = estimate, truth
        self.metres: list[float] = []

    def on_tick(self, tick: int) -> None:
        self.metres.append(self.estimate().distance_to(self.truth()))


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
        # The robot keeps the map of the nominal world; the simulator gets today's world.
        self.nominal_world = self.world
        self.stale = None
        self.sim = self._simulator(config, world_map, start)
        self.world = self.sim.world
        # A real driver streams commands beside the mission on wall time, against its
        # protocol peer; the sim driver ticks in lock-step with the simulator.
        lock_step = self.profile.driver == "sim"
        reasoner = config.build_reasoner(real_time=not lock_step)
        pointer = build_pointer(
            config.pointer,
            config.models,
            lambda: SimPointer(
                self.sim.geometry,
                robot_regions=world_map.regions,
                seed=config.seed,
                embedder=shared_embedder(),
                perception=config.conditions.perception,
            ),
        )
        # The peer (the sim on wall time; `close` stops it) starts after the models load:
        # loading holds the interpreter for a while and would starve the command stream.
        self.peer_robot = (
            None if lock_step else PeerRobot(profile=self.profile, sim=self.sim, planner=planner)
        )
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
                    navigation=self._navigation(config),
                    robot_radius=self.profile.footprint_radius,
                    robot_height=self.profile.height,
                    base_limits=self.profile.limits,
                )
            )
        except BaseException:
            self.close()
            raise
        # The estimate the executive acts on (the base's; a localiser's once there is one).
        self._pose_error = PoseError(self.context.base.pose, self.sim.base.true_pose)
        self._internal.append(self._pose_error)

    def _simulator(self, config: SimMissionConfig, world_map: MapBundle, start: Pose2D):
        """The simulated robot in the world as the conditions make it; every draw from the
        episode seed (each kind of draw its own stream, so one never shifts another)."""
        conditions, seed = config.conditions, config.seed
        radius = self.profile.footprint_radius
        world, people_grid = self.world, world_map.grid
        if conditions.stale_map.active:
            self.stale = stale_world(
                world,
                conditions.stale_map,
                np.random.default_rng([seed, STALE_MAP_STREAM]),
                grid=world_map.grid,
                start=start,
                goal=config.goal,
                robot_radius=radius,
            )
            world, people_grid = self.stale.world, self.stale.grid
        crowd = (
            Crowd(
                planner_grid=people_grid,
                condition=conditions.people,
                rng=np.random.default_rng([seed, PEOPLE_STREAM]),
                keep_away=(start.x, start.y, radius),
            )
            if conditions.people.count
            else None
        )
        odometry = conditions.odometry
        drift = (
            OdometryDrift(
                linear_scale_sigma=odometry.linear_scale_sigma,
                angular_scale_sigma=odometry.angular_scale_sigma,
                yaw_rate_noise=odometry.yaw_rate_noise,
                seed=int(np.random.default_rng([seed, ODOMETRY_STREAM]).integers(2**31)),
                slips_per_minute=odometry.slips_per_minute,
                slip_distance=(odometry.slip_distance.low, odometry.slip_distance.high),
            )
            if odometry.active
            else None
        )
        depth = conditions.depth
        return Simulator(
            world,
            start=start,
            robot=robot_spec(self.profile),
            depth_noise=DepthNoise(
                sigma_at_1m=depth.sigma_at_1m,
                dropout=depth.dropout,
                flying_pixels=depth.flying_pixels,
                seed=seed,
            ),
            drift=drift,
            crowd=crowd,
        )

    def _navigation(self, config: SimMissionConfig) -> NavigationProfile:
        """The profile's, except that exact odometry (no odometry condition) needs no
        correction: the sim then localises by odometry, as the ideal world has always done."""
        navigation = self.profile.navigation
        if not config.conditions.odometry.active and navigation.localiser == "depth-scan":
            return dataclasses.replace(navigation, localiser="odometry")
        return navigation

    def _sample_start(self, planner: GridPlanner, seed: int) -> Pose2D:
        rng = np.random.default_rng(seed + 7919)
        areas = [s.shape for s in self.world.spawn_areas] or [self.world.footprint]
        for _ in range(2000):
            area = areas[int(rng.integers(len(areas)))]
            x0, y0, x1, y1 = area.bounds
            x, y = float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1))
            if area.contains(Point(x, y)) and planner.in_open_floor((x, y)):
                return Pose2D(x, y, float(rng.uniform(-math.pi, math.pi)))
        raise UserError(f"no free start pose found in world {self.world.name!r}")

    def close(self) -> None:
        """Stop the driver, its peer and the wall-time simulator (nothing to do in lock-step)."""
        if self.peer_robot is not None:
            self.peer_robot.close()

    def final_pose(self) -> Pose2D:
        return self.sim.base.true_pose()

    def truth(self) -> dict[str, Any]:
        """What only the simulator knows, for recordings: never given to the executive."""
        true = self.sim.base.true_pose()
        people = self.sim.crowd.people if self.sim.crowd is not None else []
        return {
            "pose": [round(true.x, 3), round(true.y, 3), round(true.yaw, 3)],
            "people": [[round(p.x, 2), round(p.y, 2)] for p in people],
            "contacts": self.sim.base.contacts,
        }

    def scene_changes(self) -> dict[str, Any]:
        """Where today's world differs from the robot's map: for the recording's header."""
        if self.stale is None:
            return {"unmapped": [], "moved": []}

        def outline(solid) -> list[list[float]]:
            return [[round(x, 3), round(y, 3)] for x, y in solid.footprint().exterior.coords]

        return {
            "unmapped": [outline(s) for s in self.stale.unmapped],
            "moved": [outline(self.world.solid(i)) for i in self.stale.moved],
        }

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
        report.conditions = self.config.conditions.name
        report.contacts = self.sim.base.contacts
        errors = self._pose_error.metres
        if errors:
            report.pose_error_mean_m = round(float(np.mean(errors)), 3)
            report.pose_error_p95_m = round(float(np.quantile(errors, 0.95)), 3)
            report.pose_error_final_m = round(errors[-1], 3)
        if report.contacts and not self.config.conditions.contacts_allowed:
            # A real base has no bumper: a touch is a collision, whatever came after it.
            report.success = False
            report.failure_reason = f"collision ({report.contacts} contacts)"
        return report

    def _target_instance(self, final: Pose2D) -> tuple[str | None, str]:
        """The goal the score is measured against, and where it came from."""
        if self.config.goal is not None:
            return self.config.goal, "given (--goal)"
        # Not the instance pointed at: a pointer answering anywhere would then "succeed" on
        # whatever it hit. The nearest instance of the target's category is the fair goal.
        goal = mission_value("goal")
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
                return (
                    nearest.id,
                    "nearest instance of the target's category (no --goal given)",
                )
        return None, "none"
