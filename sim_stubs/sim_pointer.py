"""SIMULATED PERCEPTION: a Pointing-VLM stand-in that reads the simulator's instance image.

Usable only in simulation: it resolves the query's object category and spatial qualifier
against the instances visible in the frame, then answers with 5-8 points inside the chosen
instance, as model text in the NavA3/RoboPoint tuple format, so that the same parser real
models use reads it.

What it may use (docs/sim-perception.md): the frame (instance image, depth, intrinsics,
camera mount, the robot's own pose estimate stamped on it) and the robot's own map regions.
It never reads the world: no true positions, no instances out of view. An optional
`PerceptionCondition` adds a published-accuracy error model on top.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from shapely.geometry import Point, Polygon

from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.frames import transform_points, world_from_base
from nava3_bt.mapping.annotate import LabelledRegion
from nava3_bt.models.instruction_text import SPATIAL, content_tokens
from nava3_bt.models.interfaces import LocalView, PointingModel
from nava3_bt.models.object_knowledge import lookup
from nava3_bt.models.point_parsing import format_points
from nava3_bt.models.sentence_embeddings import SentenceEmbedder
from nava3_bt.sim_stubs.conditions import PerceptionCondition
from nava3_bt.sim_stubs.scene import SceneGeometry

MIN_PIXELS = 40  # an instance smaller than this in the image is not "seen"
NEAR_DISTANCE = 1.5  # m on the floor: "by the window", "next to the sofa"
CATEGORY_SIMILARITY = 0.7  # embedding cosine above which a category is taken for the query


@dataclass(frozen=True)
class Sighting:
    """One instance as this frame shows it: the only facts about it the pointer has."""

    index: int
    pixels: int
    base_xyz: np.ndarray | None  # median of its valid-depth points, base frame; None: no depth
    distance: float  # median depth, m (inf when no pixel has depth)


class SimPointer(PointingModel):
    name = "sim-perception"
    convention = "absolute"
    simulated = True

    def __init__(
        self,
        geometry: SceneGeometry,
        *,
        robot_regions: Sequence[LabelledRegion] = (),
        seed: int = 0,
        embedder: SentenceEmbedder | None = None,
        perception: PerceptionCondition | None = None,
    ) -> None:
        """`geometry` only names the category behind each instance-image value (what a
        detector recognises); `robot_regions` are the robot's map regions, never the world's."""
        # Only the index -> category table is kept: the geometry also holds the world.
        self._categories = tuple(instance.category for instance in geometry.instances)
        self.robot_regions = tuple(robot_regions)
        self.embedder = embedder  # resolves categories the knowledge base does not name
        self.perception = perception if perception is not None else PerceptionCondition()
        if self.perception.confusion_rate > 0 and embedder is None:
            raise ValueError("a perception condition with confusion needs the name embedder")
        self._rng = np.random.default_rng(seed)
        self._embeddings: dict[str, np.ndarray] = {}

    def point(self, frame: RGBDFrame, query: str) -> str:
        if frame.instance_ids is None:
            raise ValueError("sim perception needs the simulator's instance image")
        object_text, qualifier = split_query(query)
        seen = _sightings(frame)
        candidates = [s for s in seen if self._matches_text(self._categories[s.index], object_text)]
        candidates = self._apply_qualifier(candidates, qualifier, frame, seen)
        chosen = max(candidates, key=lambda s: s.pixels) if candidates else None
        if self.perception.active:
            return self._with_errors(frame, object_text, bool(qualifier), chosen, seen)
        if chosen is None:
            return "[]"
        return format_points(self._points_inside(frame.instance_ids == chosen.index))

    def exploration_point(self, view: LocalView, target: str) -> str:
        """The point of the region farthest from everywhere already visited (frontier-like)."""
        polygon = Polygon(view.region_polygon) if view.region_polygon else None
        height, width = view.image.shape[:2]
        best, best_score = None, -1.0
        visited = [*view.visited, view.robot]
        for _ in range(300):
            col, row = self._rng.uniform(0, width), self._rng.uniform(0, height)
            x, y = view.to_world(col, row)
            if polygon is not None and not polygon.buffer(-0.4).contains(Point(x, y)):
                continue
            if view.image[int(row), int(col)].mean() > 250:  # unknown (white) map pixels
                continue
            score = min(math.dist((x, y), v) for v in visited)
            if score > best_score:
                best, best_score = (col, row), score
        return "[]" if best is None else format_points([best])

    # -- the error model -------------------------------------------------------------------

    def detection_probability(self, pixels: int, distance: float, spatial: bool) -> float:
        """The perception curve: a maximum, halved at `half_area` pixels and `half_distance`."""
        p = self.perception
        probability = p.spatial_max_detection if spatial else p.max_detection
        if p.half_area > 0:
            probability *= pixels / (pixels + p.half_area)
        if p.half_distance > 0:
            probability /= 1.0 + (distance / p.half_distance) ** 2
        return probability

    def _with_errors(
        self,
        frame: RGBDFrame,
        object_text: str,
        spatial: bool,
        chosen: Sighting | None,
        seen: list[Sighting],
    ) -> str:
        p, rng = self.perception, self._rng
        if chosen is None:
            # Not in view: now and then a model points at something anyway.
            if rng.random() >= p.false_positive_rate:
                return "[]"
            if seen:
                other = seen[int(rng.integers(len(seen)))]
                points = self._points_inside(frame.instance_ids == other.index)
            else:
                height, width = frame.instance_ids.shape
                count = int(rng.integers(5, 9))
                points = list(
                    zip(
                        rng.uniform(0, width - 1, count),
                        rng.uniform(0, height - 1, count),
                        strict=True,
                    )
                )
            return format_points(self._noisy(points, frame))
        if rng.random() >= self.detection_probability(chosen.pixels, chosen.distance, spatial):
            return "[]"
        if p.confusion_rate > 0 and rng.random() < p.confusion_rate:
            similar = self._similar(object_text, chosen, seen)
            if similar:
                chosen = similar[int(rng.integers(len(similar)))]
        points = self._points_inside(frame.instance_ids == chosen.index)
        return format_points(self._noisy(points, frame))

    def _similar(self, object_text: str, chosen: Sighting, seen: list[Sighting]) -> list[Sighting]:
        """Visible instances of other categories whose names embed close to the query's."""
        query = self._embedding(object_text)
        wanted = self._categories[chosen.index]
        return [
            s
            for s in seen
            if (category := self._categories[s.index]) != wanted
            and not self._matches_text(category, object_text)
            and float(query @ self._embedding(category)) >= self.perception.confusion_similarity
        ]

    def _embedding(self, text: str) -> np.ndarray:
        if text not in self._embeddings:
            self._embeddings[text] = self.embedder.encode([text])[0]
        return self._embeddings[text]

    def _noisy(
        self, points: list[tuple[float, float]], frame: RGBDFrame
    ) -> list[tuple[float, float]]:
        sigma = self.perception.pixel_noise
        if sigma <= 0 or not points:
            return points
        height, width = frame.instance_ids.shape
        shifted = np.asarray(points, dtype=float) + self._rng.normal(0.0, sigma, (len(points), 2))
        shifted[:, 0] = np.clip(shifted[:, 0], 0.0, width - 1)
        shifted[:, 1] = np.clip(shifted[:, 1], 0.0, height - 1)
        return [(float(x), float(y)) for x, y in shifted]

    # -- resolving the query ---------------------------------------------------------------

    def _apply_qualifier(
        self, candidates: list[Sighting], qualifier: str, frame: RGBDFrame, seen: list[Sighting]
    ) -> list[Sighting]:
        """Keep the candidates that satisfy the query's spatial qualifier."""
        if not qualifier or not candidates:
            return candidates
        place = self._place_named(qualifier)
        if place is not None:
            if frame.pose is None:
                return candidates  # without a pose estimate the robot cannot place what it sees
            return [s for s in candidates if self._located_in(s, place, frame)]
        relation, reference_text = split_relation(qualifier)
        if relation in CAMERA_RELATIONS:
            # Left/right and in front of/behind as the camera sees them; any pixel counts.
            visible = np.unique(frame.instance_ids)
            in_view = [
                int(i)
                for i in visible
                if i != 0 and self._matches_text(self._categories[int(i)], reference_text)
            ]
            if not in_view:
                return []  # the pointer cannot check a relation to what it does not see
            measure = _column if relation in ("to the left of", "to the right of") else _depth
            reference = float(np.mean([measure(frame, r) for r in in_view]))
            smaller = relation in ("to the left of", "in front of")
            return [s for s in candidates if (measure(frame, s.index) < reference) == smaller]
        # Near / by / next to: only references in this frame, distances between projections.
        references = [
            s
            for s in seen
            if s.base_xyz is not None
            and self._matches_text(self._categories[s.index], reference_text)
        ]
        scored = sorted(
            (min(math.dist(s.base_xyz[:2], r.base_xyz[:2]) for r in references), s.index)
            for s in candidates
            if s.base_xyz is not None and references
        )
        # No reference in view: the relation cannot be checked, so nothing is pointed at.
        near = {index for distance, index in scored[:1] if distance <= NEAR_DISTANCE}
        return [s for s in candidates if s.index in near]

    def _place_named(self, qualifier: str) -> str | None:
        """The finest region of the robot's map whose label the qualifier contains."""
        words = set(content_tokens(qualifier))
        named = [
            r.label
            for r in self.robot_regions
            if content_tokens(r.label) and set(content_tokens(r.label)) <= words
        ]
        return max(named, key=lambda label: len(content_tokens(label))) if named else None

    def _located_in(self, sighting: Sighting, label: str, frame: RGBDFrame) -> bool:
        """Whether the instance's projection, by the robot's pose estimate, lies in `label`."""
        if sighting.base_xyz is None:
            return False
        x, y, _ = transform_points(world_from_base(frame.pose), sighting.base_xyz)
        point = Point(float(x), float(y))
        return any(
            r.label == label and Polygon(r.polygon).covers(point) for r in self.robot_regions
        )

    def _matches_text(self, category: str, text: str) -> bool:
        """Whether an instance of `category` is what `text` asks for."""
        entry = lookup(text)
        if entry is not None:
            return entry.matches_category(category)
        if content_tokens(text) and content_tokens(category) == content_tokens(text):
            return True
        if self.embedder is None or not text.strip():
            return False
        # Open vocabulary: "a mug" for a category "cup", by the reasoner's own embeddings.
        query, label = self.embedder.encode([text, category])
        return float(query @ label) >= CATEGORY_SIMILARITY

    def _points_inside(self, mask: np.ndarray) -> list[tuple[float, float]]:
        # Points well inside the silhouette, as a pointing model trained on boxes gives them.
        interior = ndimage.binary_erosion(mask, iterations=2)
        rows, cols = np.nonzero(interior if interior.sum() >= 8 else mask)
        count = int(self._rng.integers(5, 9))
        picks = self._rng.choice(rows.size, size=min(count, rows.size), replace=False)
        return [(float(cols[k]), float(rows[k])) for k in picks]


