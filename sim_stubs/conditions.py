"""Real-world conditions in simulation: odometry error, a stale map, people, imperfect
perception and depth. Format: docs/conditions.md; built-ins in sim_stubs/conditions/.

The robot always gets the map of the nominal world; a condition changes only the world the
simulator renders and collides with, the odometry the base reports and what the simulated
pointer answers. Every random draw comes from the episode's seed.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from nava3_bt.errors import UserError
from nava3_bt.yaml_document import (
    DocumentProblem,
    Section,
    flag,
    items,
    located_problems,
    non_negative,
    number,
    positive,
    read_document,
    text,
)

BUILTIN_PACKAGE = "nava3_bt.sim_stubs"
BUILTIN_DIR = "conditions"
OBSTACLE_KINDS = ("box", "chair", "bag")


class ConditionsError(UserError):
    """A conditions file that cannot be used: names the file, line, key and problem."""


@dataclass(frozen=True)
class Span:
    """A closed range [low, high] a value is drawn from uniformly."""

    low: float
    high: float

    def draw(self, rng) -> float:
        return float(rng.uniform(self.low, self.high)) if self.high > self.low else self.low


@dataclass(frozen=True)
class OdometryCondition:
    linear_scale_sigma: float = 0.0  # per-episode scale error of the wheel odometry
    angular_scale_sigma: float = 0.0
    yaw_rate_noise: float = 0.0  # rad/s standard deviation per step
    slips_per_minute: float = 0.0  # of driving time: wheels slip, odometry counts motion
    slip_distance: Span = Span(0.0, 0.0)  # m of motion odometry counts that did not happen

    @property
    def active(self) -> bool:
        return any(
            (
                self.linear_scale_sigma,
                self.angular_scale_sigma,
                self.yaw_rate_noise,
                self.slips_per_minute,
            )
        )


@dataclass(frozen=True)
class StaleMapCondition:
    obstacles: Span = Span(0, 0)  # unmapped static obstacles on the floor the robot drives
    obstacle_size: Span = Span(0.3, 0.6)  # m, footprint side (a chair's seat, a bag, a box)
    kinds: tuple[str, ...] = OBSTACLE_KINDS
    furniture_shift: float = 0.0  # m, furniture displaced by up to this
    furniture_rotation: float = 0.0  # degrees, and rotated by up to this
    # "FILE:LINE" of `obstacles`, for errors found against a world; not part of the condition.
    source: str = field(default="", compare=False)

    @property
    def active(self) -> bool:
        return self.obstacles.high > 0 or self.furniture_shift > 0 or self.furniture_rotation > 0

    def check_capacity(self, free_area: float, robot_radius: float, world: str) -> None:
        """Each obstacle needs its footprint plus a robot's width to pass it: refuse a count
        the free floor cannot hold."""
        cell = (self.obstacle_size.high + 2.0 * robot_radius) ** 2
        capacity = int(free_area / cell)
        if self.obstacles.low > capacity:
            raise ConditionsError(
                f"{self.source}: stale_map.obstacles: the free floor of {world} ({free_area:.0f} m²)"
                f" holds at most {capacity} obstacles of up to {self.obstacle_size.high:g} m,"
                f" not {self.obstacles.low:g}"
            )


@dataclass(frozen=True)
class PeopleCondition:
    count: int = 0
    speed: Span = Span(0.5, 1.3)  # m/s walking speed, drawn per leg
    pause: Span = Span(0.0, 5.0)  # s standing still at each destination
    radius: float = 0.225  # 0.45 m wide
    height: float = 1.7


@dataclass(frozen=True)
class PerceptionCondition:
    """The simulated pointer's errors (docs/conditions.md has the curve).

    p(detect) = max_detection * area / (area + half_area) / (1 + (distance / half_distance)^2)
    """

    max_detection: float = 1.0
    spatial_max_detection: float = 1.0  # for queries with a spatial qualifier
    half_area: float = 0.0  # pixels at which detection is half its maximum; 0: no falloff
    half_distance: float = 0.0  # m; 0: no falloff
    confusion_rate: float = 0.0  # a detection goes to a similar-named category instead
    confusion_similarity: float = 0.5  # embedding cosine for "similar name"
    false_positive_rate: float = 0.0  # per view without the target: points on something
    pixel_noise: float = 0.0  # px standard deviation added to every point

    @property
    def active(self) -> bool:
        return self != PerceptionCondition()


@dataclass(frozen=True)
class DepthCondition:
    sigma_at_1m: float = 0.002  # today's sim defaults: D435-like noise and dropouts
    dropout: float = 0.01
    flying_pixels: float = 0.0  # fraction of depth-edge pixels given a mixed depth


@dataclass(frozen=True)
class Conditions:
    name: str = "ideal"
    description: str = ""
    odometry: OdometryCondition = field(default_factory=OdometryCondition)
    stale_map: StaleMapCondition = field(default_factory=StaleMapCondition)
    people: PeopleCondition = field(default_factory=PeopleCondition)
    perception: PerceptionCondition = field(default_factory=PerceptionCondition)
    depth: DepthCondition = field(default_factory=DepthCondition)
    contacts_allowed: bool = False  # a contact fails a bench episode unless this is set


IDEAL = Conditions()


def builtin_condition_names() -> list[str]:
    folder = resources.files(BUILTIN_PACKAGE) / BUILTIN_DIR
    return sorted(
        p.name.removesuffix(".yaml") for p in folder.iterdir() if p.name.endswith(".yaml")
    )


def load_conditions(name_or_path: str) -> Conditions:
    """A built-in condition by name (ideal, realistic, harsh, ...) or a YAML file."""
    builtin = resources.files(BUILTIN_PACKAGE) / BUILTIN_DIR / f"{name_or_path}.yaml"
    if builtin.is_file():
        with resources.as_file(builtin) as path:
            return load_conditions_file(path)
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return load_conditions_file(path)
    raise ConditionsError(
        f"unknown conditions {name_or_path!r}: use one of {', '.join(builtin_condition_names())}"
        " or a conditions .yaml file (docs/conditions.md)"
    )


def load_conditions_file(path: Path) -> Conditions:
    data, lines = read_document(path, "conditions file", ConditionsError)
    with located_problems(path, lines, ConditionsError):
        top = Section(data, "")
        conditions = Conditions(
            name=top.get("name", text),
            description=top.get("description", text, ""),
            odometry=_section(top, "odometry", _odometry),
            stale_map=dataclasses.replace(
                _section(top, "stale_map", _stale_map),
                source=f"{path}:{lines.line('stale_map.obstacles') or 1}",
            ),
            people=_section(top, "people", _people),
            perception=_section(top, "perception", _perception),
            depth=_section(top, "depth", _depth),
            contacts_allowed=top.get("contacts_allowed", flag, False),
        )
        top.done()
    return conditions


def _section(top: Section, key: str, read) -> Any:
    section = Section(top.get(key, lambda v, p: v, {}) or {}, top.key_path(key))
    value = read(section)
    section.done()
    return value


def rate(value: Any, path: str) -> float:
    checked = number(value, path)
    if not 0.0 <= checked <= 1.0:
        raise DocumentProblem(path, f"a rate is between 0 and 1, got {value!r}")
    return checked


def span(minimum: float = 0.0):
    """[low, high] with minimum <= low <= high, or one number for both."""

    def convert(value: Any, path: str) -> Span:
        pair = value if isinstance(value, list) else [value, value]
        if len(pair) != 2:
            raise DocumentProblem(path, f"expected [low, high] or one number, got {value!r}")
        low, high = (number(v, f"{path}") for v in pair)
        if low < minimum:
            raise DocumentProblem(path, f"must be >= {minimum:g}, got {low:g}")
        if high < low:
            raise DocumentProblem(path, f"the range is upside down: [{low:g}, {high:g}]")
        return Span(low, high)

    return convert


def count(value: Any, path: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise DocumentProblem(path, f"expected a whole number >= 0, got {value!r}")
    if value > 200:
        raise DocumentProblem(path, f"at most 200, got {value}")
    return value


def _odometry(s: Section) -> OdometryCondition:
    return OdometryCondition(
        linear_scale_sigma=s.get("linear_scale_sigma", non_negative, 0.0),
        angular_scale_sigma=s.get("angular_scale_sigma", non_negative, 0.0),
        yaw_rate_noise=s.get("yaw_rate_noise", non_negative, 0.0),
        slips_per_minute=s.get("slips_per_minute", non_negative, 0.0),
        slip_distance=s.get("slip_distance", span(), Span(0.0, 0.0)),
    )


def _stale_map(s: Section) -> StaleMapCondition:
    obstacles = s.get("obstacles", span(), Span(0, 0))
    if (
        obstacles.high > 200
        or obstacles.low != int(obstacles.low)
        or obstacles.high != int(obstacles.high)
    ):
        raise DocumentProblem(s.key_path("obstacles"), "whole numbers from 0 to 200")
    kinds = tuple(s.get("kinds", items, list(OBSTACLE_KINDS)))
    for i, kind in enumerate(kinds):
        if kind not in OBSTACLE_KINDS:
            raise DocumentProblem(
                f"{s.key_path('kinds')}[{i}]",
                f"expected one of {', '.join(OBSTACLE_KINDS)}, got {kind!r}",
            )
    size = s.get("obstacle_size", span(0.1), Span(0.3, 0.6))
    if size.high > 2.0:
        raise DocumentProblem(s.key_path("obstacle_size"), "at most 2 m")
    return StaleMapCondition(
        obstacles=obstacles,
        obstacle_size=size,
        kinds=kinds or OBSTACLE_KINDS,
        furniture_shift=s.get("furniture_shift", non_negative, 0.0),
        furniture_rotation=s.get("furniture_rotation", non_negative, 0.0),
    )


def _people(s: Section) -> PeopleCondition:
    return PeopleCondition(
        count=s.get("count", count, 0),
        speed=s.get("speed", span(0.05), Span(0.5, 1.3)),
        pause=s.get("pause", span(), Span(0.0, 5.0)),
        radius=s.get("radius", positive, 0.225),
        height=s.get("height", positive, 1.7),
    )


def _perception(s: Section) -> PerceptionCondition:
    return PerceptionCondition(
        max_detection=s.get("max_detection", rate, 1.0),
        spatial_max_detection=s.get("spatial_max_detection", rate, 1.0),
        half_area=s.get("half_area", non_negative, 0.0),
        half_distance=s.get("half_distance", non_negative, 0.0),
        confusion_rate=s.get("confusion_rate", rate, 0.0),
        confusion_similarity=s.get("confusion_similarity", rate, 0.5),
        false_positive_rate=s.get("false_positive_rate", rate, 0.0),
        pixel_noise=s.get("pixel_noise", non_negative, 0.0),
    )


def _depth(s: Section) -> DepthCondition:
    return DepthCondition(
        sigma_at_1m=s.get("sigma_at_1m", non_negative, 0.002),
        dropout=s.get("dropout", rate, 0.01),
        flying_pixels=s.get("flying_pixels", rate, 0.0),
    )
