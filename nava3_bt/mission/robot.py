"""The robot front-end: a MAPDIR for the global view and the planner, the robot profile's
base and camera drivers, model backends from the models file, wall-clock ticks.

Everything that can be wrong (profile, map, regions, models, instruction, run values) is
checked before a driver opens, so a mistake never moves the robot; from the first driver
opened on, every way out closes the drivers. There is no ground truth on a robot: the report
says what the tree did, not whether it was right.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from nava3_bt.clock import WallClock
from nava3_bt.drivers.base import Base
from nava3_bt.drivers.camera import Camera
from nava3_bt.drivers.registry import open_base, open_camera
from nava3_bt.drivers.robot_profile import load_profile
from nava3_bt.errors import UserError
from nava3_bt.mapping.map_directory import read_map_directory
from nava3_bt.mission.assembly import Mission, MissionConfig, MissionParts
from nava3_bt.models.interfaces import PointingModel
from nava3_bt.models.registry import build_pointer
from nava3_bt.navigation.grid_planner import GridPlanner, PlannerSettings


@dataclass(frozen=True, kw_only=True)
class RobotMissionConfig(MissionConfig):
    map_dir: Path
    robot: str


class RobotMission(Mission):
    """`base`, `camera` and `pointer` may be given (integrations, tests); by default the
    profile's drivers open and the models file's pointer is used."""

    simulated = False

    def __init__(
        self,
        config: RobotMissionConfig,
        *,
        base: Base | None = None,
        camera: Camera | None = None,
        pointer: PointingModel | None = None,
    ) -> None:
        config.check()
        self.config = config
        self.place = str(config.map_dir)
        self.profile = load_profile(config.robot)
        if self.profile.driver == "sim" and base is None:
            raise UserError(
                "--map runs a real robot: pick a profile with a real driver (see `nava3 robots`)"
            )
        bundle = read_map_directory(config.map_dir)
        if not bundle.regions and config.variant != "no-map":
            raise UserError(
                f"{config.map_dir} has no regions: the global policy needs labelled rooms (nava3 map build"
                " --regions ...), or run --variant no-map"
            )

        def no_sim_pointer() -> PointingModel:
            raise UserError(
                "the sim pointer needs the simulator; on a robot configure a Pointing-VLM in --models"
                " (pointer: {backend: openai|transformers, ...}, docs/models.md)"
            )

        # The pointer first: it is quick to refuse, the reasoner may load a model first.
        pointer = pointer or build_pointer(config.pointer, config.models, no_sim_pointer)
        reasoner = config.build_reasoner(real_time=True)
        planner = GridPlanner(
            bundle.grid, PlannerSettings(robot_radius=self.profile.footprint_radius)
        )
        # Everything is checked: only now do the drivers open, and from here on every way
        # out closes them.
        self.base: Base | None = None
        self.camera: Camera | None = None
        try:
            self.base = base or _opened(lambda: open_base(self.profile), self.profile.driver)
            self.camera = camera or _opened(
                lambda: open_camera(self.profile), self.profile.camera.driver
            )
            self.start = self.base.pose()
            self._assemble(
                MissionParts(
                    base=self.base,
                    camera=self.camera,
                    clock=WallClock(),
                    map=bundle,
                    planner=planner,
                    reasoner=reasoner,
                    pointer=pointer,
                    navigation=self.profile.navigation,
                    robot_radius=self.profile.footprint_radius,
                    robot_height=self.profile.height,
                    base_limits=self.profile.limits,
                )
            )
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        for driver in (self.base, self.camera):
            if driver is not None:
                driver.close()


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
