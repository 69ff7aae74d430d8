"""Drive the base along a planned path without blocking the tick.

`PathDrive.start()` submits planning to a worker; `poll()` follows the path and replans
when the base is blocked; `cancel()` stops the base. Leaves own one PathDrive each.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import py_trees

from nava3_bt.clock import Clock
from nava3_bt.drivers.base import Base, NavigatingBase, NavigationState
from nava3_bt.drivers.motion_limits import BaseLimits
from nava3_bt.frames import Pose2D, wrap_angle
from nava3_bt.mapping.grid import FREE
from nava3_bt.navigation.grid_planner import GridPlanner
from nava3_bt.navigation.obstacle_layer import UNMAPPED_MARGIN, Disc, ObstacleLayer
from nava3_bt.navigation.pure_pursuit import PurePursuit
from nava3_bt.workers import WorkerCall, WorkerPool

Status = py_trees.common.Status
Point2 = tuple[float, float]
# Cell centres (N, 2) an arc must keep clear of, and how much nearer each counts (N,) m.
Solids = tuple[np.ndarray, np.ndarray]
STALL_SECONDS = 4.0  # no progress for this long counts as blocked
WAIT_SECONDS = 3.0  # something on the path that a new plan did not pass: wait, then replan
# s waited, planning again every second, for people who close every way (one who stopped in
# a door, to talk): people walk on, and giving the goal up costs the region behind them.
MOVER_WAIT_SECONDS = 15.0
# s waited for what moved onto the path before planning round it (a crossing person has
# passed by then): standing 15 s before every person met in a corridor took a fifth of the
# mission (ws-07, realistic-navigation: 55 of 300 s). Where no way passes them, the robot
# waits for them on (MOVER_WAIT_SECONDS, above).
MOVER_PASS_SECONDS = 5.0
STOP_MARGIN = 0.3  # m kept between the footprint and an obstacle ahead, beyond braking
DECELERATION = 0.5  # m/s^2 assumed for the braking distance (every profile brakes harder)
CHECK_STEP = 0.05  # m between footprint checks along the path ahead
# m beyond the footprint a mark still blocks the path ahead: the layer holds only the faces
# the camera saw (passing an obstacle, its far side was never seen), and the estimate the
# path is checked from is a few centimetres off the truth.
AHEAD_MARGIN = 0.06  # less than the planner's safety margin: a path it plans passes
RECENT_SECONDS = 1.5  # s: besides what stands, the marks a fallback plan still avoids
# m: the last fallback plan avoids only the marks seen from this near, or lying this near:
# the range within which a 2 degree yaw error places a mark less than 0.1 m off.
SEEN_NEAR = 2.5
# s: and only those of them seen again this lately, or lying near: the marks of a person who
# stood in a door count as standing for minutes out of view, and the region behind the door
# was closed from everywhere else until they lapsed (ws-01, realistic-navigation). What still
# stands there is seen again when the robot comes to look, and closes the way from there.
OUT_OF_VIEW_DOUBT = 60.0
# The camera sees only ahead: before the footprint enters space no ray has passed over for
# this long (beside the robot at the start, on the outside of a turn), the robot turns on
# the spot to look (a round base sweeps nothing new turning in place).
ARC_MARGIN = 0.02  # m: the arc a command drives may pass mapped obstacles this close, no closer
# (and live marks away from the map UNMAPPED_MARGIN farther, as the planner's first plans).
# A mark is where depth saw a surface, so what it holds lies within its own cell; a mapped
# cell is grown by half a cell (`_square_distances`). A mark on a mapped obstacle's face (in
# a cell touching one of its cells: half of a face's points fall in the free cell beyond
# it) counts as its bare cell, this many cells farther: grown like a mapped cell, it lay
# 0.05 m nearer than the face the planner kept 0.4 m from, and a path between a counter and
# a wall, planned 0.4 m from both, passed 0.35 m from their marks, which the arcs refused
# (the robot turned on the spot there for 40 s, then gave the goal up). Marks further out
# by the map (furniture moved a few centimetres: a chair moved 7 cm was touched, tea-09)
# stay grown.
MARK_IN_CELL = 0.5  # cells
# Where only a gap narrower than the planner's clearance plus UNMAPPED_MARGIN leads on (an
# unmapped chair 0.8 m from a wall: mrb-06 s0), the plan through it keeps the bare
# clearance and the arcs, keeping the margin, refused every arc into it: the robot turned
# on the spot before it until the goal was given up. There the follower's arc may keep
# only the bare clearance from those marks too, slowly and near straight: the margin is
# for the faces the camera never saw, which a hard turn swings into (the same arcs at the
# follower's speed, through every such plan, touched two unmapped boxes in 26 episodes).
SQUEEZE_SPEED = 0.15  # m/s
SQUEEZE_CURVATURE = 1.0  # 1/m: turning no tighter than a 1 m radius
# Where even the bare clearance closes every way (0.8 m between cell centres: a box 0.86 m
# from a door's jamb, bal-09; a chair 0.9 m from one, tea-06, both diagonal to the lattice),
# the last plan tried passes the marks away from the map this much nearer, the map's
# obstacles no nearer (one cell: on the lattice less changes nothing), and the path ahead
# is checked as near. The follower squeezes along it as along a plan at the bare
# clearance, its arcs unchanged: counting those marks as their bare cells too, it cut a
# corner into the unseen side of a bag (tea-06).
SQUEEZE_PLAN_NEARER = 0.05  # m
ARC_STEP = 0.1  # s between the poses checked along it
ARC_HORIZON = 3.0  # s: the longest an arc is followed while the base's velocity ramps
REJOIN_TURNS = 9  # turn rates tried for a slower arc when the follower's would meet something
LOOK_SECONDS = 10.0
LOOK_PATIENCE = 4.0  # s of looking (turning included) before space it cannot see is trusted
LOOK_TURN_RATE = 0.8  # rad/s
LOOK_IN_VIEW = 0.35  # rad off the heading: well inside any depth camera's view
LOOK_RING = 0.1  # m beyond the footprint left to the layer's memory (see _unlooked_ahead)
# When the live marks close every way the map has (a person's trail left in view's edge, a
# mark the camera can no longer see), the robot turns once on the spot so that every ray
# passes over them again, then plans anew: a goal is given up only after looking.
ROUND_SECONDS = 2.0 * math.pi / LOOK_TURN_RATE
ROUND_RING = (1.0, 1.5)  # m: the ring round the robot whose floor a look round shows
ROUND_MEMORY = 15.0  # s: a ring mostly looked at this recently was looked round already
ROUND_SEEN = 0.6  # the fraction of the ring's floor that counts as looked round
# When only what does not stand closes the way (a person walking through the one gap
# between a box and a wall), the robot waits, planning again every REPLAN_SECONDS, for up
# to MOVER_WAIT_SECONDS: given up at once, the goal was lost and, the way being closed for
# every goal from there, so were all the regions behind the person within a second
# (mrb-03, realistic-navigation). Waited out at one spot, the next goal this drive is given
# from there is not waited for again (WAITED_SPOT m, ROUND_MEMORY s).
REPLAN_SECONDS = 1.0
WAITED_SPOT = 0.5
# The planner leaves out the marks by the map's obstacles (a wall seen through a pose error
# would narrow every door), the follower's arcs keep clear of them: where furniture moved
# into a gap, the robot stood at it turning for the whole mission, every plan through the
# gap its arcs refused (mra-06, realistic-navigation). Stalled, it plans from then on with
# those marks within TIGHT_REACH m of the spot, for STALL_MEMORY s. These memories (and
# the waits and looks round below) are the drive's, and the tree builds a drive per goal
# (each waypoint, each side an approach tries): they last one goal and its replans. Kept
# for the whole mission (2026-12-24, b93-b94), the stall's marks closed every next goal
# planned from the spot the robot stood in, and ws-02 gave up 40 regions in 2 s.
TIGHT_REACH = 1.5
STALL_MEMORY = 120.0


@dataclass(frozen=True)
class Plan:
    path: list[Point2] | None
    closed_by_marks: bool = False  # no path, but the prior map alone has one
    closed_by_movers: bool = False  # and one round the marks of what stands
    # Whether it keeps UNMAPPED_MARGIN from the live marks away from the map; a fallback's
    # path keeps only the bare clearance from them, and the follower may squeeze through
    # at that clearance (PathDrive._squeeze).
    margin: bool = True
    # A last resort's path, SQUEEZE_PLAN_NEARER nearer those marks than the bare clearance.
    nearer: bool = False


@dataclass
class DriveOutcome:
    status: Status
    reason: str = ""
    # A failure because what the live layer holds (and the map lacks) closes every way:
    # the goal may be reachable later, or from elsewhere (a person in a door walks on).
    way_closed: bool = False


class PathDrive:
    def __init__(
        self,
        *,
        base: Base,
        planner: GridPlanner,
        compute: WorkerPool,
        clock: Clock,
        max_replans: int,
        layer: ObstacleLayer | None = None,
        robot_radius: float = 0.3,
        limits: BaseLimits | None = None,
    ) -> None:
        """`layer`: the live obstacle layer; with it, plans avoid what depth saw and the
        path ahead is checked every tick (contact is a last resort, never the sensor).
        `limits`: the base's acceleration limits, with which the arc a command drives is
        predicted from the velocity odometry measures (None: the base follows at once)."""
        self.layer = layer
        self.robot_radius = robot_radius
        self.limits = limits
        self._odometry: tuple[float, Pose2D] | None = None  # the last poll's, for velocity
        self._velocity = (0.0, 0.0)  # (linear, angular) measured between the last two polls
        self._cell = planner.grid.frame.resolution  # the layer shares the map's lattice
        self._mapped = planner.grid.data != FREE  # what an arc must keep clear of (static)
        self._speed = 0.0
        # The plan followed: whether it keeps UNMAPPED_MARGIN, whether it passes nearer.
        self._followed = Plan(None)
        self._forget_checks()
        self.base = base
        self.planner = planner
        self.compute = compute
        self.clock = clock
        self.max_replans = max_replans
        self.goal: Point2 | None = None
        self._plan_call: WorkerCall | None = None
        self._follower: PurePursuit | None = None
        self._replans = 0
        self._best_remaining = math.inf
        self._last_progress = 0.0
        # Where and when a wait for movers closing the way ran out (this goal's drive).
        self._waited_out: tuple[float, float, float] | None = None
        self._stalls: list[tuple[float, float, float]] = []  # where and when it stalled, likewise
        self._looked_round_at: tuple[float, float, float] | None = None  # and looked round

    def start(self, goal: Point2) -> None:
        self.goal = goal
        self._replans = 0
        self._forget_checks()
        self._request_plan()

    def _forget_checks(self) -> None:
        """What the checks remember of the last goal: a new goal (a retry from another side,
        a leaf halted mid-look) must look anew, never trust space the last one gave up on."""
        self._blocked_since: float | None = None
        # How far along the path what it replanned around lay (0: nothing planned around
        # yet): the path ahead is clear only when clear that far (braked by the plan, the
        # robot checks less of it, and planned around the same thing again on every other
        # tick: mrb-01 start 4, realistic).
        self._around_reach = 0.0
        self._moving_ahead = False  # what lies there moved in (a person)
        self._looking_since: float | None = None
        self._look_side = 0.0  # +1 turning left to look, -1 right, 0 holding still
        self._look_speed = 0.0  # the speed it was driving at when it began to look
        self._rejoin_side = 0.0  # the side it turns on the spot to when no arc passes
        self._round_since: float | None = None  # looking round since, the way being closed
        self._rounds = 0  # looks round for this goal: one, then the goal is given up
        # Where a look gave up (round a corner, behind a person): the unseen space within the
        # reach it checked from there (x, y, radius) is trusted to the map until
        # `_trusted_until`; only that: space the path reaches later is looked at when it
        # comes.
        self._trusted_disc: Disc = (0.0, 0.0, 0.0)
        self._trusted_until = -math.inf
        self._movers_since: float | None = None  # the way closed by movers since
        self._replan_at: float | None = None  # waiting for them, plan again then

    def _request_plan(self) -> None:
        pose = self.base.pose()
        start = (pose.x, pose.y)
        self._follower = None
        # Without a path nothing checks the way ahead: a base left on its last command would
        # drive on (turning, at speed) until its watchdog stopped it. Brake while planning.
        self.base.stop()
        self._speed = 0.0
        now = self.clock.now()
        self._stalls = [s for s in self._stalls if now - s[2] < STALL_MEMORY]
        by_map = tuple((x, y, TIGHT_REACH) for x, y, _ in self._stalls)
        self._plan_call = self.compute.submit(
            "planner", "plan", f"{start} -> {self.goal}", self._plan, start, self.goal, now,
            by_map,
        )  # fmt: skip

    def _plan(self, start: Point2, goal: Point2, now: float, by_map: tuple[Disc, ...] = ()) -> Plan:
        """On the prior map, or the prior map with the live layer's marks (worker thread)."""
        if self.layer is None:
            return Plan(self.planner.plan(start, goal))
        # Around everything the layer remembers, grown by the depth of its unseen far sides
        # and the arcs' UNMAPPED_MARGIN; failing that (a box in a corridor closes it so),
        # around the marks as seen, with the margin, then without it (the follower's arcs
        # may still pass where only such a gap leads on); then
        # around what stands and what it saw in the last moment (a person who walked by
        # leaves a trail of marks until they decay or a ray passes over them). Never
        # around less: a path through a box out of view leads the robot up to it to wait
        # there and plan the same path again. Failing that, around those of them seen from
        # near and seen again lately (or lying near): what was seen only from afar may be
        # a wall's edge placed through the pose error (a door 4 m down a corridor, whose
        # jamb's image closed Meeting Room A for the whole mission), what was last seen a
        # minute ago may have walked off (OUT_OF_VIEW_DOUBT), and the robot goes to look
        # (Nav2's ClearCostmapExceptRegion); near it, the follower stops before it, and the
        # plan from there counts it. Failing that, if the map has a way, around everything
        # the layer holds as seen, passing the marks away from the map SQUEEZE_PLAN_NEARER
        # nearer. Failing that the goal is out of reach. `by_map`: where it
        # stalled, the marks by the map count too (TIGHT_REACH). A fallback whose grid is
        # the last one's (nothing seen only from afar) is not planned again: building a
        # planner on the whole grid is most of a plan's cost.
        tried: np.ndarray | None = None
        for memory, unseen, standing, seen_near, margin in (
            (None, True, False, None, True),
            (None, False, False, None, True),
            (None, False, False, None, False),
            (RECENT_SECONDS, False, True, None, False),
            (RECENT_SECONDS, False, True, (*start, SEEN_NEAR), False),
        ):
            grid = self.layer.fused(
                now, within=memory, unseen=unseen, standing=standing, seen_near=seen_near,
                seen_within=OUT_OF_VIEW_DOUBT, by_map=by_map, margin=margin,
            )  # fmt: skip
            if tried is not None and np.array_equal(grid.data, tried):
                continue
            tried = grid.data
            path = GridPlanner(grid, self.planner.settings).plan(start, goal)
            if path:
                return Plan(path, margin=margin)
        if not self.planner.plan(start, goal):
            return Plan(None)
        grid, clearance = self.layer.squeeze_clearance(now, SQUEEZE_PLAN_NEARER, by_map=by_map)
        path = GridPlanner(grid, self.planner.settings, clearance=clearance).plan(start, goal)
        if path:
            return Plan(path, margin=False, nearer=True)
        # What closes the way only since a moment ago may be a person who stopped there:
        # seen still from the first frame, they stand as a box does, and the region behind
        # them was given up within a second (ws-01, realistic-navigation). Wait for it.
        # And as the last plan tried, not what was seen from afar or not seen lately.
        settled = self.layer.fused(
            now, unseen=False, fleeting=False, stood_for=MOVER_WAIT_SECONDS,
            seen_near=(*start, SEEN_NEAR), seen_within=OUT_OF_VIEW_DOUBT, by_map=by_map,
            margin=False,
        )  # fmt: skip
        movers = bool(GridPlanner(settled, self.planner.settings).plan(start, goal))
        return Plan(None, closed_by_marks=True, closed_by_movers=movers)

    def poll(self) -> DriveOutcome:
        if self._round_since is not None:
            return self._look_round()
        if self._replan_at is not None:
            return self._wait_for_movers()
        if self._plan_call is not None:
            if not self._plan_call.done():
                return DriveOutcome(Status.RUNNING, "planning")
            call, self._plan_call = self._plan_call, None
            try:
                plan = call.result()
            except Exception as exc:  # the planner raised in its worker: a failure, not a crash
                self.base.stop()
                return DriveOutcome(Status.FAILURE, f"planning failed: {type(exc).__name__}: {exc}")
            if not plan.path:
                # What closes the way walks (or a person seen walking in stands in it): wait.
                movers = plan.closed_by_movers or (plan.closed_by_marks and self._moving_ahead)
                if movers and self._movers_wait_left():
                    return self._wait_for_movers()
                if plan.closed_by_marks and not self._rounds and not self._looked_round():
                    self._round_since, self._rounds = self.clock.now(), 1
                    return self._look_round()
                self.base.stop()
                why = " (obstacles the map does not have close the way)" * plan.closed_by_marks
                return DriveOutcome(
                    Status.FAILURE,
                    f"no path to ({self.goal[0]:.2f}, {self.goal[1]:.2f}){why}",
                    way_closed=plan.closed_by_marks,
                )
            self._movers_since = None
            self._follower = PurePursuit(plan.path)
            self._followed = plan
            self._best_remaining = math.inf
            self._last_progress = self.clock.now()
        assert self._follower is not None
        self._measure_velocity()
        pose = self.base.pose()
        if self._follower.done(pose):
            self.base.stop()
            return DriveOutcome(Status.SUCCESS, "arrived")
        remaining = self._follower.remaining(pose)
        now = self.clock.now()
        if remaining < self._best_remaining - 0.05:
            self._best_remaining, self._last_progress = remaining, now
        ahead = None
        if self.layer is not None:
            ahead = self._clear_ahead(pose, now)
            if ahead is None:
                self._blocked_since, self._around_reach = None, 0.0
                self._moving_ahead = False
            elif not self._around_reach and not self._moving_ahead:
                # Something that stands, which the plan did not know of, lies on the path
                # ahead: plan around it now, once (the layer has it); if the new path meets
                # it too, slow and wait. Something that moved there (a person) is waited for.
                footprint = self.robot_radius + AHEAD_MARGIN  # from the path point to the mark
                self._around_reach = ahead + self._stopping_distance() + footprint
                self.base.stop()
                self._request_plan()
                return DriveOutcome(Status.RUNNING, "obstacle ahead, planning around it")
            elif ahead <= 0.0:
                # Waiting counts from the first stop: creeping on between stops must not
                # restart it (the robot would inch towards the obstacle for ever).
                return self._wait_or_replan(now)
        collided = self.base.health().collided
        if collided or now - self._last_progress > STALL_SECONDS:
            self.base.stop()
            if self._replans >= self.max_replans:
                return DriveOutcome(Status.FAILURE, "path blocked")
            self._replans += 1
            if not collided:
                self._stalls.append((pose.x, pose.y, now))
            # No backing up: the camera sees only ahead, and reversing into space it has not
            # seen is how robots hit things (Nav2's BackUp). Plan again from here instead.
            self._request_plan()
            what = "in contact" if collided else "stalled"
            return DriveOutcome(
                Status.RUNNING, f"{what}, replanning ({self._replans}/{self.max_replans})"
            )
        if self.layer is not None:
            unlooked = self._unlooked_ahead(pose, now)
            if unlooked is not None:
                cells, checked = unlooked
                return self._look(pose, cells, checked, now)
        self._looking_since, self._look_speed = None, 0.0
        command = self._follower.command(pose)
        linear, angular = command.linear, command.angular
        if ahead is not None and linear > 0.0:
            # Slow down when the first obstacle ahead is within twice the stopping distance.
            linear = min(linear, max(0.1, ahead))
        # The path keeps its distance from what the map and the layer have, but the arc
        # driven to rejoin it need not (after a look round, a stop, a pose correction, a
        # corner the follower cut): rejoin it slowly, or turn on the spot first.
        refused = None  # what the arc would come too near, and how near it may come
        if linear > 0.0:
            solids = self._solids_near(pose, now)  # read once for every arc tried
            limit = self._arc_limit(pose, solids)
            if self._arc_clearance(pose, linear, angular, remaining, solids) < limit:
                refused = solids, limit
                squeeze = self._squeeze(pose, linear, angular, remaining, solids)
                if squeeze is not None:
                    (linear, angular), refused = squeeze, None
        if refused is not None:
            linear, angular = self._rejoin(pose, linear, remaining, *refused)
        else:
            self._rejoin_side = 0.0
        self._speed = abs(linear)
        self.base.set_velocity(linear, angular, command.lateral)
        return DriveOutcome(Status.RUNNING, f"driving, {remaining:.1f} m to go")

    def _measure_velocity(self) -> None:
        """The base's velocity from its odometry since the last poll (not the map pose: a
        correction is no motion)."""
        odometry = getattr(self.base, "odometry", self.base.pose)()
        now = self.clock.now()
        if self._odometry is not None and now > self._odometry[0]:
            then, last = self._odometry
            dt = now - then
            heading = last.yaw + 0.5 * wrap_angle(odometry.yaw - last.yaw)
            ahead = (odometry.x - last.x) * math.cos(heading) + (odometry.y - last.y) * math.sin(
                heading
            )
            self._velocity = (ahead / dt, wrap_angle(odometry.yaw - last.yaw) / dt)
        self._odometry = (now, odometry)

    def _arc_limit(self, pose: Pose2D, solids: Solids) -> float:
        """The clearance an arc from `pose` must keep: ARC_MARGIN beyond the footprint, or
        what the robot has now if it stands closer (it may leave, never come nearer)."""
        here = float(_square_distances(np.array([[pose.x, pose.y]]), *solids, self._cell)[0])
        return min(here, self.robot_radius + ARC_MARGIN)

    def _arc_clearance(
        self,
        pose: Pose2D,
        linear: float,
        angular: float,
        remaining: float,
        solids: Solids,
    ) -> float:
        """The least clearance of the footprint's centre along the arc: driving this
        command for its braking distance (no farther than the path goes). Only that far:
        the follower steers anew every tick, and a constant arc carried farther curls into
        walls it never drives to. An arc may not come nearer a mapped obstacle or a live
        mark (those by the map's obstacles included; those away from it count
        UNMAPPED_MARGIN nearer, those on a mapped face as their bare cells) than
        `_arc_limit`."""
        length = min(remaining, linear**2 / (2.0 * DECELERATION) + 0.05)
        arc = self._arc(pose, linear, angular, length)
        return float(_square_distances(arc, *solids, self._cell).min())

    def _arc(self, pose: Pose2D, linear: float, angular: float, length: float) -> np.ndarray:
        """Positions (K, 2), every ARC_STEP s, of the base driving the command from `pose`
        for `length` m (`_ramp`)."""
        if self.limits is None:
            steps = max(1, math.ceil(length / (linear * ARC_STEP)))
            speeds, turns = np.full(steps, linear), np.full(steps, angular)
        else:
            speeds, turns = self._ramp(linear, angular, length)
        yaws = pose.yaw + np.cumsum(turns * ARC_STEP)
        xs = pose.x + np.cumsum(speeds * np.cos(yaws) * ARC_STEP)
        ys = pose.y + np.cumsum(speeds * np.sin(yaws) * ARC_STEP)
        return np.stack([xs, ys], axis=1)

    def _ramp(self, linear: float, angular: float, length: float) -> tuple[np.ndarray, np.ndarray]:
        """Speeds and turn rates, every ARC_STEP s, of a base going from the velocity it has
        to the command at its acceleration limits, until the command is reached and it has
        driven `length` m: the arc a command drives begins as the one the base was on (just
        after a turn to look, it swings on the way it turned, into what it looked away from)."""
        assert self.limits is not None
        dv = self.limits.max_linear_accel * ARC_STEP
        dw = self.limits.max_angular_accel * ARC_STEP
        v, w = self._velocity
        speeds, turns, travelled = [], [], 0.0
        while len(speeds) < ARC_HORIZON / ARC_STEP:
            v += max(-dv, min(dv, linear - v))
            w += max(-dw, min(dw, angular - w))
            speeds.append(v)
            turns.append(w)
            travelled += abs(v) * ARC_STEP
            if travelled >= length and abs(v - linear) < 1e-9 and abs(w - angular) < 1e-9:
                break
        return np.array(speeds), np.array(turns)

    def _solids_near(self, pose: Pose2D, now: float) -> Solids:
        """Centres (N, 2) of the cells an arc from `pose` could come near, the map's
        non-free cells and the live marks (by the map's obstacles too), read once; and how
        much nearer each counts (N,): UNMAPPED_MARGIN for a mark away from the map, half a
        cell less for one on a mapped obstacle's face (MARK_IN_CELL)."""
        reach = (
            self._follower.settings.max_linear**2 / (2.0 * DECELERATION)
            + 0.05
            + self.robot_radius
            + ARC_MARGIN
            + UNMAPPED_MARGIN
        )
        f = self.planner.grid.frame
        cells = math.ceil(reach / f.resolution) + 1
        row, col = f.cell_of(pose.x, pose.y)
        rows = slice(max(0, row - cells), min(f.height, row + cells + 1))
        cols = slice(max(0, col - cells), min(f.width, col + cells + 1))
        rr, cc = np.nonzero(self._mapped[rows, cols])
        mapped = f.centres_of(rr + rows.start, cc + cols.start)
        if self.layer is None:
            return mapped, np.zeros(len(mapped))
        marks = self.layer.marks_near(pose.x, pose.y, reach, now, near_map=True)
        unmapped = self.layer.away_from_map(marks)
        face_farther = np.where(self.layer.on_face(marks), -MARK_IN_CELL * self._cell, 0.0)
        nearer = np.concatenate(
            [np.zeros(len(mapped)), np.where(unmapped, UNMAPPED_MARGIN, face_farther)]
        )
        return np.concatenate([mapped, marks]), nearer

    def _squeeze(
        self, pose: Pose2D, linear: float, angular: float, remaining: float, solids: Solids
    ) -> tuple[float, float] | None:
        """Where the plan could not keep UNMAPPED_MARGIN from the marks away from the map
        (the only gap on is narrower), the follower's arc slowed to SQUEEZE_SPEED, if it
        keeps the bare clearance from them and bends no more than SQUEEZE_CURVATURE."""
        if self._followed.margin or abs(angular) > SQUEEZE_CURVATURE * linear:
            return None
        bare = (solids[0], np.minimum(solids[1], 0.0))  # the unmapped marks' margin left out
        speed = min(linear, SQUEEZE_SPEED)
        turn = angular * speed / linear  # the same curvature, slower
        if self._arc_clearance(pose, speed, turn, remaining, bare) < self._arc_limit(pose, bare):
            return None
        return speed, turn

    def _rejoin(
        self, pose: Pose2D, linear: float, remaining: float, solids: Solids, limit: float
    ) -> tuple[float, float]:
        """A command for when the follower's arc would meet something: of slower arcs that
        keep their distance, the one that ends nearest the point the follower steers for;
        with none, a turn on the spot, kept to one side until an arc passes (a side
        chosen anew every tick dithers for ever between two headings)."""
        assert self._follower is not None
        target = self._follower.path[self._follower.index]
        max_angular = self._follower.settings.max_angular
        candidates = []
        for speed in (min(linear, 0.3), min(linear, 0.15)):
            for turn in np.linspace(-max_angular, max_angular, REJOIN_TURNS):
                yaw = pose.yaw + turn * 0.5
                end = (pose.x + speed * math.cos(yaw), pose.y + speed * math.sin(yaw))
                candidates.append((math.dist(end, target), speed, float(turn)))
        # Nearest end first, and the first arc that keeps its distance taken: the choice of
        # checking all of them and taking the nearest that passes, at a fraction of the cost
        # (these ticks made the tick's p99).
        for _, speed, turn in sorted(candidates, key=lambda candidate: candidate[0]):
            if self._arc_clearance(pose, speed, turn, remaining, solids) >= limit:
                self._rejoin_side = 0.0
                return speed, turn
        if self._rejoin_side == 0.0:
            bearing = math.atan2(target[1] - pose.y, target[0] - pose.x) - pose.yaw
            self._rejoin_side = 1.0 if math.sin(bearing) >= 0.0 else -1.0
        return 0.0, self._rejoin_side * max_angular / 2.0

    def _movers_wait_left(self) -> bool:
        """Whether to wait on for movers that close the way (and plan again), counting the
        wait from the first plan they closed."""
        now, pose = self.clock.now(), self.base.pose()
        if self._movers_since is None:
            if self._waited_out is not None:
                x, y, when = self._waited_out
                if math.dist((x, y), (pose.x, pose.y)) < WAITED_SPOT and now - when < ROUND_MEMORY:
                    return False
            self._movers_since = now
        if now - self._movers_since < MOVER_WAIT_SECONDS:
            self._replan_at = now + REPLAN_SECONDS
            return True
        self._movers_since, self._waited_out = None, (pose.x, pose.y, now)
        return False

    def _wait_for_movers(self) -> DriveOutcome:
        """Stand still until it is time to plan again (frames keep coming: the rays clear
        where the person was)."""
        assert self._replan_at is not None
        now = self.clock.now()
        self.base.stop()
        self._speed = 0.0
        self._last_progress = now  # waiting is not stalling
        if now < self._replan_at:
            return DriveOutcome(Status.RUNNING, "someone in the way, waiting")
        self._replan_at = None
        self._request_plan()
        return DriveOutcome(Status.RUNNING, "planning")

    def _looked_round(self) -> bool:
        """Whether the floor round the robot was looked at lately (a look round, or the
        last goal's on this drive: its next goal from the same spot need not turn again),
        and nothing near it was seen only from afar (a door down a corridor seen closed
        from 5 m: once by it, the robot had driven past it looking ahead, the ring round it
        seen, and gave the room up without a look at the door)."""
        assert self.layer is not None
        pose, now = self.base.pose(), self.clock.now()
        if self._looked_round_at is not None:
            x, y, when = self._looked_round_at
            if math.dist((x, y), (pose.x, pose.y)) < WAITED_SPOT and now - when < ROUND_MEMORY:
                return True  # what it saw only from afar and could not see again, it cannot
        if self.layer.seen_from_afar(pose.x, pose.y, SEEN_NEAR, now):
            return False
        seen = self.layer.looked_fraction(pose.x, pose.y, ROUND_RING, now, within=ROUND_MEMORY)
        return seen >= ROUND_SEEN

    def _look_round(self) -> DriveOutcome:
        """Turn once on the spot (frames keep coming: rays clear what has gone and mark
        what stands), then plan again."""
        assert self._round_since is not None
        now = self.clock.now()
        self._speed = 0.0
        if now - self._round_since < ROUND_SECONDS:
            self.base.set_velocity(0.0, LOOK_TURN_RATE)
            return DriveOutcome(Status.RUNNING, "no way past what it sees: looking round")
        self._round_since = None
        pose = self.base.pose()
        self._looked_round_at = (pose.x, pose.y, now)
        self._request_plan()
        return DriveOutcome(Status.RUNNING, "looked round, planning again")

    def _wait_or_replan(self, now: float) -> DriveOutcome:
        """Something is on the path ahead: stop, wait (longer for what moved there: people
        walk on), then plan around it with the live layer. The wait ends by itself once
        the rays see the way clear. Where no way passes a person, the drive waits for them
        (`_movers_wait_left`)."""
        self.base.stop()
        self._speed = 0.0
        self._last_progress = now  # waiting is not stalling
        if self._blocked_since is None:
            self._blocked_since = now
        patience = MOVER_PASS_SECONDS if self._moving_ahead else WAIT_SECONDS
        if now - self._blocked_since < patience:
            what = "someone" if self._moving_ahead else "obstacle"
            return DriveOutcome(Status.RUNNING, f"{what} ahead, waiting")
        self._blocked_since = None
        if self._replans >= self.max_replans:
            return DriveOutcome(
                Status.FAILURE, "path blocked by an obstacle the map does not have", way_closed=True
            )
        self._replans += 1
        self._request_plan()
        what = (
            "someone ahead, planning around them"
            if self._moving_ahead
            else "obstacle ahead, planning around it"
        )
        return DriveOutcome(Status.RUNNING, f"{what} ({self._replans}/{self.max_replans})")

    def _clear_ahead(self, pose: Pose2D, now: float) -> float | None:
        """Free distance along the path before the footprint would meet a live mark, beyond
        the braking distance plus a margin (<= 0: stop now); None when nothing is in reach."""
        assert self.layer is not None and self._follower is not None
        stopping = self._stopping_distance()
        horizon = max(2.0 * stopping + 0.3, self._around_reach)
        need = self.robot_radius + AHEAD_MARGIN - SQUEEZE_PLAN_NEARER * self._followed.nearer
        # The layer is read once, round the robot, for every point checked (a tick checks
        # dozens).
        marks = self.layer.marks_near(pose.x, pose.y, horizon + need, now)
        if not len(marks):
            return None
        points, along = self._samples_ahead(pose, horizon)
        if not len(points):
            return None
        # Where the robot already stands closer than the margin (it stopped by something,
        # or a mark appeared beside it), the path may lead away or past, never closer.
        here = float(np.hypot(marks[:, 0] - pose.x, marks[:, 1] - pose.y).min())
        here = here if here <= need else math.inf
        allowed = min(need, max(self.robot_radius + 0.02, here - 0.02))
        if here < self.robot_radius:
            # Marks inside the footprint are not where the robot stands: the estimate
            # moved after they were marked (a relocalisation), or the robot would be in
            # them. Kept to the footprint's clearance, every way out was blocked and the
            # robot stood for good (mrb-07 under realistic: 800 s); it may move away.
            allowed = here - 0.02
        distances = np.hypot(
            points[:, None, 0] - marks[None, :, 0], points[:, None, 1] - marks[None, :, 1]
        ).min(axis=1)
        blocked = np.flatnonzero(distances < allowed)
        if not len(blocked):
            return None
        x, y = points[blocked[0]]
        # Once seen moving in, it stays a mover while it blocks the way: a person who has
        # stood in a door for longer than the layer's `moved_in` is still waited for.
        self._moving_ahead |= self.layer.moving_near(float(x), float(y), need, now)
        return float(along[blocked[0]]) - stopping

    def _stopping_distance(self) -> float:
        """The braking distance at the speed it drives at, and STOP_MARGIN."""
        return self._speed**2 / (2.0 * DECELERATION) + STOP_MARGIN

    def _samples_ahead(self, pose: Pose2D, horizon: float) -> tuple[np.ndarray, np.ndarray]:
        """Points on the path ahead, at most CHECK_STEP apart, up to `horizon` along it from
        the robot, and how far along each lies."""
        assert self._follower is not None
        follower = self._follower
        # Only the corners within reach are taken (a path has hundreds, a tick needs few).
        ahead = itertools.islice(follower.path, follower.index, None)
        corners = itertools.chain([(pose.x, pose.y)], ahead)
        points, along, travelled = [], [], 0.0
        for start, end in itertools.pairwise(np.asarray(c, dtype=float) for c in corners):
            length = float(math.dist(start, end))
            steps = max(1, math.ceil(length / CHECK_STEP))
            fractions = np.arange(1, steps + 1) / steps
            points.append(start + (end - start) * fractions[:, None])
            along.append(travelled + length * fractions)
            travelled += length
            if travelled > horizon:
                break
        if not points:
            return np.zeros((0, 2)), np.zeros(0)
        points_ahead, along_ahead = np.concatenate(points), np.concatenate(along)
        keep = along_ahead <= horizon
        return points_ahead[keep], along_ahead[keep]

    def _unlooked_ahead(self, pose: Pose2D, now: float) -> tuple[np.ndarray, float] | None:
        """The centres (N, 2) of the cells the footprint enters on the path ahead (its
        stopping distance and more) that no ray has passed over lately, less those a look
        that gave up left trusted, and how far from the robot the space checked reaches;
        None when all of it was seen."""
        assert self.layer is not None and self._follower is not None
        # Looking stops the robot: the space to have seen is that of the speed it drove at
        # (with the stopped robot's shorter reach it would drive on, look again, and so on
        # every other tick).
        speed = max(self._speed, self._look_speed)
        reach = max(0.5, speed**2 / (2.0 * DECELERATION) + STOP_MARGIN + 0.2)
        radius = self.robot_radius + AHEAD_MARGIN
        entered = []
        travelled, previous = 0.0, (pose.x, pose.y)
        for point in itertools.islice(self._follower.path, self._follower.index, None):
            if travelled > reach:
                break
            travelled += math.dist(previous, point)
            previous = point
            entered.append(point)
        if not entered:
            return None
        # The layer is read once, round the robot, and its cells kept where a circle round
        # a path point covers them.
        centres = np.asarray(entered, dtype=float)
        checked = float(np.hypot(centres[:, 0] - pose.x, centres[:, 1] - pose.y).max()) + radius
        found = self.layer.unlooked(pose.x, pose.y, checked, now, LOOK_SECONDS)
        if len(found):
            gaps = np.hypot(
                found[:, None, 0] - centres[None, :, 0], found[:, None, 1] - centres[None, :, 1]
            )
            found = found[gaps.min(axis=1) <= radius]
        # The footprint's own cells are free (the robot stands there), and a ring round it
        # that only a turn of 90 degrees or more would show is left to the layer's memory.
        # Behind the robot is what the circles round the path's first points reach back to,
        # not where it drives.
        near = np.hypot(found[:, 0] - pose.x, found[:, 1] - pose.y) <= radius + LOOK_RING
        found = found[~near & (np.abs(_bearings(pose, found)) < math.pi / 2)]
        if len(found) and now < self._trusted_until:
            x, y, trusted = self._trusted_disc
            found = found[np.hypot(found[:, 0] - x, found[:, 1] - y) > trusted]
        return (found, checked) if len(found) else None

    def _look(self, pose: Pose2D, cells: np.ndarray, checked: float, now: float) -> DriveOutcome:
        """Turn on the spot towards the unseen `cells` until a frame has passed over them.
        If some stay unseen that long (round a corner, behind a mapped edge or a person),
        the unseen space within the reach `checked` from here is trusted to the map for
        LOOK_SECONDS. Only that: trusting all unseen space for that long, a robot drove 5 m
        on, past a low box it had never seen, and turned into it (mrb-03 start 4,
        realistic-navigation). Not only the cells unseen at that moment either: those
        behind a standing person change as the robot turns, and it looked again and again."""
        if self._looking_since is None:
            self._looking_since, self._look_side = now, 0.0
            self._look_speed = self._speed
        if now - self._looking_since > LOOK_PATIENCE:
            self._looking_since = None
            self._trusted_disc = (pose.x, pose.y, checked)
            self._trusted_until = now + LOOK_SECONDS
            return DriveOutcome(Status.RUNNING, "could not look ahead, trusting the map")
        bearings = _bearings(pose, cells)
        # Frames come while it turns: what enters the view drops out of the unseen space.
        # Once it lies well inside the view, hold still for the next frame.
        # It keeps to one side until that side is seen (the farthest cell flips sides as it
        # turns).
        outside = bearings[np.abs(bearings) >= LOOK_IN_VIEW]
        if not np.any(np.sign(outside) == self._look_side):
            self._look_side = (
                float(np.sign(outside[np.argmax(np.abs(outside))])) if len(outside) else 0.0
            )
        angular = LOOK_TURN_RATE * self._look_side
        self._speed = 0.0
        self._last_progress = now  # looking is not stalling
        self.base.set_velocity(0.0, angular)
        return DriveOutcome(Status.RUNNING, "looking where it is about to drive")

    def cancel(self) -> None:
        if self._plan_call is not None:
            self._plan_call.cancel()
            self._plan_call = None
        self._follower = None
        self._forget_checks()
        self.base.stop()