def _sightings(frame: RGBDFrame) -> list[Sighting]:
    """The instances seen in the frame (>= MIN_PIXELS), each projected from its own depth."""
    ids = frame.instance_ids
    visible, pixels = np.unique(ids, return_counts=True)
    valid = frame.valid_depth
    out = []
    for index, count in zip(visible, pixels, strict=True):
        if index == 0 or count < MIN_PIXELS:
            continue
        rows, cols = np.nonzero((ids == index) & valid)
        if rows.size == 0:
            out.append(Sighting(int(index), int(count), None, math.inf))
            continue
        z = frame.depth[rows, cols].astype(float)
        k = frame.intrinsics
        # The median point resists depth holes and edge pixels that caught the background.
        optical = np.column_stack(((cols - k.cx) * z / k.fx, (rows - k.cy) * z / k.fy, z))
        median = np.median(optical, axis=0)
        base = transform_points(frame.base_from_camera, median)
        out.append(Sighting(int(index), int(count), base, float(np.median(z))))
    return out


CAMERA_RELATIONS = ("to the left of", "to the right of", "in front of", "behind")
RELATIONS = (
    "to the left of",
    "to the right of",
    "in front of",
    "next to",
    "close to",
    "on top of",
    "beside",
    "behind",
    "near",
    "by",
    "opposite",
    "under",
    "on",
)


def split_relation(qualifier: str) -> tuple[str, str]:
    """("by", "window") from "by the window"; the relation is "near" when none is named."""
    for relation in RELATIONS:
        if qualifier.startswith(relation + " "):
            return relation, qualifier[len(relation) :].strip().removeprefix("the ").strip()
    return "near", qualifier


def split_query(query: str) -> tuple[str, str]:
    """("fruit", "on the left side of the tea room") from "fruit on the left side of the tea room"."""
    text = query.lower().strip()
    match = SPATIAL.search(text)
    if match is None or match.start() == 0:
        return text, ""
    return text[: match.start()].strip(), match.group("phrase").strip()


def _column(frame: RGBDFrame, index: int) -> float:
    """Mean image column of an instance: smaller is further left."""
    return float(np.nonzero(frame.instance_ids == index)[1].mean())


def _depth(frame: RGBDFrame, index: int) -> float:
    """Median depth of an instance: smaller is in front."""
    return float(np.nanmedian(frame.depth[frame.instance_ids == index]))
