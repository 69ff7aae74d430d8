"""PointTarget: ask the Pointing-VLM about every scan view, keep what agrees, verify it.

VLMs point at something when asked to: a reply with points is a claim, not a detection.
Every view is asked (a model may answer "not visible", which counts as not seen); the
claims are projected to the map and those that disagree are dropped (a pointer that answers
in most views with points nowhere near each other is pointing at nothing); the rest are
confirmed, best first, with a yes/no presence question when verification is on.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from shapely.geometry import Point, Polygon

from nava3_bt.behaviours.confirm_target import rejected_near
from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.behaviours.project_to_world import project_detection
from nava3_bt.models.point_parsing import parse_points, parse_presence
from nava3_bt.observations import Detection
from nava3_bt.workers import CallRecord, WorkerCall

SCATTERED_VIEWS = 3  # at least this many views (and half the scan) claiming the target
# m beyond the named place a claim may lie: an object on its edge, projected with the pose
# error of a realistic base, lands a little outside.
WITHIN_MARGIN = 0.5
# Why a claim was dropped before grouping (the call record's outcome).
REJECTED_BEFORE = "rejected close by before"
OUTSIDE = "outside the place named"


def consistent_order(
    found: list[tuple[Detection, tuple[float, float] | None]], distance: float, views: int
) -> tuple[list[Detection], list[Detection]]:
    """The detections worth confirming, best first, and those dropped as inconsistent.

    Claims are grouped by projected position (within `distance`); a group more views agree on
    comes first. An object is in one or two views of a scan: when at least
    max(SCATTERED_VIEWS, half the scan) views claim it, only a group holding at least half the
    claims (one large thing seen from many sides) is kept; otherwise the pointer is pointing
    everywhere and every claim is dropped.
    """
    placed = [(d, p) for d, p in found if p is not None]
    groups: list[list[tuple[Detection, tuple[float, float]]]] = []
    for detection, point in placed:
        group = next((g for g in groups if math.dist(g[0][1], point) <= distance), None)
        if group is None:
            groups.append([(detection, point)])
        else:
            group.append((detection, point))
    groups.sort(key=lambda g: -len(g))  # stable: earlier views first among equals
    if len(placed) >= max(SCATTERED_VIEWS, math.ceil(views / 2)):
        kept = [d for d, _ in groups[0]] if 2 * len(groups[0]) >= len(placed) else []
        return kept, [d for d, _ in found if not any(d is k for k in kept)]
    return [d for g in groups for d, _ in g], []


class PointTarget(MissionLeaf):
    """Views in scan order; an unreadable reply is retried, then the next view is tried."""

    READS = ("goal", "scan", "rejected_targets")
    WRITES = ("detection",)

    def initialise(self) -> None:
        self._index = 0
        self._tries = 0
        self._call: WorkerCall | None = None
        self.bb.detection = None
        self._unreadable = 0
        self._refused = 0
        self._found: list[tuple[Detection, tuple[float, float] | None]] = []
        self._records: list[CallRecord] = []  # the calls behind `_found`
        self._confirm: list[Detection] | None = None  # None: still pointing
        self._rejected = 0
        self._inconsistent = 0
        self._dropped: dict[str, int] = {}  # claims dropped before grouping, by why
        self._outside_place = ""

    def _verifies(self) -> bool:
        wanted = self.context.settings.verify_detections
        return self.context.pointer.verifies if wanted is None else wanted

    def _ask(self) -> None:
        ctx = self.context
        view = self.bb.scan[self._index]
        query = self.bb.goal.query
        self._call = ctx.models.submit(
            ctx.pointer.name, "point", query, ctx.pointer.point, view.frame, query
        )

    def update(self) -> Status:
        if self._confirm is not None:
            return self._update_confirm()
        scan = self.bb.scan
        if self._call is None:
            if self._index >= len(scan):
                return self._pointed_everywhere(len(scan))
            self._ask()
            self.feedback_message = f"pointing in view {self._index + 1}/{len(scan)}"
            return Status.RUNNING
        if not self._call.done():
            return Status.RUNNING
        call, self._call = self._call, None
        view = scan[self._index]
        intrinsics = view.frame.intrinsics
        pointer = self.context.pointer
        breaker = self.context.breaker("pointer", pointer.name)
        try:
            parsed = parse_points(
                call.result(), intrinsics.width, intrinsics.height, pointer.convention
            )
        except Exception as exc:  # unreadable text, or the backend itself failed
            call.record.outcome = "unreadable"
            if breaker.failure(str(exc) or type(exc).__name__):
                # Every call failing is a broken pointer, not an empty room: say so and stop.
                self.context.abort_reason = breaker.message
                return self.fail(breaker.message)
            self._tries += 1
            self._unreadable += 1
            self.feedback_message = (
                f"view {self._index + 1}: unreadable reply ({exc}); try {self._tries}"
            )
            if self._tries > self.context.settings.point_retries:
                self._index, self._tries = self._index + 1, 0
            return Status.RUNNING
        breaker.success()
        if not parsed.points:
            call.record.outcome = "refused"  # the model says the object is not in view
            self._refused += 1
            self._index, self._tries = self._index + 1, 0
            return Status.RUNNING
        call.record.outcome = "points"
        detection = Detection(
            view=view,
            view_index=self._index,
            points=parsed.points,
            query=self.bb.goal.query,
            raw_reply=parsed.raw,
        )
        projected = project_detection(detection)
        self._found.append((detection, projected[:2] if projected else None))
        self._records.append(call.record)
        self._index, self._tries = self._index + 1, 0
        return Status.RUNNING

    def _pointed_everywhere(self, views: int) -> Status:
        """All views asked: drop what disagrees, then confirm the rest in order."""
        settings = self.context.settings
        self._drop_rejected(settings.consistency_distance)
        self._drop_outside()
        ordered, dropped = consistent_order(self._found, settings.consistency_distance, views)
        self._inconsistent = len(dropped)
        for (detection, _), record in zip(self._found, self._records, strict=True):
            if any(detection is d for d in dropped):
                record.outcome = "inconsistent"  # points, but not where the other views agree
        if not ordered:
            return self._not_found(views)
        if not self._verifies():
            return self._use(ordered[0])
        self._confirm = ordered
        return Status.RUNNING

    def _drop_outside(self) -> None:
        """The instruction put the target in a place ("the cup on the window side of the
        workstation"): a claim outside it, however like the target, is another one."""
        place = self.context.region(self.bb.goal.within) if self.bb.goal.within else None
        if place is None:
            return
        area = Polygon(place.polygon).buffer(WITHIN_MARGIN)
        self._keep_claims(lambda point: point is None or area.covers(Point(point)), OUTSIDE)
        self._outside_place = place.label

    def _drop_rejected(self, distance: float) -> None:
        """Claims where ConfirmTarget already looked close by and found no target are not
        acted on again (the pointer, asked the same from afar, would lead back there)."""
        query, rejected = self.bb.goal.query, self.bb.rejected_targets
        self._keep_claims(
            lambda point: point is None or not rejected_near(rejected, query, point, distance),
            REJECTED_BEFORE,
        )

    def _keep_claims(self, keep: Callable[[tuple[float, float] | None], bool], why: str) -> None:
        """Keep the claims whose projected point `keep` accepts; the others' calls are marked
        `why` and counted."""
        kept = []
        for (detection, point), record in zip(self._found, self._records, strict=True):
            if keep(point):
                kept.append(((detection, point), record))
            else:
                record.outcome = why
                self._dropped[why] = self._dropped.get(why, 0) + 1
        self._found = [found for found, _ in kept]
        self._records = [record for _, record in kept]

    def _update_confirm(self) -> Status:
        ctx = self.context
        if self._call is None:
            if not self._confirm:
                return self._not_found(len(self.bb.scan))
            detection = self._confirm[0]
            query = self.bb.goal.query
            self._call = ctx.models.submit(
                ctx.pointer.name, "verify", query, ctx.pointer.verify, detection.view.frame, query
            )
            self.feedback_message = f"checking view {detection.view_index + 1} shows the {query}"
            return Status.RUNNING
        if not self._call.done():
            return Status.RUNNING
        call, self._call = self._call, None
        detection = self._confirm.pop(0)
        try:
            present = parse_presence(call.result())
        except Exception:  # a failed check confirms nothing
            present = None
        call.record.outcome = {True: "present", False: "absent", None: "unclear"}[present]
        if present:
            return self._use(detection)
        self._rejected += 1
        return Status.RUNNING

    def _use(self, detection: Detection) -> Status:
        self.bb.detection = detection
        self.feedback_message = (
            f"{self.bb.goal.target_object} seen in view {detection.view_index + 1}:"
            f" {_clip(detection.raw_reply)}"
        )
        return Status.SUCCESS

    def _not_found(self, views: int) -> Status:
        notes = [
            f"{count} {what}"
            for count, what in (
                (self._refused, "said not visible"),
                (self._unreadable, "unreadable replies"),
                (self._inconsistent, "inconsistent detections"),
                (self._rejected, "not confirmed"),
                (self._dropped.get(REJECTED_BEFORE, 0), "where a close look found none before"),
                (self._dropped.get(OUTSIDE, 0), f"outside {self._outside_place}"),
            )
            if count
        ]
        note = f" ({', '.join(notes)})" if notes else ""
        return self.fail(f"{self.bb.goal.target_object} not seen in {views} views{note}")

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and getattr(self, "_call", None) is not None:
            self._call.cancel()
            self._call = None


def _clip(text: str, limit: int = 60) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."
