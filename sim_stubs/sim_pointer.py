"""SIMULATED PERCEPTION: a Pointing-VLM stand-in that reads the simulator's instance image.

It is ground truth, usable only in simulation: it resolves the query's object category
and spatial qualifier against the instances actually visible in the frame, then answers
with 5-8 points inside the chosen instance, as model text in the NavA3/RoboPoint tuple
format, so that the same parser real models use reads it.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage
from shapely.geometry import Point, Polygon

from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.models.instruction_text import SPATIAL, content_tokens
from nava3_bt.models.interfaces import LocalView, PointingModel
from nava3_bt.models.object_knowledge import lookup
from nava3_bt.models.point_parsing import format_points
from nava3_bt.models.sentence_embeddings import SentenceEmbedder
from nava3_bt.sim_stubs.scene import SceneGeometry
from nava3_bt.sim_stubs.world import World

MIN_PIXELS = 40  # an instance smaller than this in the image is not "seen"
NEAR_DISTANCE = 1.5  # m: "by the window", "next to the sofa"
CATEGORY_SIMILARITY = 0.7  # embedding cosine above which a category is taken for the query


class SimPointer(PointingModel):
    name = "sim-perception"
    convention = "absolute"
    simulated = True

    def __init__(
        self,
        world: World,
        geometry: SceneGeometry,
        seed: int = 0,
        embedder: SentenceEmbedder | None = None,
    ) -> None:
        self.world = world
        self.geometry = geometry
        self.embedder = embedder  # resolves categories the knowledge base does not name
        self._rng = np.random.default_rng(seed)

    def point(self, frame: RGBDFrame, query: str) -> str:
        if frame.instance_ids is None:
            raise ValueError("sim perception needs the simulator's instance image")
        object_text, qualifier = split_query(query)
        visible, pixels = np.unique(frame.instance_ids, return_counts=True)
        seen = [int(i) for i, n in zip(visible, pixels, strict=True) if i != 0 and n >= MIN_PIXELS]
        candidates = [i for i in seen if self._is_category(i, object_text)]
        candidates = self._apply_qualifier(candidates, qualifier, frame)
        if not candidates:
            return "[]"
        chosen = max(candidates, key=lambda i: int(np.count_nonzero(frame.instance_ids == i)))
        return format_points(self._points_inside(frame.instance_ids == chosen))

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

    def _is_category(self, index: int, object_text: str) -> bool:
        return self._matches_text(self.geometry.instance(index).category, object_text)

    def _apply_qualifier(
        self, candidates: list[int], qualifier: str, frame: RGBDFrame
    ) -> list[int]:
        """Keep the candidates that satisfy the query's spatial qualifier."""
        if not qualifier or not candidates:
            return candidates
        place = self._place_named(qualifier)
        if place is not None:
            return [i for i in candidates if self._located_in(i, place)]
        relation, reference_text = split_relation(qualifier)
        references = [
            s for s in self.geometry.instances[1:] if self._matches_text(s.category, reference_text)
        ]
        if not references:
            return candidates  # a reference we cannot resolve constrains nothing
        if relation in CAMERA_RELATIONS:
            # Left/right and in front of/behind as the camera sees them.
            in_view = [r.index for r in references if (frame.instance_ids == r.index).any()]
            if not in_view:
                return []
            measure = _column if relation in ("to the left of", "to the right of") else _depth
            reference = float(np.mean([measure(frame, r) for r in in_view]))
            smaller = relation in ("to the left of", "in front of")
            return [i for i in candidates if (measure(frame, i) < reference) == smaller]
        ref_centers = [self._center(r.index) for r in references]
        scored = sorted(
            (min(math.dist(self._center(i), c) for c in ref_centers), i) for i in candidates
        )
        return [i for d, i in scored[:1] if d <= NEAR_DISTANCE]

    def _place_named(self, qualifier: str) -> str | None:
        """The finest region or area whose label the qualifier contains."""
        words = set(content_tokens(qualifier))
        labels = [r.label for r in self.world.regions()] + [a.label for a in self.world.areas]
        named = [
            label
            for label in labels
            if content_tokens(label) and set(content_tokens(label)) <= words
        ]
        return max(named, key=lambda label: len(content_tokens(label))) if named else None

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

    def _center(self, index: int) -> tuple[float, float]:
        instance = self.geometry.instance(index)
        if instance.category == "window":
            wall_id, _, pane = instance.id.partition("/window")
            wall = next(w for w in self.world.walls if w.id == wall_id)
            panes = [b for kind, b in wall.pieces() if kind == "window"]
            box = panes[int(pane) - 1]
            return (box.x, box.y)
        try:
            solid = self.world.solid(instance.id)
        except KeyError:
            return (math.inf, math.inf)
        return (solid.box.x, solid.box.y)

    def _located_in(self, index: int, label: str) -> bool:
        x, y = self._center(index)
        location = self.world.locate(x, y)
        labels = {
            location.area.label if location.area else None,
            location.region.label if location.region else None,
        }
        return label in labels

    def _points_inside(self, mask: np.ndarray) -> list[tuple[float, float]]:
        # Points well inside the silhouette, as a pointing model trained on boxes gives them.
        interior = ndimage.binary_erosion(mask, iterations=2)
        rows, cols = np.nonzero(interior if interior.sum() >= 8 else mask)
        count = int(self._rng.integers(5, 9))
        picks = self._rng.choice(rows.size, size=min(count, rows.size), replace=False)
        return [(float(cols[k]), float(rows[k])) for k in picks]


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
