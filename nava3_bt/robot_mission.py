"""A mission on a real robot: a MAPDIR for the global view and the planner, the robot
profile's base and camera drivers, model backends from the models file, wall-clock ticks.

Everything that can be wrong (profile, map, regions, models, instruction) is checked before
a driver opens, so a mistake never moves the robot. There is no ground truth on a robot:
the report says what the tree did, not whether it was right.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import py_trees

from nava3_bt.blackboard import NAMESPACE, reset_mission_state
from nava3_bt.clock import WallClock
from nava3_bt.drivers.base import Base
from nava3_bt.drivers.camera import Camera
from nava3_bt.drivers.registry import open_base, open_camera
from nava3_bt.drivers.robot_profile import load_profile
from nava3_bt.errors import MapError, UserError
from nava3_bt.mapping.grid import GridFrame
from nava3_bt.mapping.map_directory import read_map_directory
from nava3_bt.mapping.regions_file import load_regions
from nava3_bt.mission_context import MissionContext, MissionSettings
from nava3_bt.models.interfaces import PointingModel, RegionOption
from nava3_bt.models.registry import build_pointer, build_reasoner
from nava3_bt.models.sentence_embeddings import shared_embedder
from nava3_bt.planning import GridPlanner, PlannerSettings
from nava3_bt.runner import MissionRunner, TickObserver
from nava3_bt.trees.nava3_tree import create_nava3_tree
from nava3_bt.trees.variants import global_inputs
from nava3_bt.workers import WorkerPool


@dataclass(frozen=True)
class RobotMissionConfig:
    map_dir: Path
    robot: str
    instruction: str
    variant: str = "full"
    reasoner: str | None = None
    pointer: str | None = None
    models: dict[str, Any] = field(default_factory=dict)
    rate_hz: float = 20.0
    settings: MissionSettings = field(default_factory=MissionSettings)


@dataclass(frozen=True)
class MapLayers:
    grid: Any
    annotated: np.ndarray
    topdown: np.ndarray
    image_frame: GridFrame
    regions: list[RegionOption]


def load_map_layers(map_dir: Path) -> MapLayers:
    grid, meta = read_map_directory(map_dir)
    ours = meta.get("nava3", {})
    images = {}
    for layer in ("annotated", "topdown"):
        path = map_dir / ours.get(layer, f"{layer}.png")
        image = cv2.imread(str(path))
        if image is None:
            raise MapError(f"{map_dir}: cannot read {path.name}")
        images[layer] = cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
    origin = ours.get("image_origin", meta["origin"][:2])
    height, width = images["annotated"].shape[:2]
    frame = GridFrame(
        float(origin[0]),
        float(origin[1]),
        float(ours.get("image_resolution", meta["resolution"])),
        width,
        height,
    )
    regions_path = map_dir / ours.get("regions", "regions.yaml")
    labelled = (
        load_regions(regions_path) if regions_path.exists() and _has_rooms(regions_path) else []
    )
    regions = [RegionOption(r.label, r.level, r.polygon, r.room) for r in labelled]
    return MapLayers(grid, images["annotated"], images["topdown"], frame, regions)


def _has_rooms(path: Path) -> bool:
    import yaml

    data = yaml.safe_load(path.read_text()) or {}
    return bool(data.get("rooms"))


class RobotMission:
    """`base`, `camera` and `pointer` may be given (integrations, tests); by default the
    profile's drivers open and the models file's pointer is used."""

    def __init__(
        self,
        config: RobotMissionConfig,
        *,
        base: Base | None = None,
        camera: Camera | None = None,
        pointer: PointingModel | None = None,
    ) -> None:
        if not config.instruction.strip():
            raise UserError("the instruction is empty: say what you need")
        self.config = config
        self.profile = load_profile(config.robot)
        if self.profile.driver == "sim" and base is None:
            raise UserError(
                "--map runs a real robot: pick a profile with a real driver (see `nava3 robots`)"
            )
        self.layers = load_map_layers(config.map_dir)
        if not self.layers.regions and config.variant != "no-map":
            raise UserError(
                f"{config.map_dir} has no regions: the global policy needs labelled rooms (nava3 map build"
                " --regions ...), or run --variant no-map"
            )
        reasoner = build_reasoner(config.reasoner, config.models, shared_embedder)

        def no_sim_pointer() -> PointingModel:
            raise UserError(
                "the sim pointer needs the simulator; on a robot configure a Pointing-VLM in --models"
                " (pointer: {backend: openai|transformers, ...}, docs/models.md)"
            )

        self.pointer = pointer or build_pointer(config.pointer, config.models, no_sim_pointer)
        inputs = global_inputs(
            config.variant, self.layers.regions, self.layers.annotated, self.layers.topdown
        )
        planner = GridPlanner(
            self.layers.grid, PlannerSettings(robot_radius=self.profile.footprint_radius)
        )
        # Everything is checked: only now do the drivers open.
        self.base = base or _opened(lambda: open_base(self.profile), self.profile.driver)
        try:
            self.camera = camera or _opened(
                lambda: open_camera(self.profile), self.profile.camera.driver
            )
        except BaseException:
            self.base.close()
            raise
        self.models = WorkerPool()
        self.compute = WorkerPool()
        self.clock = WallClock()
        self.context = MissionContext(
            base=self.base,
            camera=self.camera,
            reasoner=reasoner,
            pointer=self.pointer,
            models=self.models,
            compute=self.compute,
            clock=self.clock,
            grid=self.layers.grid,
            planner=planner,
            regions=inputs.regions,
            global_view=inputs.global_view,
            topdown=self.layers.topdown,
            topdown_frame=self.layers.image_frame,
            settings=config.settings,
        )
        py_trees.blackboard.Blackboard.clear()
        self.root = create_nava3_tree(self.context)
        reset_mission_state(config.instruction)

    def run(self, observers: list[TickObserver] | None = None) -> dict[str, Any]:
        runner = MissionRunner(
            root=self.root,
            base=self.base,
            clock=self.clock,
            rate_hz=self.config.rate_hz,
            workers=(self.models,),
            compute=(self.compute,),
            observers=observers or [],
        )
        try:
            outcome = runner.run()
        finally:
            self.models.shutdown()
            self.compute.shutdown()
            self.base.close()
            self.camera.close()
        state = py_trees.blackboard.Blackboard.storage
        goal = state.get(f"{NAMESPACE}/goal")
        pose = self.base.pose()
        return {
            "outcome": outcome.status,
            "instruction": self.config.instruction,
            "robot": self.profile.name,
            "target_object": goal.target_object if goal else None,
            "target_position": state.get(f"{NAMESPACE}/target_position"),
            "regions_visited": list(state.get(f"{NAMESPACE}/regions_visited", [])),
            "failure_reason": state.get(f"{NAMESPACE}/failure_reason", "")
            if outcome.status != "success"
            else "",
            "final_pose": [round(pose.x, 3), round(pose.y, 3), round(math.degrees(pose.yaw), 1)],
            "ticks": outcome.ticks,
            "wall_time_s": round(outcome.wall_time, 2),
            "perception": self.pointer.name,
        }


def _opened(open_driver, driver: str):
    """Open a driver; a missing device or adapter is one line, not a traceback."""
    try:
        return open_driver()
    except UserError:
        raise
    except Exception as error:  # python-can, DDS, librealsense each raise their own kinds
        raise UserError(
            f"cannot open the {driver} driver: {type(error).__name__}: {error}"
        ) from None