class BaseNavigationDrive:
    """The PathDrive interface over a base that navigates by itself (`NavigatingBase`)."""

    def __init__(self, *, base: NavigatingBase, clock: Clock, timeout: float = 120.0) -> None:
        self.base = base
        self.clock = clock
        self.timeout = timeout
        self.goal: Point2 | None = None
        self._started = 0.0

    def start(self, goal: Point2) -> None:
        self.goal = goal
        pose = self.base.pose()
        # Arrive facing along the direction of travel, as a path follower would.
        heading = math.atan2(goal[1] - pose.y, goal[0] - pose.x)
        self.base.go_to(Pose2D(goal[0], goal[1], heading))
        self._started = self.clock.now()

    def poll(self) -> DriveOutcome:
        status = self.base.navigation_status()
        if status.state == NavigationState.SUCCEEDED:
            return DriveOutcome(Status.SUCCESS, "arrived")
        if status.state in (NavigationState.FAILED, NavigationState.CANCELED):
            return DriveOutcome(Status.FAILURE, f"the base's navigation gave up: {status.message}")
        if self.clock.now() - self._started > self.timeout:
            self.base.cancel_navigation()
            return DriveOutcome(
                Status.FAILURE, f"the base did not arrive within {self.timeout:g} s"
            )
        remaining = math.dist((self.base.pose().x, self.base.pose().y), self.goal or (0.0, 0.0))
        return DriveOutcome(Status.RUNNING, f"the base is navigating, {remaining:.1f} m to go")

    def cancel(self) -> None:
        self.base.cancel_navigation()
        self.base.stop()


