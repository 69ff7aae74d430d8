"""Where to scan next: a reachable point in the region where the least floor has been seen,
or the planned exploration point."""

from __future__ import annotations

from shapely.geometry import Polygon

from nava3_bt.behaviours.leaf import MissionLeaf, Status

CANDIDATES = 12  # random reachable points drawn; the one with the most unseen floor wins
UNSEEN_RADIUS = 2.5  # m around a candidate whose unseen floor a scan there would see


class SampleWaypoint(MissionLeaf):
    """A reachable, free point inside the region: the paper samples one uniformly; here the
    best of a few such draws, by how much unseen floor lies around it (once a scan was made)."""

    READS = ("region", "region_waypoints_left", "seen_floor")
    WRITES = ("waypoint", "region_waypoints_left")

    def update(self) -> Status:
        region = self.bb.region
        pose = self.context.base.pose()
        shape = Polygon(region.polygon)
        seen = self.bb.seen_floor
        draws = 1 if seen is None else CANDIDATES
        points = [
            p
            for _ in range(draws)
            if (
                p := self.context.planner.sample_in_polygon(
                    shape, self.context.rng, reachable_from=(pose.x, pose.y)
                )
            )
            is not None
        ]
        point = (
            max(points, key=lambda p: seen.unseen_near(p, UNSEEN_RADIUS))
            if points and seen is not None
            else (points[0] if points else None)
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
