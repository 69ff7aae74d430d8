"""SelectRegion: keep exploring the current region or move to the next most probable one."""

from __future__ import annotations

from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.models.interfaces import RegionOption


class SelectRegion(MissionLeaf):
    """Stay in the current region while it has waypoints left and no switch was decided;
    otherwise take the highest-ranked unvisited region. Fails when none is left."""

    READS = ("goal",)
    WRITES = (
        "region",
        "regions_visited",
        "region_waypoints_left",
        "switch_region",
        "planned_point",
        "search_exhausted",
    )

    def update(self) -> Status:
        current = self.bb.region
        if current is not None and not self.bb.switch_region and self.bb.region_waypoints_left > 0:
            self.feedback_message = f"staying in {current.label}"
            return Status.SUCCESS
        visited = list(self.bb.regions_visited)
        for label in self.bb.goal.ranked_regions:
            region = self.context.region(label)
            if region is None or label in visited or self._covered(region, visited):
                continue
            visited.append(label)
            self.bb.regions_visited = visited
            self.bb.region = region
            self.bb.region_waypoints_left = self.context.settings.waypoints_per_region
            self.bb.switch_region = False
            self.bb.planned_point = None
            self.feedback_message = f"searching {label}"
            return Status.SUCCESS
        self.bb.search_exhausted = True
        return self.fail(f"target not found after exploring {len(visited)} regions")

    def _covered(self, region: RegionOption, visited: list[str]) -> bool:
        """A room whose finer region was searched counts as visited, and vice versa."""
        for label in visited:
            other = self.context.region(label)
            if other is not None and (other.room == region.label or region.room == other.label):
                return True
        return False