def _bearings(pose: Pose2D, points: np.ndarray) -> np.ndarray:
    """Bearings (rad, from the heading, in [-pi, pi)) of points (N, 2) seen from `pose`."""
    bearings = np.arctan2(points[:, 1] - pose.y, points[:, 0] - pose.x) - pose.yaw
    return (bearings + math.pi) % (2.0 * math.pi) - math.pi


def _square_distances(
    points: np.ndarray, centres: np.ndarray, nearer: np.ndarray, side: float
) -> np.ndarray:
    """For each point (K, 2), a lower bound of the distance to what the grid cells of
    `side` centred at `centres` (N, 2) hold, each counted `nearer` (N,) m nearer: the
    distance to the cell grown by half a cell (the map marks a cell whose centre an obstacle
    covers, so the obstacle may reach half a cell into the free cells round it; the map's
    own clearance, quantised to whole cells, made arcs along a wall pass or fail by where in
    a cell the robot stood). inf with no cells."""
    if not len(centres):
        return np.full(len(points), math.inf)
    dx = np.maximum(np.abs(points[:, None, 0] - centres[None, :, 0]) - side, 0.0)
    dy = np.maximum(np.abs(points[:, None, 1] - centres[None, :, 1]) - side, 0.0)
    return (np.hypot(dx, dy) - nearer[None, :]).min(axis=1)
