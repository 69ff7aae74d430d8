"""The live obstacle layer: a rolling grid around the robot, marked from depth and cleared
by ray tracing through free space (Nav2's obstacle layer), with marks that decay so a
person who walked away stops blocking. The planner plans on the prior map plus this layer;
the path follower checks the path ahead against it every tick."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from nava3_bt.frames import Pose2D
from nava3_bt.mapping.grid import FREE, OCCUPIED, OccupancyGrid
from nava3_bt.navigation.depth_points import DepthPoints

Disc = tuple[float, float, float]  # x, y, radius (m)
PRIOR_MARGIN = 0.2  # m around mapped obstacles where a mark is the map's own obstacle
# m: a mark whose top stands this far above the lowest ray passing over it, short of that
# ray's hit, would have been hit: it is not there (seen from elsewhere through another
# pose error, or gone).
SEEN_THROUGH = 0.05
# m round the robot within which a mark is never doubted for being old: a low box there is
# below the camera's lowest ray (a camera 1 m up, 10 degrees down, sees 0.3 m high from
# 1.1 m on) and cannot be seen again from where the robot stands.
BESIDE = 1.2
HELD_FRAMES = 2  # a mark seen in one frame only may be stereo noise at an edge: not held
# m: only a mark seen from this near (where a 2 degree yaw error places it about 0.1 m
# off) is held beside the camera or lasts as a low thing seen whole: a box's far top edge
# seen in two frames from 4.4 m, 0.2 m off the box (a pose error of 0.07 m), lasted three
# minutes as a low thing and, held once the robot stood by it, closed a corridor to the
# balcony for the whole mission (bal-02, realistic-navigation). A real one is seen again
# from nearer on the way in.
SEEN_WHOLE_RANGE = 3.0
LOW_MARGIN = 0.1  # m below the band's top and the camera (asked when marked): seen whole
# m more that both the planner and the follower's arcs keep from the live marks away from
# the map (an unmapped box, a bag, a person): the layer holds only the faces the camera
# saw, and the corner of a box turned away or the side of a bag passed by is not there. At
# 0.02 m, 8 of 250 realistic-navigation episodes (b26) touched such a thing beside the robot
# while the layer had it. One margin for both: kept by the arcs alone, a gap the planner
# passed at its own clearance left the follower 5 mm to track it by, and the robot stalled
# there, turning, until it gave the goal up (bal-05, mra-04, realistic-navigation). But the
# planner falls back to its bare clearance where only such a gap leads on: kept always, the
# margin closed the ways between a meeting room's chairs and boxes that the follower passed
# (mrb-10, mra-09). Not for the map's own obstacles (the planner keeps only 0.1 m from them:
# a wider margin refused the paths it planned through doors).
UNMAPPED_MARGIN = 0.05
# s: a lasting mark (what stands, or a thing seen whole and low) that rays passing over it
# cleared without seeing the floor there is still kept from by the follower's checks this
# long (`marks_near`; not by the planner). Rays grazing a face through the pose error pass
# just over its corner: a chair's corner seen in 17 frames was cleared so by one frame and
# touched 2.3 s later (tea-09, realistic). Seen again, it is marked again; the floor seen
# free there clears the doubt at once.
DOUBT_SECONDS = 4.0


@dataclass(frozen=True)
class LayerMarks:
    """The layer's per-cell memory (arrays on the prior grid's lattice), replaced whole."""

    seen_at: np.ndarray  # last time seen occupied (-inf: never)
    frames: np.ndarray  # frames it was seen occupied in since it was last seen free
    free_at: np.ndarray  # last time a ray showed its floor free
    # Last time a ray passed over it from the camera (floor seen or not): nothing tall
    # stood there then. What the follower may drive into (the camera sees only ahead).
    looked_at: np.ndarray
    top: np.ndarray  # the highest hit in it since it was last seen free (m; -inf: none)
    # The nearest the camera was to it when it was seen occupied, since it was last seen
    # free (m; inf: never): a mark seen only from afar may be a wall's edge placed through
    # the yaw error times the range (and stereo's depth error grows with the range squared).
    seen_from: np.ndarray
    # When what is seen there now was first seen (since the mark last lapsed or was seen
    # free; -inf: never): a person who stopped in a door a moment ago stands as still as a
    # box, and only time tells them apart.
    first_seen: np.ndarray
    # Last time the mark lay within BESIDE of the camera, below its lowest ray (-inf:
    # never): the camera cannot see it again from there, so its age stops. A box's edge
    # cells seen in a few frames lapsed while the robot waited beside it for a person, and
    # it then drove into them.
    held_at: np.ndarray
    # Whether, since it was last seen free or lapsed, a ray passed over it in a frame that
    # hit it, and all it showed stood lower than the camera: the camera saw its top
    # (`ObstacleLayer._seen_whole_and_low`).
    seen_over: np.ndarray
    # When rays passing over a lasting mark cleared it without seeing the floor there
    # (-inf: never, or the floor seen free since): DOUBT_SECONDS.
    doubted_at: np.ndarray

    @classmethod
    def empty(cls, shape: tuple[int, int]) -> LayerMarks:
        never = np.full(shape, -np.inf, dtype=np.float64)
        return cls(
            never, np.zeros(shape, dtype=np.uint8), never.copy(), never.copy(),
            np.full(shape, -np.inf, dtype=np.float32), np.full(shape, np.inf, dtype=np.float32),
            never.copy(), never.copy(), np.zeros(shape, dtype=bool), never.copy(),
        )  # fmt: skip

    def copy(self) -> LayerMarks:
        return LayerMarks(
            self.seen_at.copy(), self.frames.copy(), self.free_at.copy(), self.looked_at.copy(),
            self.top.copy(), self.seen_from.copy(), self.first_seen.copy(), self.held_at.copy(),
            self.seen_over.copy(), self.doubted_at.copy(),
        )  # fmt: skip


@dataclass(frozen=True)
class LayerSettings:
    size: float = 10.0  # m, side of the rolling window around the robot
    resolution: float = 0.05  # m per cell (the prior map's)
    decay: float = 12.0  # s a mark lasts without being seen again
    # A cell marked in this many frames is something that stands: it lasts `static_decay` s
    # out of view, since a low box next to the robot is below the camera's lowest ray and
    # cannot be seen again there. A person walking by marks a cell of their front for a
    # second at most (five frames at 5 Hz): at 3 frames a passer-by seen where the floor had
    # not been seen free counted as standing, and their trail closed doors for minutes.
    # Seen free again (a ray through it), any mark is cleared at once.
    static_frames: int = 8
    static_decay: float = 180.0
    # s: a mark on floor seen free this recently moved there (a person walking or standing
    # a moment): it never counts as standing, however many frames see it.
    moved_in: float = 15.0
    band: tuple[float, float] = (0.08, 1.4)  # heights that block: above the floor's noise
    # m: a camera sees an obstacle's near face only; what lies behind it is planned around
    # as if the obstacle were this much deeper (passing it, its side is out of view).
    unseen_depth: float = 0.3


class ObstacleLayer:
    """Marks in map coordinates on a fixed lattice aligned with the prior grid's cells."""

    def __init__(self, prior: OccupancyGrid, settings: LayerSettings | None = None) -> None:
        self.prior = prior
        self.settings = settings or LayerSettings()
        self.frame = prior.frame
        self.marks = LayerMarks.empty((self.frame.height, self.frame.width))
        self.updates = 0
        # Marks this close to a mapped obstacle are that obstacle seen through a pose error:
        # the prior map has it already, and counting it twice would narrow every door.
        grow = max(1, round(PRIOR_MARGIN / self.frame.resolution))
        self.near_prior = ndimage.binary_dilation(prior.data == OCCUPIED, iterations=grow)
        # The map's non-free cells and those touching them: a mark there is the map's own
        # face, seen inside the cell beside it (`on_face`).
        self._faces = ndimage.binary_dilation(prior.data != FREE, structure=np.ones((3, 3), bool))

    def update(self, points: DepthPoints, now: float) -> None:
        self.swap(self.updated(points, now))

    def swap(self, marks: LayerMarks) -> None:
        """Take the marks `updated` computed (on the tick: readers never see half a frame)."""
        self.marks = marks
        self.updates += 1

    def move(self, by: Pose2D) -> None:
        """Move every mark by the rigid motion `by` (a map point p goes to `by` composed with
        p), nearest cell; on the tick, with no frame in flight. Not an update."""
        f = self.frame
        rows, cols = np.mgrid[0 : f.height, 0 : f.width]
        x = f.origin_x + (cols + 0.5) * f.resolution
        y = f.origin_y + (rows + 0.5) * f.resolution
        # Each cell takes the mark of the cell `by` moves onto it.
        back = by.inverse()
        c, s = math.cos(back.yaw), math.sin(back.yaw)
        from_rows, from_cols, inside = self._cells_in_grid(
            (back.x + c * x - s * y).ravel(), (back.y + s * x + c * y).ravel()
        )
        moved = LayerMarks.empty(self.marks.seen_at.shape)
        for field in dataclasses.fields(LayerMarks):
            getattr(moved, field.name).reshape(-1)[inside] = getattr(self.marks, field.name)[
                from_rows, from_cols
            ]
        self.marks = moved

    def updated(self, points: DepthPoints, now: float) -> LayerMarks:
        """The marks after one frame, as new arrays (so a worker can compute them while the
        tick keeps reading the old ones): clear along every bearing up to where free space
        ends, then mark the hits."""
        marks = self.marks.copy()
        seen_at, frames, free_at = marks.seen_at, marks.frames, marks.free_at
        f = self.frame
        half = self.settings.size / 2.0
        ox, oy = points.origin
        if points.free_ends.size:
            steps = np.arange(0.0, half, f.resolution)
            lengths, xs, ys = self._along_rays(points.origin, points.free_ends, steps)
            # Sample each ray up to two cells short of its end: the end may be the obstacle,
            # and a pose estimate a few centimetres off from frame to frame would otherwise
            # clear an obstacle's edge cells every other frame (it would look as if moving).
            looked = steps[None, :] < (lengths[:, None] - 2 * f.resolution)
            inside = looked & (steps[None, :] >= points.free_starts[:, None])
            rows, cols, ok = self._cells_in_grid(xs[looked], ys[looked])
            marks.looked_at[rows, cols] = now
            floor_seen = inside[looked][ok]
            # Nearer than the floor seen, a mark is cleared only if it stands tall enough
            # for the rays passing over it to have hit it (a low box beside the robot
            # stays; a box's image from another pose error, or a person gone, does not).
            lowest = points.camera_height + steps[None, :] * points.low_slopes[:, None]
            contradicted = ~floor_seen & (
                marks.top[rows, cols] >= lowest[looked][ok] + SEEN_THROUGH
            )
            self._clear_doubting(marks, rows[contradicted], cols[contradicted], now)
            rows, cols = rows[floor_seen], cols[floor_seen]
            self._clear(marks, rows, cols)
            free_at[rows, cols] = now
            marks.doubted_at[rows, cols] = -np.inf
            self._clear_seen_over(marks, points, lengths, steps, now)
        if points.obstacles.size:
            ranges = np.hypot(points.obstacles[:, 0] - ox, points.obstacles[:, 1] - oy)
            near = ranges <= half
            hits = points.obstacles[near]
            rows, cols, ok = self._cells_in_grid(hits[:, 0], hits[:, 1])
            # Once per cell however many points hit it, with the highest of them.
            flat = rows * f.width + cols
            order = np.argsort(flat, kind="stable")
            flat = flat[order]
            first = np.flatnonzero(np.r_[True, flat[1:] != flat[:-1]])
            highest = np.maximum.reduceat(points.obstacle_heights[near][ok][order], first)
            over = np.logical_or.reduceat(points.obstacle_seen_over[near][ok][order], first)
            nearest = np.minimum.reduceat(ranges[near][ok][order], first).astype(np.float32)
            rows, cols = flat[first] // f.width, flat[first] % f.width
            # A mark that had lapsed starts its height afresh (a low box where a person
            # once stood must not count as tall).
            lapsed = ~self._holds(marks, (rows, cols), now)
            marks.top[rows, cols] = np.maximum(
                np.where(lapsed, -np.inf, marks.top[rows, cols]), highest
            )
            # Seen over, and lower than the camera: a person in view reaches the camera's
            # own height at any range (its level ray meets them), and the edge of one seen
            # near, where a column's upper rays pass beside their head, was taken for low
            # (mrb-04: the marks of a person who had walked on were waited for).
            seen_over = np.where(lapsed, False, marks.seen_over[rows, cols]) | over
            low = marks.top[rows, cols] < points.camera_height - LOW_MARGIN
            marks.seen_over[rows, cols] = seen_over & low
            marks.seen_from[rows, cols] = np.minimum(
                np.where(lapsed, np.inf, marks.seen_from[rows, cols]), nearest
            )
            marks.first_seen[rows, cols] = np.where(lapsed, now, marks.first_seen[rows, cols])
            seen_at[rows, cols] = now
            moved = (now - free_at[rows, cols]) <= self.settings.moved_in
            # A mark that lapsed counts its frames afresh, as its height (many passers-by
            # over an hour are not one thing that stands).
            frames[rows, cols] = np.where(
                moved | lapsed, 1, np.minimum(frames[rows, cols], 254) + 1
            )
        self._hold_beside(marks, points, now)
        return marks

    def _hold_beside(self, marks: LayerMarks, points: DepthPoints, now: float) -> None:
        """Stop the age of the marks within BESIDE of the camera that stand lower than its
        lowest ray there: no look from here can renew them, and only a ray through them
        (the floor seen free) clears them. Taller ones age as before (out of view beside
        the robot they are mostly people, and held they kept doors closed)."""
        if not points.low_slopes.size:
            return
        origin = points.origin
        rows, cols = self._window(*origin, BESIDE)
        if rows.start >= rows.stop or cols.start >= cols.stop:
            return
        distance = self._distances(*origin, rows, cols)
        lowest = points.camera_height + distance * float(points.low_slopes.min())
        held = marks.held_at[rows, cols]  # a view: written through
        hold = (distance <= BESIDE) & (marks.top[rows, cols] < lowest + SEEN_THROUGH)
        # Not by the map's obstacles (those are the map's own, seen through the pose error;
        # held, they closed the last gap to a target on a table, mrb-07), nor one frame's
        # mark (stereo noise at an edge), nor one seen only from afar (SEEN_WHOLE_RANGE).
        hold &= ~self.near_prior[rows, cols] & (marks.frames[rows, cols] >= HELD_FRAMES)
        hold &= marks.seen_from[rows, cols] <= SEEN_WHOLE_RANGE
        hold &= self._holds(marks, (rows, cols), now)
        held[hold] = now

    def _clear_seen_over(
        self,
        marks: LayerMarks,
        points: DepthPoints,
        lengths: np.ndarray,
        steps: np.ndarray,
        now: float,
    ) -> None:
        """Behind each bearing's nearest hit, clear the marks that stand taller than the
        lowest ray passing over it, short of that ray's return: the ray would have hit them
        (a person who stood in a door behind a chair, gone since; the free space of a
        virtual scan ends at the chair, and their marks closed the door for minutes)."""
        over = np.isfinite(points.over_slopes)
        if not over.any():
            return
        cell = self.frame.resolution
        reach, xs, ys = self._along_rays(points.origin, points.over_ends[over], steps)
        # From two cells past the nearest hit (its own surface), to two short of the return.
        between = (steps[None, :] > lengths[over][:, None] + 2 * cell) & (
            steps[None, :] < reach[:, None] - 2 * cell
        )
        heights = points.camera_height + steps[None, :] * points.over_slopes[over][:, None]
        rows, cols, ok = self._cells_in_grid(xs[between], ys[between])
        passed_under = marks.top[rows, cols] >= heights[between][ok] + SEEN_THROUGH
        self._clear_doubting(marks, rows[passed_under], cols[passed_under], now)

    @staticmethod
    def _along_rays(
        origin: tuple[float, float], ends: np.ndarray, steps: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The planar length of each ray from `origin` to `ends` (N, 2), and the x and y
        (N, len(steps)) of the points `steps` m along each."""
        ox, oy = origin
        lengths = np.hypot(ends[:, 0] - ox, ends[:, 1] - oy)
        fractions = steps[None, :] / np.maximum(lengths[:, None], 1e-6)
        return lengths, ox + (ends[:, 0:1] - ox) * fractions, oy + (ends[:, 1:2] - oy) * fractions

    def _clear_doubting(
        self, marks: LayerMarks, rows: np.ndarray, cols: np.ndarray, now: float
    ) -> None:
        """Clear marks that rays passed over without seeing the floor there; the lasting
        ones among them stay doubted for the follower (DOUBT_SECONDS)."""
        where = (rows, cols)
        lasting = self._stands(marks, where) | self._seen_whole_and_low(marks, where)
        lasting &= self._holds(marks, where, now)
        marks.doubted_at[rows[lasting], cols[lasting]] = now
        self._clear(marks, rows, cols)

    @staticmethod
    def _clear(marks: LayerMarks, rows: np.ndarray, cols: np.ndarray) -> None:
        marks.seen_at[rows, cols] = -np.inf
        marks.frames[rows, cols] = 0
        marks.top[rows, cols] = -np.inf
        marks.seen_from[rows, cols] = np.inf
        marks.first_seen[rows, cols] = -np.inf
        marks.held_at[rows, cols] = -np.inf
        marks.seen_over[rows, cols] = False

    def _cells_in_grid(
        self, xs: np.ndarray, ys: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The cells of the points that fall in the grid, and which points those are."""
        f = self.frame
        cols = np.floor((xs - f.origin_x) / f.resolution).astype(np.int64)
        rows = np.floor((ys - f.origin_y) / f.resolution).astype(np.int64)
        ok = (rows >= 0) & (rows < f.height) & (cols >= 0) & (cols < f.width)
        return rows[ok], cols[ok], ok

    def _live(self, now: float, rows: slice | None = None, cols: slice | None = None) -> np.ndarray:
        """Cells whose mark still holds: seen recently, or standing and seen within the
        static memory."""
        return self._holds(self.marks, (rows or slice(None), cols or slice(None)), now)

    def _holds(self, marks: LayerMarks, where: tuple, now: float) -> np.ndarray:
        """Whether the marks of the cells `where` (rows, cols: slices or index arrays)
        still hold at `now`: seen (or held beside the camera) within the decay time, or
        standing or seen whole and low, and seen within the static memory. A low bag seen
        in a few frames in passing is below the camera's lowest ray when the robot comes
        back by it, and its marks lapsed before (ws-10)."""
        age = now - np.maximum(marks.seen_at[where], marks.held_at[where])
        lasts = self._stands(marks, where) | self._seen_whole_and_low(marks, where)
        return (age <= self.settings.decay) | (lasts & (age <= self.settings.static_decay))

    def _stands(self, marks: LayerMarks, where: tuple = (slice(None), slice(None))) -> np.ndarray:
        """Whether the marks of the cells `where` are of something that stands: seen in
        `static_frames` frames (a person walking by is in view a second at most)."""
        return marks.frames[where] >= self.settings.static_frames

    def _seen_whole_and_low(self, marks: LayerMarks, where: tuple) -> np.ndarray:
        """Whether the marks of the cells `where` are of a thing, not a person: seen in
        HELD_FRAMES frames, from within SEEN_WHOLE_RANGE, with the camera seeing over it,
        lower than the band's top by LOW_MARGIN and lower than the camera by as much, asked
        when the mark is made in `updated` (a person seen near fills the image to its top,
        and seen from afar reaches above the band). Such marks last as standing ones do,
        but count in plans as what they are, seen a moment only (a box seen so closed a
        tight way the robot had passed, tea-02)."""
        low = marks.seen_over[where] & (marks.top[where] <= self.settings.band[1] - LOW_MARGIN)
        return (
            low
            & (marks.frames[where] >= HELD_FRAMES)
            & (marks.seen_from[where] <= SEEN_WHOLE_RANGE)
        )

    def marked(
        self,
        now: float,
        within: float | None = None,
        *,
        standing: bool = False,
        fleeting: bool = True,
        stood_for: float = 0.0,
        seen_near: Disc | None = None,
        seen_within: float = math.inf,
        by_map: Sequence[Disc] = (),
    ) -> np.ndarray:
        """Cells seen occupied within the decay time (or `within` s), away from what the map
        already has. `standing`, with `within`: the marks of what stands (seen in
        `static_frames` frames, never on floor seen free just before) are kept while they
        hold, however long ago they were seen: only what moved there lapses sooner.
        `fleeting=False`: only the marks of what stands (no person walking, nothing seen
        for the first time a moment ago); with `stood_for`, only those first seen at least
        that many seconds ago (a person who stopped a moment ago stands too). `seen_near`
        (x, y, reach): only the marks seen from within `reach` of the camera or lying
        within `reach` of (x, y), and with `seen_within`, of those only the ones seen again
        in the last `seen_within` s, but for those within BESIDE of (x, y). `by_map`: in
        these discs the marks by the map's obstacles count too (furniture moved into a
        gap: seen from there, they are where the camera saw them)."""
        if standing and within is None:
            raise ValueError("standing keeps marks beyond `within`: give `within` with it")
        if stood_for and fleeting:
            raise ValueError("stood_for picks among what stands: give fleeting=False with it")
        live = self._live(now)
        stands = self._stands(self.marks)
        if within is not None:
            # Held beside the camera counts as seen: no look from here can renew it.
            recent = (now - np.maximum(self.marks.seen_at, self.marks.held_at)) <= within
            if standing:
                recent |= stands
            live &= recent
        if not fleeting:
            live &= stands & ((now - self.marks.first_seen) >= stood_for)
        if seen_near is not None:
            x, y, reach = seen_near
            trusted = (self.marks.seen_from <= reach) | self._disc(x, y, reach)
            if math.isfinite(seen_within):
                trusted &= (now - self.marks.seen_at) <= seen_within
                trusted |= self._disc(x, y, min(reach, BESIDE))
            live &= trusted
        away = ~self.near_prior
        for disc in by_map:
            away |= self._disc(*disc)
        return live & away

    def _disc(self, x: float, y: float, reach: float) -> np.ndarray:
        """The cells whose centres lie within `reach` of (x, y), as a mask of the grid."""
        mask = np.zeros((self.frame.height, self.frame.width), dtype=bool)
        rows, cols = self._window(x, y, reach)
        mask[rows, cols] = self._distances(x, y, rows, cols) <= reach
        return mask

    def _distances(self, x: float, y: float, rows: slice, cols: slice) -> np.ndarray:
        """The distance from (x, y) of each cell centre of the window (rows, cols)."""
        rr, cc = np.ogrid[rows, cols]
        centres_x = self.frame.origin_x + (cc + 0.5) * self.frame.resolution
        centres_y = self.frame.origin_y + (rr + 0.5) * self.frame.resolution
        return np.hypot(centres_x - x, centres_y - y)

    def fused(
        self,
        now: float,
        within: float | None = None,
        unseen: bool = True,
        *,
        standing: bool = False,
        fleeting: bool = True,
        stood_for: float = 0.0,
        seen_near: Disc | None = None,
        seen_within: float = math.inf,
        by_map: Sequence[Disc] = (),
        margin: bool = True,
    ) -> OccupancyGrid:
        """The prior map with the live marks drawn in: what the planner plans on. `unseen`:
        grow the marks by the unseen depth (their far sides were not seen); `margin`: grow
        those away from the map by UNMAPPED_MARGIN more; `within`, `standing`, `fleeting`,
        `stood_for`, `seen_near`, `seen_within` and `by_map` as in `marked`."""
        data = self.prior.data.copy()
        grow = round(self.settings.unseen_depth / self.frame.resolution) if unseen else 0
        # At least the arcs' margin: on a coarser map, a whole cell.
        extra = math.ceil(UNMAPPED_MARGIN / self.frame.resolution - 1e-9) if margin else 0
        marked = self.marked(
            now, within, standing=standing, fleeting=fleeting, stood_for=stood_for,
            seen_near=seen_near, seen_within=seen_within, by_map=by_map,
        )  # fmt: skip
        if marked.any():
            # The marks by the map's obstacles (counted where the robot stalled) are the
            # map's faces: the planner's own margin from the map is enough for them.
            # Grown by `extra` first, then all by `grow`: one dilation of the whole grid.
            away = marked & ~self.near_prior
            if extra > 0 and away.any():
                marked |= ndimage.binary_dilation(away, iterations=extra)
            if grow > 0:
                marked = ndimage.binary_dilation(marked, iterations=grow)
        data[marked] = OCCUPIED
        return OccupancyGrid(data=data, frame=self.frame)

    def squeeze_clearance(
        self, now: float, farther: float, *, by_map: Sequence[Disc] = ()
    ) -> tuple[OccupancyGrid, np.ndarray]:
        """The prior map with every live mark drawn in as seen (`fused(unseen=False,
        margin=False)`), and its clearance with the marks away from the map counted
        `farther` m farther than they are (for GridPlanner): a plan on it passes them that
        much nearer than the planner's clearance, and the map's obstacles no nearer."""
        grid = self.fused(now, unseen=False, by_map=by_map, margin=False)
        away = self.marked(now, by_map=by_map) & ~self.near_prior
        if not away.any():
            return grid, grid.clearance
        rest = grid.data.copy()
        rest[away] = FREE  # cells away from the map: free on the prior
        resolution = self.frame.resolution
        from_map = ndimage.distance_transform_edt(rest == FREE) * resolution
        from_marks = ndimage.distance_transform_edt(~away) * resolution + farther
        return grid, np.minimum(from_map, from_marks)

    def _window(self, x: float, y: float, reach: float) -> tuple[slice, slice]:
        """The square of cells within `reach` of (x, y), clipped to the grid."""
        f = self.frame
        cells = math.ceil(reach / f.resolution)
        col = int((x - f.origin_x) / f.resolution)
        row = int((y - f.origin_y) / f.resolution)
        return (
            slice(max(0, row - cells), min(f.height, row + cells + 1)),
            slice(max(0, col - cells), min(f.width, col + cells + 1)),
        )

    def _centres(self, mask: np.ndarray, rows: slice, cols: slice) -> np.ndarray:
        """Map coordinates (N, 2) of the centres of the cells set in `mask`, a window of
        the grid."""
        rr, cc = np.nonzero(mask)
        return self.frame.centres_of(rr + rows.start, cc + cols.start)

    def moving_near(self, x: float, y: float, radius: float, now: float) -> bool:
        """Whether most live marks within `radius` of (x, y) lie on floor seen free moments
        before (something that moved there: wait for it rather than plan around it). Most,
        not any: a box's edge cells hold floor too, seen beside it from afar, and one such
        cell made every unmapped box a person to wait for."""
        rows, cols = self._window(x, y, radius)
        live = self._live(now, rows, cols) & ~self.near_prior[rows, cols]
        moved = (now - self.marks.free_at[rows, cols]) <= self.settings.moved_in
        return bool(2 * (live & moved).sum() > live.sum())

    def seen_from_afar(
        self, x: float, y: float, reach: float, now: float, *, farther: float = 1.0
    ) -> bool:
        """Whether a live mark within `reach` of (x, y), away from the map, was seen only
        from more than `farther` m beyond `reach` (the robot has come near it since: a look
        would show it again, or clear it; the camera stands off the robot's centre)."""
        rows, cols = self._window(x, y, reach)
        live = self._live(now, rows, cols) & ~self.near_prior[rows, cols]
        live &= self.marks.seen_from[rows, cols] > reach + farther
        if not live.any():
            return False
        centres = self._centres(live, rows, cols)
        return bool((np.hypot(centres[:, 0] - x, centres[:, 1] - y) <= reach).any())

    def clearance(
        self, x: float, y: float, reach: float, now: float, *, near_map: bool = False
    ) -> float:
        """Distance from (x, y) to the nearest live mark, looked for within `reach` (inf
        when none is that close). `near_map`: marks by mapped obstacles count too (moved
        furniture, a wall seen through a pose error: where the robot stands, they are
        where the camera saw them)."""
        rows, cols = self._window(x, y, reach)
        if rows.start >= rows.stop or cols.start >= cols.stop:
            return math.inf
        window = self._live(now, rows, cols)
        if not near_map:
            window &= ~self.near_prior[rows, cols]
        if not window.any():
            return math.inf
        centres = self._centres(window, rows, cols)
        nearest = float(np.hypot(centres[:, 0] - x, centres[:, 1] - y).min())
        return nearest if nearest <= reach else math.inf

    def marks_near(
        self, x: float, y: float, reach: float, now: float, *, near_map: bool = False
    ) -> np.ndarray:
        """Centres (N, 2) of the live marks within the square of half-side `reach` round
        (x, y), and of those doubted lately (DOUBT_SECONDS): one read of the layer for many
        distance checks (the follower's: the path ahead, its arcs, each tick). `near_map`
        as in `clearance`."""
        rows, cols = self._window(x, y, reach)
        if rows.start >= rows.stop or cols.start >= cols.stop:
            return np.zeros((0, 2))
        window = self._live(now, rows, cols)
        window |= (now - self.marks.doubted_at[rows, cols]) <= DOUBT_SECONDS
        if not near_map:
            window &= ~self.near_prior[rows, cols]
        return self._centres(window, rows, cols)

    def away_from_map(self, points: np.ndarray) -> np.ndarray:
        """Whether each point (N, 2) of the grid lies away from the map's obstacles (beyond
        PRIOR_MARGIN of them: not the map's own obstacle seen through a pose error)."""
        rows, cols, inside = self._cells_in_grid(points[:, 0], points[:, 1])
        away = np.ones(len(points), dtype=bool)  # off the grid: nothing of the map is there
        away[inside] = ~self.near_prior[rows, cols]
        return away

    def on_face(self, points: np.ndarray) -> np.ndarray:
        """Whether each point (N, 2) lies in a non-free cell of the map or one touching it:
        a mark there is where depth saw the map's own face."""
        rows, cols, inside = self._cells_in_grid(points[:, 0], points[:, 1])
        face = np.zeros(len(points), dtype=bool)
        face[inside] = self._faces[rows, cols]
        return face

    def unlooked(self, x: float, y: float, radius: float, now: float, within: float) -> np.ndarray:
        """Centres (N, 2) of the free cells within `radius` of (x, y) that no ray has passed
        over for `within` s (what the map has and what is marked are known already)."""
        rows, cols = self._window(x, y, radius)
        if rows.start >= rows.stop or cols.start >= cols.stop:
            return np.zeros((0, 2))
        stale = (now - self.marks.looked_at[rows, cols]) > within
        stale &= ~self.near_prior[rows, cols] & ~self._live(now, rows, cols)
        centres = self._centres(stale, rows, cols)
        return centres[np.hypot(centres[:, 0] - x, centres[:, 1] - y) <= radius]

    def looked_fraction(
        self, x: float, y: float, ring: tuple[float, float], now: float, within: float
    ) -> float:
        """The fraction of the free floor in the ring round (x, y) that the prior map lets a
        camera at (x, y) see, which a ray passed over in the last `within` s (1.0 with no
        such floor). Floor behind a wall does not count: in a corridor it is most of the
        ring, and a robot that had just looked round turned round again for every goal."""
        inner, outer = ring
        rows, cols = self._window(x, y, outer)
        rr, cc = np.nonzero(self.prior.data[rows, cols] == FREE)
        rr, cc = rr + rows.start, cc + cols.start
        centres = self.frame.centres_of(rr, cc)
        distance = np.hypot(centres[:, 0] - x, centres[:, 1] - y)
        ring_cells = (distance >= inner) & (distance <= outer)
        rr, cc, centres = rr[ring_cells], cc[ring_cells], centres[ring_cells]
        floor = self._in_sight(x, y, centres)
        if not floor.any():
            return 1.0
        looked = (now - self.marks.looked_at[rr[floor], cc[floor]]) <= within
        return float(looked.mean())

    def _in_sight(self, x: float, y: float, targets: np.ndarray) -> np.ndarray:
        """Whether the straight line from (x, y) to each target (N, 2) crosses no
        non-free cell of the prior map (sampled every half cell)."""
        if not len(targets):
            return np.zeros(0, dtype=bool)
        f = self.frame
        longest = float(np.hypot(targets[:, 0] - x, targets[:, 1] - y).max())
        steps = max(2, math.ceil(longest / (0.5 * f.resolution)))
        along = np.linspace(0.0, 1.0, steps)[None, :]
        xs = x + (targets[:, 0:1] - x) * along
        ys = y + (targets[:, 1:2] - y) * along
        cols = np.clip(np.floor((xs - f.origin_x) / f.resolution).astype(np.int64), 0, f.width - 1)
        rows = np.clip(np.floor((ys - f.origin_y) / f.resolution).astype(np.int64), 0, f.height - 1)
        return ~(self.prior.data[rows, cols] != FREE).any(axis=1)

    def summary(self, now: float) -> dict[str, int]:
        return {"unmapped_cells": int(self.marked(now).sum()), "updates": self.updates}
