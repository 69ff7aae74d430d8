"""The two model seams of NavA3 and the values they exchange with the tree."""

from __future__ import annotations

import abc
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from nava3_bt.drivers.camera import RGBDFrame

if TYPE_CHECKING:
    from nava3_bt.models.prompts import Prompts


@dataclass(frozen=True)
class RegionOption:
    """A region the global policy may choose: its label, level and polygon in the map frame."""

    label: str
    level: str  # "room" | "region"
    polygon: tuple[tuple[float, float], ...]
    room: str = ""  # for regions: the room they belong to


@dataclass(frozen=True)
class GoalInference:
    """What the Reasoning-VLM concluded from the instruction and the global view."""

    target_object: str
    query: str  # what to ask the Pointing-VLM, with the instruction's spatial qualifiers
    ranked_regions: tuple[str, ...]
    rationale: str
    raw_reply: str = ""
    # How sure the reasoner is of target_object, 0-1 (the offline reasoner: its softmax
    # probability); below about 0.5 a caller may ask for, or try, the alternatives.
    confidence: float = 1.0
    # Alternative targets, best first, as (object name, probability); the first is
    # target_object. Empty when the backend gives no alternatives.
    candidates: tuple[tuple[str, float], ...] = ()
    # The region the instruction puts the target in ("the cup on the window side of the
    # workstation"; models/named_place.py), "" for anywhere: detections outside it are not
    # the target. Set by ReasonGoal from the instruction and the map, whatever the backend.
    within: str = ""


@dataclass(frozen=True)
class ExplorationRecord:
    """One waypoint explored: where, in which region, and what happened there."""

    region: str
    waypoint: tuple[float, float]
    outcome: str  # "not seen", "path blocked", ...


@dataclass(frozen=True)
class LocalView:
    """The local top-down map around the robot (no annotations) and its pixel geometry."""

    image: np.ndarray  # RGB, north-up
    origin: tuple[float, float]  # world x, y of the image's lower-left corner
    resolution: float  # m per pixel
    robot: tuple[float, float]
    visited: tuple[tuple[float, float], ...] = field(default_factory=tuple)
    region_polygon: tuple[tuple[float, float], ...] = field(default_factory=tuple)

    def to_pixel(self, x: float, y: float) -> tuple[float, float]:
        col = (x - self.origin[0]) / self.resolution
        row = self.image.shape[0] - (y - self.origin[1]) / self.resolution
        return col, row

    def to_world(self, col: float, row: float) -> tuple[float, float]:
        return (
            self.origin[0] + col * self.resolution,
            self.origin[1] + (self.image.shape[0] - row) * self.resolution,
        )


@dataclass(frozen=True)
class Decision:
    """Continue exploring the current region, or switch to the next one."""

    action: str  # "continue" | "switch"
    rationale: str


class ReasoningModel(abc.ABC):
    """The Reasoning-VLM: global goal inference and the local continue/switch decision."""

    name: str = "reasoner"
    section: ClassVar[str] = "reasoner"  # its section of the models file
    OPTIONS: ClassVar[type | None] = None  # the dataclass its section's options fill

    @classmethod
    def from_config(
        cls, options: dict[str, Any], *, prompts: Prompts, embedder_factory: Callable[[], Any]
    ) -> ReasoningModel:
        """This backend built from its models-file section (`options`, checked)."""
        raise NotImplementedError(f"{cls.__name__} is not configured from a models file")

    def prepare(self) -> None:  # noqa: B027 (an optional hook: most backends load nothing)
        """Load now what the first call would load. Called before any driver opens: loading
        holds the interpreter in long stretches and would starve a driver's command stream."""

    @abc.abstractmethod
    def infer_goal(
        self, instruction: str, regions: list[RegionOption], global_view: np.ndarray | None
    ) -> GoalInference:
        """Target object, pointing query and regions ranked by how likely they hold it."""

    @abc.abstractmethod
    def decide(
        self,
        goal: GoalInference,
        region: str,
        history: list[ExplorationRecord],
        local_view: LocalView | None,
        waypoints_left: int,
    ) -> Decision:
        """After a scan without the target: keep exploring `region` or switch."""

    def rerank(
        self,
        goal: GoalInference,
        remaining: list[str],
        history: list[ExplorationRecord],
        global_view: np.ndarray | None,
    ) -> tuple[str, ...]:
        """On leaving a region: the regions not yet searched, most likely first, in the light
        of the searches so far (the paper's switching "based on previous searches"). This
        default keeps the reasoner's own first ranking: its scores do not learn from history."""
        return tuple(remaining)


class PointingModel(abc.ABC):
    """The Pointing-VLM: answers with points as text, in the format its backend declares."""

    name: str = "pointer"
    convention: str = "absolute"  # how to read its coordinates (models/point_conventions.py)
    simulated: bool = False  # reads the simulator's truth: every report must say so
    # Ask `verify` before a detection is projected: VLMs point at something when asked to.
    verifies: bool = False
    section: ClassVar[str] = "pointer"
    OPTIONS: ClassVar[type | None] = None

    @classmethod
    def from_config(
        cls, options: dict[str, Any], *, prompts: Prompts, embedder_factory: Callable[[], Any]
    ) -> PointingModel:
        raise NotImplementedError(f"{cls.__name__} is not configured from a models file")

    @abc.abstractmethod
    def point(self, frame: RGBDFrame, query: str) -> str:
        """Raw model text with points on the object `query` describes, or none."""

    @abc.abstractmethod
    def exploration_point(self, view: LocalView, target: str) -> str:
        """Raw model text with one point on the local map worth exploring next."""

    def verify(self, frame: RGBDFrame, query: str) -> str:
        """Raw model text answering whether `query` is in the frame ("yes"/"no" first)."""
        raise NotImplementedError(f"{self.name} has no presence check")
