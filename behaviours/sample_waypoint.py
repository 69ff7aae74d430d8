"""Where to scan next: a random reachable point in the region, or the planned exploration point."""

from __future__ import annotations

from shapely.geometry import Polygon

from nava3_bt.behaviours.leaf import MissionLeaf, Status


class SampleWaypoint(MissionLeaf):
    """A uniformly random, reachable, free point inside the region (as the paper samples)."""

    READS = ("region", "region_waypoints_left")
    WRITES = ("waypoint", "region_waypoints_left")

    def update(self) -> Status:
        region = self.bb.region
        pose = self.context.base.pose()
        shape = Polygon(region.polygon)
        point = self.context.planner.sample_in_polygon(
            shape, self.context.rng, reachable_from=(pose.x, pose.y)
        )
        if point is None:
            self.bb.region_waypoints_left = 0
            return self.fail(f"no reachable free point in {region.label}")
        self.bb.waypoint = point
        self.bb.region_waypoints_left = self.bb.region_waypoints_left - 1
        self.feedback_message = f"waypoint ({point[0]:.2f}, {point[1]:.2f}) in {region.label}"
        return Status.SUCCESS


class UsePlannedPoint(MissionLeaf):
    """Take the exploration point the Pointing-VLM chose, if there is one."""

    READS = ("planned_point", "region_waypoints_left")
    WRITES = ("planned_point", "waypoint", "region_waypoints_left")

    def update(self) -> Status:
        point = self.bb.planned_point
        if point is None:
            return Status.FAILURE  # not an error: sample a waypoint instead
        self.bb.planned_point = None
        self.bb.waypoint = point
        self.bb.region_waypoints_left = self.bb.region_waypoints_left - 1
        self.feedback_message = f"exploration point ({point[0]:.2f}, {point[1]:.2f})"
        return Status.SUCCESS
