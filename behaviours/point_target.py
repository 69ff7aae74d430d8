"""PointTarget: ask the Pointing-VLM about each scan view until one shows the target."""

from __future__ import annotations

from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.models.point_parsing import parse_points
from nava3_bt.observations import Detection
from nava3_bt.workers import WorkerCall


class PointTarget(MissionLeaf):
    """Views in scan order; an unreadable reply is retried, then the next view is tried."""

    READS = ("goal", "scan")
    WRITES = ("detection",)

    def initialise(self) -> None:
        self._index = 0
        self._tries = 0
        self._call: WorkerCall | None = None
        self.bb.detection = None
        self._unreadable = 0

    def _ask(self) -> None:
        ctx = self.context
        view = self.bb.scan[self._index]
        query = self.bb.goal.query
        self._call = ctx.models.submit(
            ctx.pointer.name, "point", query, ctx.pointer.point, view.frame, query
        )

    def update(self) -> Status:
        scan = self.bb.scan
        if self._call is None:
            if self._index >= len(scan):
                return self._not_found(len(scan))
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
            self._index, self._tries = self._index + 1, 0
            return Status.RUNNING
        self.bb.detection = Detection(
            view=view,
            view_index=self._index,
            points=parsed.points,
            query=self.bb.goal.query,
            raw_reply=parsed.raw,
        )
        self.feedback_message = (
            f"{self.bb.goal.target_object} seen in view {self._index + 1}: {_clip(parsed.raw)}"
        )
        return Status.SUCCESS

    def _not_found(self, views: int) -> Status:
        note = f" ({self._unreadable} unreadable replies)" if self._unreadable else ""
        return self.fail(f"{self.bb.goal.target_object} not seen in {views} views{note}")

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and getattr(self, "_call", None) is not None:
            self._call.cancel()
            self._call = None


def _clip(text: str, limit: int = 60) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."
