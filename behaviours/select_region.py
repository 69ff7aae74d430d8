"""SelectRegion: keep exploring the current region or move to the next most probable one."""

from __future__ import annotations

from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.mapping.room_parts import PART, nearest_part
from nava3_bt.models.candidates import candidate_goal, candidate_index, candidate_names
from nava3_bt.models.interfaces import RegionOption

# An alternative candidate is looked for in its most likely regions only: the first target
# had the whole building; a mission cannot search every region once per candidate.
ALTERNATIVE_REGIONS = 3
# A region whose way obstacles the map lacks closed (a person standing in its door, a box in
# the corridor to it) is entered again once this long has passed, up to CLOSED_RETRIES more
# times per candidate: counted searched, the search never came back to the target's own
# room after a person stood in its door while the robot was there (tea-02,
# realistic-navigation: every goal in it refused within a second, then timeout).
CLOSED_RETRY_SECONDS = 30.0
CLOSED_RETRIES = 2


class SelectRegion(MissionLeaf):
    """Stay in the current region while it has waypoints left and no switch was decided;
    otherwise take the highest-ranked region not yet searched for the current target (a
    large room without finer regions: its nearest part not yet searched). When
    none is left, the search moves to the goal's next candidate object (its regions searched
    afresh); fails when no candidate is left. A region the live obstacles closed the way to
    is not searched: it is taken again later (`regions_closed`)."""

    READS = ("goal", "candidate_start", "regions_closed")
    WRITES = (
        "region",
        "regions_visited",
        "region_waypoints_left",
        "switch_region",
        "planned_point",
        "search_exhausted",
        "goal",
        "candidate_start",
        "regions_closed",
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
        if self._next_region(patient=False):
            return Status.SUCCESS  # nothing else left: a closed region at once, not never
        visited = list(self.bb.regions_visited)  # region searches, each candidate's apart
        self.bb.search_exhausted = True
        names = candidate_names(self.bb.goal)
        tried = f" for {len(names)} candidates ({', '.join(names)})" if len(names) > 1 else ""
        return self.fail(f"target not found after exploring {len(visited)} regions{tried}")

    def _searched(self, patient: bool) -> list[str]:
        """The regions entered for the current candidate, less those whose way was closed
        and that are due another try (`patient`: only once CLOSED_RETRY_SECONDS have
        passed since)."""
        entered = list(self.bb.regions_visited[self.bb.candidate_start :])
        now = self.context.clock.now()
        due = {
            label
            for label, when in self.bb.regions_closed.items()
            if entered.count(label) <= CLOSED_RETRIES
            and (not patient or now - when >= CLOSED_RETRY_SECONDS)
        }
        return [label for label in entered if label not in due]

    def _next_region(self, patient: bool = True) -> bool:
        """Enter the best region not yet searched for the current candidate, if any."""
        visited = list(self.bb.regions_visited)
        searched = self._searched(patient)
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
            # Entered again, its closing is spent: only a new one brings it back.
            self.bb.regions_closed = {k: v for k, v in self.bb.regions_closed.items() if k != label}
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
