"""After a scan without the target: continue in the region (at a point the Pointing-VLM picks
on the local map) or switch to the next region (the Reasoning-VLM decides). On switching, the
Reasoning-VLM re-ranks the regions not yet searched with the searches so far."""

from __future__ import annotations

import dataclasses

from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.mapping.seen_floor import SeenFloor
from nava3_bt.models.interfaces import ExplorationRecord
from nava3_bt.models.point_parsing import parse_points
from nava3_bt.workers import WorkerCall


class DecideContinueOrSwitch(MissionLeaf):
    READS = (
        "goal",
        "region",
        "waypoint",
        "region_waypoints_left",
        "detection",
        "regions_visited",
        "candidate_start",
        "scan",
        "seen_floor",
        "rejected_targets",
        "target_position",
    )
    WRITES = ("history", "switch_region", "goal", "seen_floor")

    def initialise(self) -> None:
        ctx = self.context
        region = self.bb.region
        self._rerank: WorkerCall | None = None
        # What this scan saw of the floor: the region is left once most of it has been seen.
        seen = self.bb.seen_floor or SeenFloor(ctx.grid)
        seen.mark_scan(self.bb.scan)
        self.bb.seen_floor = seen
        self._coverage = seen.coverage(region.polygon)
        # A detection this step that did not end the mission was seen, then not reached or,
        # looked at close by, not there after all.
        outcome = "not seen"
        if self.bb.detection is not None:
            rejected = self.bb.rejected_targets
            looked = rejected and rejected[-1].position == self.bb.target_position
            outcome = "seen, not confirmed close by" if looked else "seen but not reached"
        self.bb.history = [
            *self.bb.history,
            ExplorationRecord(region.label, tuple(self.bb.waypoint), outcome),
        ]
        visited = tuple(h.waypoint for h in self.bb.history if h.region == region.label)
        view = ctx.local_view(visited, region)
        self._call: WorkerCall | None = ctx.models.submit(
            ctx.reasoner.name,
            "decide",
            f"{self.bb.goal.target_object} in {region.label}?",
            ctx.reasoner.decide,
            self.bb.goal,
            region.label,
            list(self.bb.history),
            view,
            self.bb.region_waypoints_left,
        )

    def update(self) -> Status:
        if self._rerank is not None:
            return self._update_rerank()
        if self._call is None or not self._call.done():
            return Status.RUNNING
        call, self._call = self._call, None
        try:
            decision = call.result()
        except Exception as exc:
            decision = None
            self.feedback_message = f"decision failed ({exc}); switching region"
        seen_enough = self._coverage >= self.context.settings.region_coverage
        switch = (
            decision is None
            or decision.action != "continue"
            or self.bb.region_waypoints_left <= 0
            or seen_enough
        )
        self.bb.switch_region = switch
        if decision is not None:
            why = f"{self._coverage:.0%} of its floor seen; " if seen_enough else ""
            self.feedback_message = (
                f"{'switch' if switch else 'continue'}: {why}{decision.rationale}"
            )
        if switch:
            return self._ask_rerank()
        return Status.SUCCESS

    def _remaining(self) -> list[str]:
        visited = set(self.bb.regions_visited[self.bb.candidate_start :])  # for this candidate
        return [r for r in self.bb.goal.ranked_regions if r not in visited]

    def _ask_rerank(self) -> Status:
        remaining = self._remaining()
        if len(remaining) < 2:
            return Status.SUCCESS  # nothing to reorder
        ctx = self.context
        self._rerank = ctx.models.submit(
            ctx.reasoner.name,
            "rerank",
            f"{self.bb.goal.target_object}: after {self.bb.region.label}",
            ctx.reasoner.rerank,
            self.bb.goal,
            remaining,
            list(self.bb.history),
            ctx.global_view,
        )
        return Status.RUNNING

    def _update_rerank(self) -> Status:
        if not self._rerank.done():
            return Status.RUNNING
        call, self._rerank = self._rerank, None
        remaining = self._remaining()
        try:
            order = [r for r in call.result() if r in remaining]
        except Exception as exc:  # the old order stands
            self.feedback_message = f"re-ranking failed ({exc}); keeping the first ranking"
            return Status.SUCCESS
        order += [r for r in remaining if r not in order]
        goal = self.bb.goal
        searched = [r for r in goal.ranked_regions if r not in remaining]
        self.bb.goal = dataclasses.replace(goal, ranked_regions=(*searched, *order))
        self.feedback_message = f"switch; next regions by the searches so far: {', '.join(order)}"
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID:
            for call in (getattr(self, "_call", None), getattr(self, "_rerank", None)):
                if call is not None:
                    call.cancel()


class PickExplorationPoint(MissionLeaf):
    """On "continue": the Pointing-VLM picks the next exploration point on the local map.
    Unusable answers leave no point, and a random waypoint is sampled instead."""

    READS = ("goal", "region", "history", "switch_region")
    WRITES = ("planned_point",)

    def initialise(self) -> None:
        ctx = self.context
        self._call = None
        self._view = None
        if self.bb.switch_region:
            return
        region = self.bb.region
        visited = tuple(h.waypoint for h in self.bb.history if h.region == region.label)
        self._view = ctx.local_view(visited, region)
        if self._view is not None:
            self._call = ctx.models.submit(
                ctx.pointer.name,
                "exploration_point",
                self.bb.goal.target_object,
                ctx.pointer.exploration_point,
                self._view,
                self.bb.goal.target_object,
            )

    def update(self) -> Status:
        if self._call is None:
            return Status.SUCCESS
        if not self._call.done():
            return Status.RUNNING
        call, self._call = self._call, None
        height, width = self._view.image.shape[:2]
        try:
            parsed = parse_points(call.result(), width, height, self.context.pointer.convention)
        except Exception as exc:
            self.feedback_message = f"no usable exploration point ({exc})"
            return Status.SUCCESS
        if parsed.points:
            col, row = parsed.points[0]
            point = self._view.to_world(col, row)
            planner = self.context.planner
            pose = self.context.base.pose()
            if planner.reachable((pose.x, pose.y), point):
                self.bb.planned_point = point
                self.feedback_message = f"next exploration point ({point[0]:.2f}, {point[1]:.2f})"
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        if new_status == Status.INVALID and getattr(self, "_call", None) is not None:
            self._call.cancel()
