"""SelectRegion: keep exploring the current region or move to the next most probable one."""

from __future__ import annotations

from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.mapping.room_parts import PART, nearest_part
from nava3_bt.models.candidates import candidate_goal, candidate_index, candidate_names
from nava3_bt.models.interfaces import RegionOption

# An alternative candidate is looked for in its most likely regions only: the first target
# had the whole building; a mission cannot search every region once per candidate.
ALTERNATIVE_REGIONS = 3


class SelectRegion(MissionLeaf):
    """Stay in the current region while it has waypoints left and no switch was decided;
    otherwise take the highest-ranked region not yet searched for the current target (a
    large room without finer regions: its nearest part not yet searched). When
    none is left, the search moves to the goal's next candidate object (its regions searched
    afresh); fails when no candidate is left."""

    READS = ("goal", "candidate_start")
    WRITES = (
        "region",
        "regions_visited",
        "region_waypoints_left",
        "switch_region",
        "planned_point",
        "search_exhausted",
        "goal",
        "candidate_start",
    )

    def update(self) -> Status:
        current = self.bb.region
        if current is not None and not self.bb.switch_region and self.bb.region_waypoints_left > 0:
            self.feedback_message = f"staying in {current.label}"
            return Status.SUCCESS
        while True:
            if self._next_region():
                return Status.SUCCESS
            goal = self.bb.goal
            names, index = candidate_names(goal), candidate_index(goal)
            if index + 1 >= len(names):
                break
            # This candidate's regions are exhausted: search for the next one instead of failing.
            self.bb.goal = candidate_goal(goal, index + 1)
            self.bb.candidate_start = len(self.bb.regions_visited)
        visited = list(self.bb.regions_visited)
        self.bb.search_exhausted = True
        names = candidate_names(self.bb.goal)
        tried = f" for {len(names)} candidates ({', '.join(names)})" if len(names) > 1 else ""
        return self.fail(f"target not found after exploring {len(visited)} regions{tried}")

    def _next_region(self) -> bool:
        """Enter the best region not yet searched for the current candidate, if any."""
        visited = list(self.bb.regions_visited)
        searched = visited[self.bb.candidate_start :]
        goal = self.bb.goal
        ranked = goal.ranked_regions
        if candidate_index(goal) > 0:
            ranked = ranked[:ALTERNATIVE_REGIONS]
        for label in ranked:
            region = self.context.region(label)
            if region is None or label in searched or self._covered(region, searched):
                continue
            parts = [r for r in self.context.regions if r.level == PART and r.room == label]
            if parts:
                # A large room is searched part by part, from where the robot is, and is
                # left only when every part has been (each leaves once it has been seen).
                left = [p for p in parts if p.label not in searched]
                if not left:
                    continue
                pose = self.context.base.pose()
                region = nearest_part(left, (pose.x, pose.y))
                label = region.label
            self.bb.regions_visited = [*visited, label]
            self.bb.region = region
            self.bb.region_waypoints_left = self.context.settings.waypoints_per_region
            self.bb.switch_region = False
            self.bb.planned_point = None
            names = candidate_names(goal)
            which = (
                f" (candidate {candidate_index(goal) + 1}/{len(names)})" if len(names) > 1 else ""
            )
            self.feedback_message = f"searching {label} for the {goal.target_object}{which}"
            return True
        return False

    def _covered(self, region: RegionOption, visited: list[str]) -> bool:
        """A room whose finer region was searched counts as visited, and vice versa (not its
        automatic parts: those are searched in turn)."""
        for label in visited:
            other = self.context.region(label)
            if other is None or other.level == PART:
                continue
            if other.room == region.label or region.room == other.label:
                return True
        return False
