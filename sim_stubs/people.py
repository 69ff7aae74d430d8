"""People walking through the simulated building: cylinders that go between random free
points at walking speed, pause, and go on. Walking a leg they do not steer around the
robot; like a person who finds something in the way, one waits while the robot blocks
their next step, and after a moment takes a new leg round it, keeping their personal
space, or to somewhere it does not block; boxed in by it (in a room whose door it stands
in), they step aside, away from it.

SIMULATION: their true positions are for rendering, collisions and scoring only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from nava3_bt.frames import Pose2D
from nava3_bt.mapping.grid import OCCUPIED, OccupancyGrid
from nava3_bt.navigation.grid_planner import GridPlanner, PlannerSettings
from nava3_bt.sim_stubs.conditions import PeopleCondition

WAIT_MARGIN = 0.4  # m: a person stops this short of the robot (personal space), not into it
PATIENCE = 3.0  # s a person waits for the robot before walking somewhere else
# m: boxed in by the robot (in a room whose door it stands in), a person steps aside to a
# free spot within this much of them each way that they can reach round it, 0.5 m beyond
# the space they keep from it, as people make room for each other.
# Without it, every leg they drew led out past the robot; they stood in the door and the
# robot waited for them, for 30 s and more, then gave the room up (mrb-02,
# realistic-navigation).
STEP_ASIDE = 3.0
LEG_TRIES = 5  # random legs over the whole floor tried before a person counts as boxed in
ASIDE_TRIES = 20  # spots near them tried: each a plan, the room's are a few of the floor's


@dataclass
class Person:
    x: float
    y: float
    radius: float
    height: float
    speed: float = 0.0
    path: list[tuple[float, float]] = field(default_factory=list)
    pause_left: float = 0.0
    waited: float = 0.0  # s spent waiting for the robot to get out of the way
    # Where the robot stood when they gave up waiting for it (x, y, m kept from its centre):
    # their next leg goes round it. Without it, one in a door the robot stood before picked
    # new legs at random, nearly all out through the door past the robot, and the two
    # waited for each other for 40 s (mra-06, realistic-navigation).
    round_robot: tuple[float, float, float] | None = None


class Crowd:
    """`count` people on the free floor of the true world, stepped with the simulator."""

    def __init__(
        self,
        *,
        planner_grid,
        condition: PeopleCondition,
        rng: np.random.Generator,
        keep_away: tuple[float, float, float] | None = None,
    ) -> None:
        """`planner_grid`: the true world's occupancy grid; `keep_away`: (x, y, radius) where
        nobody starts (the robot's start)."""
        self.condition = condition
        self.rng = rng
        self.planner = GridPlanner(planner_grid, PlannerSettings(robot_radius=condition.radius))
        self.people: list[Person] = []
        for _ in range(condition.count):
            point = self._free_point(keep_away)
            if point is None:
                break
            self.people.append(Person(*point, radius=condition.radius, height=condition.height))

    def circles(self) -> list[tuple[float, float, float]]:
        return [(p.x, p.y, p.radius) for p in self.people]

    def step(self, dt: float, robot: Pose2D, robot_radius: float) -> bool:
        """Walk everyone by dt; True when a person is touching the robot (a contact)."""
        touching = False
        for person in self.people:
            if person.pause_left > 0.0:
                person.pause_left -= dt
                continue
            if not person.path:
                self._new_leg(person)
                continue
            tx, ty = person.path[0]
            distance = math.hypot(tx - person.x, ty - person.y)
            stride = person.speed * dt
            if distance <= stride:
                nx, ny = tx, ty
                person.path.pop(0)
                if not person.path:
                    person.pause_left = self.condition.pause.draw(self.rng)
            else:
                nx = person.x + (tx - person.x) * stride / distance
                ny = person.y + (ty - person.y) * stride / distance
            gap = math.hypot(nx - robot.x, ny - robot.y) - person.radius - robot_radius
            if gap < WAIT_MARGIN and gap < self._gap(person, robot, robot_radius):
                # The robot is in the way: wait for it to move; a person does not wait for
                # ever (a robot waiting for them would never go on), they walk elsewhere.
                person.waited += dt
                if person.waited >= PATIENCE:
                    person.waited, person.path = 0.0, []
                    person.round_robot = (robot.x, robot.y, robot_radius + WAIT_MARGIN)
                continue
            person.waited = 0.0
            person.x, person.y = nx, ny
        for person in self.people:
            touching |= self._gap(person, robot, robot_radius) <= 0.0
        return touching

    @staticmethod
    def _gap(person: Person, robot: Pose2D, robot_radius: float) -> float:
        return math.hypot(person.x - robot.x, person.y - robot.y) - person.radius - robot_radius

    def _new_leg(self, person: Person) -> None:
        planner = self.planner if person.round_robot is None else self._round(person.round_robot)
        for _ in range(LEG_TRIES):
            goal = self._free_point(None)
            if goal is None:
                return
            if self._walk(person, planner, goal):
                return
        if person.round_robot is not None:
            away = person.round_robot  # away from the robot, not just beside it
            for _ in range(ASIDE_TRIES):
                goal = self._free_point(away, near=(person.x, person.y, STEP_ASIDE))
                if goal is None:  # no free floor there away from it
                    break
                if self._walk(person, planner, goal):
                    return
        # Boxed in for now: try again in a second, round the robot only if they wait for it
        # again (it may have moved on).
        person.round_robot = None
        person.pause_left = 1.0

    def _walk(self, person: Person, planner: GridPlanner, goal: tuple[float, float]) -> bool:
        """Set the person off to `goal` along `planner`'s path, if it has one."""
        path = planner.plan((person.x, person.y), goal)
        if not path or len(path) < 2:
            return False
        person.path = [tuple(p) for p in path[1:]]
        person.speed = self.condition.speed.draw(self.rng)
        person.round_robot = None
        return True

    def _round(self, disc: tuple[float, float, float]) -> GridPlanner:
        """A planner on the floor with the disc (x, y, radius) blocked."""
        grid = self.planner.grid
        x, y, radius = disc
        xs, ys = grid.frame.cell_centers()
        data = grid.data.copy()
        data[np.hypot(xs - x, ys - y) <= radius] = OCCUPIED
        return GridPlanner(OccupancyGrid(data=data, frame=grid.frame), self.planner.settings)

    def _free_point(
        self,
        keep_away: tuple[float, float, float] | None,
        near: tuple[float, float, float] | None = None,
    ) -> tuple[float, float] | None:
        """A random traversable point, away from `keep_away` and within the square round
        `near` (x, y, half side) where given."""
        frame = self.planner.grid.frame
        x0, y0, x1, y1 = frame.bounds
        if near is not None:
            nx, ny, half = near
            x0, y0, x1, y1 = (
                max(x0, nx - half),
                max(y0, ny - half),
                min(x1, nx + half),
                min(y1, ny + half),
            )
        for _ in range(500):
            x, y = float(self.rng.uniform(x0, x1)), float(self.rng.uniform(y0, y1))
            if not self.planner.is_traversable((x, y)):
                continue
            if keep_away is not None:
                kx, ky, kr = keep_away
                if math.hypot(x - kx, y - ky) < kr + self.condition.radius + 0.5:
                    continue
            return (x, y)
        return None
