"""The localisation seam: the `map <- odom` correction the tree, planner and follower use.

    odometry    trust the base's odometry (exact in an ideal simulation)
    base        the base localises itself (the RealMan chassis reports map poses)
    depth-scan  a virtual laser scan from depth matched against the prior grid's distance
                field: a correlative search around the odometry prediction, then a local
                refinement; accepted only above a quality threshold, applied smoothly

Matching runs on the compute workers (`match_scan` is a pure function); the tick only
submits scans and blends accepted corrections in. docs/navigation.md has the parameters.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Literal, Protocol

import numpy as np
from scipy import ndimage

from nava3_bt.drivers.base import Base, BaseHealth
from nava3_bt.frames import Pose2D, wrap_angle
from nava3_bt.mapping.grid import FREE, OccupancyGrid

COARSE_POINTS = 60  # scan points used by the wide search; the refinement uses all
UNKNOWN_XY = 1.0  # m (std): the estimate before any match, and the most it can be off
UNKNOWN_YAW = 30.0  # degrees (std)
# m and degrees of odometry between two frames (0.2 s) below which the base stands still:
# summed, a real base's jitter at rest would reopen the update gate (AMCL's update_min_d).
STILL_XY = 0.002
STILL_YAW = 0.1
# A scan with enough points that lies this badly on the map at the prediction says the
# estimate is off (or the view is of what the map lacks): the variance grows by LOST_XY and
# LOST_YAW (std) per such scan, so the search widens until a match is found. Without it, an
# estimate drifted 0.5 m along the balcony while believed to 0.1 m was never found again:
# the motion prior outweighed any fit half a metre off (bal-02 under realistic, 1.9 m off at
# the end). A wrong match must still fit clearly better and agree three times to be taken.
# The position's share grows with what the base travelled in that frame, LOST_XY per
# LOST_TRAVEL: turning on the spot towards tables moved since the map was made, ten frames
# that fitted badly widened an estimate 2.5 cm off to 0.15 m, and matches fitting half the
# points then dragged it 0.3 m off into the table (tea-09 and tea-01 start 3,
# realistic-navigation). A base that has not moved cannot have lost its position.
LOST_FIT = 0.3
LOST_XY = 0.05  # m
LOST_TRAVEL = 0.1  # m: a frame at 0.5 m/s
LOST_YAW = 1.0  # degrees
# A match the motion prior placed (see DepthScanLocaliser._prior_chose): the scan alone fits
# this much better (share of points) at a pose at least this far from the one taken.
PEAK_GAIN = 0.1
PEAK_OFFSET = 0.15  # m: one and a half of the wide search's steps
# The same in heading alone, among the wide search's candidates within PEAK_OFFSET of the
# prediction (a corridor's repeats along it do not hide a heading off): the scan alone fits
# this much better at a heading further off the one taken than twice the estimate's own
# heading spread (at least a search step), and no other heading there fits about as well.
# Stricter in fit than the position's: moved chairs fit a few degrees off as well as the
# map does (at 0.1 of the points, tried in b64, 6 of 31 episodes were lost). Without it,
# look rounds at a 4.8 % angular scale error left the estimate 10 degrees off while the scan
# alone fitted 0.3-0.5 more of its points a degree from the truth, match after match, until
# the next look round put it 26 degrees off and it was lost (mrb-06, realistic-navigation).
PEAK_TURN_GAIN = 0.3
# Odometry's angular scale error, learnt from the corrections (`TurnScale`): all the heading
# the corrections take off after the first fix (blends and relocalisations), against
# odometry's signed turning, is a line whose slope is the error (ridge least squares towards
# none, with forgetting), sampled at matches only (with none, what was taken off is the
# prediction's own guess). The prediction turns by odometry's turn less that share, so look
# rounds at a 4 % error stop building up 14 degrees a turn between matches (harsh; mrb-06
# under realistic-navigation at 4.8 %). One sample per TURN_SAMPLE of signed turning, so a
# robot standing or driving straight adds none; TURN_RIDGE is (a sample's heading noise,
# 2 degrees / the error's prior spread, 3 %) squared; at most MAX_TURN_SCALE either way. The
# same for the travel was tried and not kept: along a corridor the way along is not
# observed, and slips and moved furniture are taken off along it too (3 harsh episodes:
# learnt 2-4 points off the truth, as often of the wrong sign).
TURN_SAMPLE = math.radians(30.0)
TURN_RIDGE = (math.radians(2.0) / 0.03) ** 2  # rad^2
TURN_FORGET = 0.99  # per sample: about eight panoramic turns remembered
MAX_TURN_SCALE = 0.1
# How far apart (odometry) the views must be whose matches agree on a large correction
# before it is taken (`MatchSettings.snap_agreement` of them). Turning on the spot towards a
# table moved since the map was made, five frames within 14 degrees fitted 0.74-0.83 of
# their points 0.35 m off and 0.06-0.17 at the estimate (0.1 m off the truth); taken, the
# relocalisation put the robot 0.25 m off, the marks seen a moment before inside its
# footprint, and it stood there for 800 s (mrb-07 under realistic). Views further apart
# than a third of the camera's 87 degrees, or 0.1 m, see other things.
SNAP_VIEW_XY = 0.1  # m
SNAP_VIEW_YAW = math.radians(30.0)
# Which fit elsewhere widens the search (`DepthScanLocaliser._widening`).
Widening = Literal["position", "heading"] | None


@dataclass(frozen=True)
class MatchSettings:
    search_xy: float = 0.6  # m either side of the prediction
    search_yaw: float = 20.0  # degrees either side
    step_xy: float = 0.1  # the wide search's steps; two refinements follow at 1/4 and 1/20
    step_yaw: float = 2.0
    sigma: float = 0.08  # m: how close a scan point must lie to a mapped obstacle to count
    min_points: int = 30  # fewer scan points: too little to match
    min_quality: float = 0.5  # share of scan points on the map at the best pose
    max_spread: float = 0.08  # m (std): near-best poses spread wider are not observed
    ambiguity: float = 0.02  # score below the best that still counts as near-best
    # How far an accepted correction is applied: by how much the estimate and the match are
    # each trusted (a Kalman gain). Odometry's error is a random walk in the distance and
    # angle travelled since the last correction; a match's error is that of a stale map
    # (a chair moved 0.3 m, matched, pulls the scan its way). A fixed half per update let
    # the chairs round a meeting table walk the estimate 0.15 m off within a metre, into
    # them (mrb-04, tea-06 under realistic-navigation).
    drift_xy: float = 0.05  # m per square-root metre travelled
    drift_yaw: float = 3.0  # degrees per square-root radian turned
    measurement_xy: float = 0.05  # m (std) of one match
    measurement_yaw: float = 1.5  # degrees (std)
    max_step_xy: float = 0.05  # m an accepted correction may move the estimate per update
    max_step_yaw: float = 1.5  # degrees
    snap_xy: float = 0.25  # m: a larger correction that repeats is taken whole (relocalised)
    snap_yaw: float = 5.0  # degrees
    snap_agreement: int = 3  # consecutive matches that agree before a large correction
    first_fix_quality: float = 0.8  # the first accepted match this good is taken whole
    better_fit: float = 0.15  # how much better a large correction must fit than the estimate
    prior_xy: float = 0.6  # m: odometry's own uncertainty, a prior on the search...
    prior_yaw: float = 15.0  # degrees
    # ...narrowed to the estimate's own (its variance, above) once it is localised, but no
    # narrower than this: a match 0.1 m off a well-localised estimate must fit clearly
    # better than the estimate does (chairs moved since the map was made fit as well). At
    # 0.1 m the prior outweighed the scan wherever the estimate was off unknowingly: with
    # furniture moved (`realistic`, mrb-01) the matches came out where the estimate was
    # (their errors correlated 0.97 with its), while the truth, 0.13 m off on average,
    # fitted 0.04 of the points better than them; the estimate stayed 0.10 m off.
    prior_floor_xy: float = 0.2  # m
    prior_floor_yaw: float = 3.0  # degrees
    # Odometry travel between applied corrections (AMCL's update_min_d / update_min_a): a
    # robot standing still sees the same scene again and learns nothing new, but each
    # match of it was blended in, and one waiting 45 s for a person in a corridor was
    # walked 1 m off by the person's points (mrb-04 under realistic-navigation).
    update_xy: float = 0.1  # m
    update_yaw: float = 6.0  # degrees


@dataclass(frozen=True)
class Match:
    correction: Pose2D  # map <- odom that puts the scan on the map
    quality: float  # share of scan points on mapped obstacles (0..1)
    spread: float  # m, how far near-best candidates lie from the best: ambiguity
    accepted: bool
    points: int
    jump: tuple[float, float] = (0.0, 0.0)  # m and rad between the prediction and the match
    odometry: Pose2D = field(default_factory=lambda: Pose2D(0.0, 0.0, 0.0))  # at the scan
    # How well the scan lies on the map at the prediction: a large correction must fit
    # clearly better than the estimate it replaces (repeated structure fits as well).
    predicted_quality: float = 0.0
    # Where the scan alone fits best (the wide search without the motion prior): how far
    # that lies from the pose taken, and how much better it fits than the prediction. Far
    # and clearly better, the prior chose the pose, not the scan.
    peak_offset: float = 0.0  # m
    peak_gain: float = 0.0
    peak_correction: Pose2D | None = None  # map <- odom that puts the scan there
    # Where the scan alone fits best near the prediction's position (PEAK_OFFSET), in
    # heading: how far that heading lies from the one taken (rad; 0 where other headings
    # there fit about as well), how much better it fits, and map <- odom that puts it there.
    turn_offset: float = 0.0
    turn_gain: float = 0.0
    turn_correction: Pose2D | None = None
    along_unobserved: bool = False  # a corridor: the prediction kept along it

    @property
    def pose(self) -> Pose2D:
        """The map pose the match puts the robot at when the scan was taken."""
        return self.correction.compose(self.odometry)


class DistanceField:
    """Distance (m) to the nearest obstacle surface of the prior map, the boundary between
    occupied cells and free floor, on both sides of it. A depth return lies on a surface, so
    a scan pushed inside a wall or a cabinet scores as badly as one floating in a room.

    The boundary lies half a cell from the centres either side of it, and `at` interpolates
    between centres: measured to the surface cells' centres instead, a return on a wall
    scored best pushed half a cell into it, and matches came out 3-10 cm off with exact
    odometry."""

    def __init__(self, grid: OccupancyGrid) -> None:
        self.frame = grid.frame
        occupied = grid.data > FREE
        free = grid.data == FREE
        # Cell centre to the nearest centre across the boundary, less the half cell to it;
        # signed (inside obstacles negative) so that interpolation crosses zero on it.
        to_occupied = ndimage.distance_transform_edt(~occupied)
        to_free = ndimage.distance_transform_edt(~free) if free.any() else np.full(free.shape, 1e3)
        cells = np.where(occupied, 0.5 - to_free, to_occupied - 0.5)
        self.signed = (cells * grid.frame.resolution).astype(np.float32)
        self._fits: dict[float, np.ndarray] = {}  # sigma -> per-cell fit, bordered by 0

    def fit(
        self, x: np.ndarray, y: np.ndarray, *, sigma: float, smooth: bool = False
    ) -> np.ndarray:
        """How well each point lies on a surface, exp(-(distance / sigma)^2): 0 off the map.
        `smooth`: from the distance interpolated between cell centres (`at`, for the
        refinement's small steps). Otherwise the cell's, looked up in a table made once per
        sigma: the wide search scores thousands of candidate poses per match."""
        if smooth:
            return np.exp(-((self.at(np.stack([x, y], axis=-1)) / sigma) ** 2))
        table = self._fits.get(sigma)
        if table is None:
            # A border of cells off the map: every point outside lands on it (10 m away).
            table = np.zeros((self.frame.height + 2, self.frame.width + 2), dtype=np.float32)
            table[1:-1, 1:-1] = np.exp(-((np.abs(self.signed) / sigma) ** 2))
            self._fits[sigma] = table
        f = self.frame
        cols = np.floor((x - f.origin_x) / f.resolution).astype(np.int64)
        rows = np.floor((y - f.origin_y) / f.resolution).astype(np.int64)
        np.clip(cols, -1, f.width, out=cols)
        np.clip(rows, -1, f.height, out=rows)
        return table.ravel()[(rows + 1) * (f.width + 2) + cols + 1]

    def at(self, xy: np.ndarray) -> np.ndarray:
        """The distance at each point (..., 2), interpolated between the four nearest cell
        centres (10 m off the map)."""
        f = self.frame
        u = (xy[..., 0] - f.origin_x) / f.resolution
        v = (xy[..., 1] - f.origin_y) / f.resolution
        # Centres sit at integer coordinates; off the map counts as far from everything.
        coordinates = np.stack([v.ravel() - 0.5, u.ravel() - 0.5])
        signed = ndimage.map_coordinates(self.signed, coordinates, order=1, cval=10.0)
        return np.abs(signed).reshape(xy.shape[:-1])


def match_scan(
    field: DistanceField,
    scan_base: np.ndarray,
    odom_pose: Pose2D,
    correction: Pose2D,
    settings: MatchSettings,
    *,
    prior: bool = True,
) -> Match:
    """The correction that best puts a base-frame scan (N, 2) on the map, searched around
    the current one (`correction` composed with the odometry pose is the prediction)."""
    points = len(scan_base)
    if points < settings.min_points:
        return Match(correction, 0.0, math.inf, False, points, odometry=odom_pose)
    predicted = correction.compose(odom_pose)

    def scores(
        xs: np.ndarray, ys: np.ndarray, yaws: np.ndarray, smooth: bool = True
    ) -> tuple[np.ndarray, np.ndarray]:
        """(fit, fit weighted by the motion prior) per candidate."""
        c, s = np.cos(yaws), np.sin(yaws)
        px = xs[:, None] + c[:, None] * scan_base[None, :, 0] - s[:, None] * scan_base[None, :, 1]
        py = ys[:, None] + s[:, None] * scan_base[None, :, 0] + c[:, None] * scan_base[None, :, 1]
        fit = field.fit(px, py, sigma=settings.sigma, smooth=smooth).mean(axis=1)
        # The motion prior: odometry is roughly right, so a far candidate needs a better fit
        # (repeated structure one door further is the commonest wrong match).
        offset = np.hypot(xs - predicted.x, ys - predicted.y) / settings.prior_xy
        turn = (
            np.degrees(np.abs(np.angle(np.exp(1j * (yaws - predicted.yaw))))) / settings.prior_yaw
        )
        if not prior:  # the first fix: the start pose may be off by anything in the window
            return fit, fit
        return fit, fit * np.exp(-0.5 * (offset**2 + turn**2))

    def grid(centre: Pose2D, half_xy: float, step_xy: float, half_yaw: float, step_yaw: float):
        offsets = np.arange(-half_xy, half_xy + 1e-9, step_xy)
        turns = np.radians(np.arange(-half_yaw, half_yaw + 1e-9, step_yaw))
        gx, gy, gt = np.meshgrid(offsets, offsets, turns, indexing="ij")
        return centre.x + gx.ravel(), centre.y + gy.ravel(), centre.yaw + gt.ravel()

    # Correlative search, then a finer one around the best: the local refinement.
    xs, ys, yaws = grid(
        predicted, settings.search_xy, settings.step_xy, settings.search_yaw, settings.step_yaw
    )
    full = scan_base
    scan_base = full[:: max(1, len(full) // COARSE_POINTS)]  # the wide search needs fewer
    raw, coarse = scores(xs, ys, yaws, smooth=False)  # its steps are two cells: cells will do
    best = int(np.argmax(coarse))
    # Ambiguity: how the candidates that fit about as well as the best fit spread. Along a
    # featureless corridor they line up along it: that direction is not observed and must
    # not be corrected. Judged on the fit alone: weighted by the motion prior, the
    # candidates between a prediction 0.45 m off and the truth all scored alike, and the
    # way to the truth read as a corridor, never corrected.
    peak = int(np.argmax(raw))
    near = raw >= raw[peak] - settings.ambiguity
    offsets = np.stack([xs[near] - xs[peak], ys[near] - ys[peak]], axis=1)
    covariance = offsets.T @ offsets / max(1, len(offsets))
    spreads, axes = np.linalg.eigh(covariance)
    spread = float(np.sqrt(max(spreads[1], 0.0)))
    yaw_spread = float(np.sqrt(np.mean(np.square(yaws[near] - yaws[peak]))))
    centre = Pose2D(float(xs[best]), float(ys[best]), float(yaws[best]))
    scan_base = full
    for fraction in (0.25, 0.05):  # local refinement, twice
        fx, fy, fyaw = grid(
            centre,
            settings.step_xy * fraction * 4,
            settings.step_xy * fraction,
            settings.step_yaw * fraction * 4,
            settings.step_yaw * fraction,
        )
        fit, weighted = scores(fx, fy, fyaw)
        k = int(np.argmax(weighted))
        centre = Pose2D(float(fx[k]), float(fy[k]), wrap_angle(float(fyaw[k])))
        quality = float(fit[k])  # how well the scan lies on the map, prior aside
    pose = centre
    narrow = float(np.sqrt(max(spreads[0], 0.0)))
    along_unobserved = spread > settings.max_spread and narrow <= settings.max_spread
    if along_unobserved:
        # Observed across the corridor only: keep the prediction along it.
        along = axes[:, 1]
        shift = (pose.x - predicted.x) * along[0] + (pose.y - predicted.y) * along[1]
        pose = Pose2D(pose.x - shift * along[0], pose.y - shift * along[1], pose.yaw)
    if yaw_spread > math.radians(settings.search_yaw) / 2:
        pose = Pose2D(pose.x, pose.y, predicted.yaw)
    # map <- odom = pose * odom^-1
    found = pose.compose(odom_pose.inverse())
    accepted = quality >= settings.min_quality and narrow <= settings.max_spread
    jump = (pose.distance_to(predicted), abs(wrap_angle(pose.yaw - predicted.yaw)))
    at_prediction = float(
        scores(np.array([predicted.x]), np.array([predicted.y]), np.array([predicted.yaw]))[0][0]
    )
    here = int(
        np.argmin(np.hypot(xs - predicted.x, ys - predicted.y) + np.abs(yaws - predicted.yaw))
    )
    local = np.flatnonzero(np.hypot(xs - predicted.x, ys - predicted.y) <= PEAK_OFFSET)
    turn = int(local[np.argmax(raw[local])])
    rivals = local[raw[local] >= raw[turn] - settings.ambiguity]
    turn_spread = np.abs(np.angle(np.exp(1j * (yaws[rivals] - yaws[turn])))).max()
    turn_offset = abs(wrap_angle(float(yaws[turn]) - pose.yaw))
    if turn_spread > math.radians(settings.step_yaw):  # other headings fit about as well
        turn_offset = 0.0
    return Match(
        found, quality, spread, accepted, points, jump, odom_pose, at_prediction,
        peak_offset=math.hypot(float(xs[peak]) - pose.x, float(ys[peak]) - pose.y),
        peak_gain=float(raw[peak] - raw[here]),
        turn_offset=turn_offset, turn_gain=float(raw[turn] - raw[here]),
        turn_correction=Pose2D(float(xs[turn]), float(ys[turn]), float(yaws[turn])).compose(
            odom_pose.inverse()
        ),
        peak_correction=Pose2D(float(xs[peak]), float(ys[peak]), float(yaws[peak])).compose(
            odom_pose.inverse()
        ),
        along_unobserved=along_unobserved,
    )  # fmt: skip


def _agree(a: Pose2D, b: Pose2D) -> bool:
    """Two poses one correction apart or less than matching's own error."""
    return a.distance_to(b) < 0.15 and abs(wrap_angle(a.yaw - b.yaw)) < math.radians(3)


def _apart(a: Pose2D, b: Pose2D) -> bool:
    """Two odometry poses far enough apart to see different things (SNAP_VIEW_*)."""
    return a.distance_to(b) >= SNAP_VIEW_XY or abs(wrap_angle(a.yaw - b.yaw)) >= SNAP_VIEW_YAW


@dataclass
class Agreement:
    """Matches agreeing on one correction (map <- odom), counted once per view: a match
    counts only from odometry SNAP_VIEW_* apart from the last one counted, unless the
    caller lets any view count. `kind` tells apart corrections that never agree."""

    correction: Pose2D | None = None
    count: int = 0
    at: Pose2D = field(default_factory=lambda: Pose2D(0.0, 0.0, 0.0))  # odometry last counted
    kind: str = ""

    def add(self, correction: Pose2D, odometry: Pose2D, *, any_view: bool, kind: str = "") -> int:
        """Count a match's correction; how many now agree."""
        agrees = (
            self.correction is not None
            and self.kind == kind
            and _agree(self.correction.compose(odometry), correction.compose(odometry))
        )
        if not agrees:
            self.count, self.at = 1, odometry
        elif any_view or _apart(self.at, odometry):
            self.count, self.at = self.count + 1, odometry
        self.correction, self.kind = correction, kind
        return self.count

    def reset(self) -> None:
        self.correction, self.count = None, 0


class Localiser(Protocol):
    """Keeps `map <- odom`; `pose(odom)` is the map pose the executive acts on."""

    name: str

    @property
    def correction(self) -> Pose2D: ...

    @property
    def quality(self) -> float: ...

    def accept(self, match: Match) -> None: ...


class OdometryLocaliser:
    """Trust the base's pose: odometry, or a base that localises itself (`base`)."""

    def __init__(self, name: str = "odometry") -> None:
        self.name = name
        self.correction = Pose2D(0.0, 0.0, 0.0)
        self.quality = 1.0
        self.last: Match | None = None

    def accept(self, match: Match) -> None:
        self.last = match


class TurnScale:
    """Odometry's angular scale error (it turns (1 + error) x the true turn), the slope of
    the heading the corrections take off against the signed turning (TURN_SAMPLE ..)."""

    def __init__(self) -> None:
        self.error = 0.0
        self._turn = 0.0  # rad of signed odometry turning, summed
        self._taken = 0.0  # rad of heading the corrections took off, summed
        self._sampled_at = 0.0  # the turn at the last sample
        self._sums = np.zeros(5)  # weight, turn, taken, turn^2, turn x taken

    @property
    def share(self) -> float:
        """The share of odometry's turn that it adds: e / (1 + e)."""
        return self.error / (1.0 + self.error)

    def compensated(self, correction: Pose2D, odometry: Pose2D, signed: float) -> Pose2D:
        """`correction` (map <- odom) once odometry's last turn `signed` (rad) is counted
        and turned back by the share it adds, about where the robot is (about the odom
        origin a degree is a metre at 60 m)."""
        self._turn += signed
        if self.error == 0.0:  # none learnt: the correction stays bit for bit
            return correction
        here = correction.compose(odometry)
        turned_less = Pose2D(here.x, here.y, wrap_angle(here.yaw - signed * self.share))
        return turned_less.compose(odometry.inverse())

    def corrected(self, taken: float, *, matched: bool) -> None:
        """The corrections turned the estimate by `taken` (rad): sampled once odometry has
        turned TURN_SAMPLE since the last sample, at a match (`matched`) only: with nothing
        matched, what was taken off is the prediction's alone, the estimate's own guess."""
        self._taken += taken
        if not matched or abs(self._turn - self._sampled_at) < TURN_SAMPLE:
            return
        self._sampled_at = t = self._turn
        c = self._taken
        self._sums = TURN_FORGET * self._sums + np.array([1.0, t, c, t * t, t * c])
        w, st, sc, stt, stc = self._sums
        slope = (stc - st * sc / w) / (stt - st * st / w + TURN_RIDGE)
        # The corrections take off what odometry added, the share e / (1 + e) of its turn.
        share = -slope
        self.error = max(-MAX_TURN_SCALE, min(MAX_TURN_SCALE, share / (1.0 - share)))


class DepthScanLocaliser:
    name = "depth-scan"

    def __init__(self, grid: OccupancyGrid, settings: MatchSettings | None = None) -> None:
        self.settings = settings or MatchSettings()
        self.field = DistanceField(grid)
        self.correction = Pose2D(0.0, 0.0, 0.0)
        self.quality = 0.0
        self.matches = 0
        self.accepted = 0
        self.last: Match | None = None
        self._large = Agreement()  # a large correction waiting for agreement
        # A better fit the prior kept out (ditto), of kind "position" or "heading".
        self._peak = Agreement()
        self._applied = False  # whether any match has been applied
        # Whether a match's correction has been taken (the first fix, a large one, a blend):
        # until then the estimate is the start pose given.
        self.fixed = False
        # Odometry travel since the last applied match, summed match to match (at 5 Hz no
        # step wraps): the net change since then reads two whole panoramic turns as none.
        self._odometry: Pose2D | None = None
        self._travelled = 0.0  # m
        self._step = 0.0  # m the odometry moved since the frame before (`_predict`)
        self._turned = 0.0  # rad
        # The estimate's variance (m^2, rad^2): unknown at the start, so the first matches
        # count in full; it grows with the odometry travelled and shrinks at each match.
        self.variance_xy = UNKNOWN_XY**2
        self.variance_yaw = math.radians(UNKNOWN_YAW) ** 2
        self.turn_scale = TurnScale()

    @property
    def _match_variances(self) -> tuple[float, float]:
        """One match's variances (m^2, rad^2)."""
        s = self.settings
        return s.measurement_xy**2, math.radians(s.measurement_yaw) ** 2

    def search_settings(self) -> MatchSettings:
        """The settings the next match searches with: the motion prior as wide as the
        estimate is uncertain (`prior_floor_*` .. `prior_*`)."""
        s = self.settings
        r_xy, r_yaw = self._match_variances
        xy = math.sqrt(self.variance_xy + r_xy)
        yaw = math.degrees(math.sqrt(self.variance_yaw + r_yaw))
        return dataclasses.replace(
            s,
            prior_xy=min(s.prior_xy, max(s.prior_floor_xy, xy)),
            prior_yaw=min(s.prior_yaw, max(s.prior_floor_yaw, yaw)),
        )

    def _predict(self, odometry: Pose2D) -> None:
        """Odometry's error grows with what it travels, matched or not: between two
        accepted matches the search must widen (a 2 % angular scale error is 7 degrees
        per panoramic turn)."""
        last, self._odometry = self._odometry, odometry
        self._step = 0.0
        if last is None:
            return
        s = self.settings
        travelled = last.distance_to(odometry)
        signed = wrap_angle(odometry.yaw - last.yaw)
        turned = abs(signed)
        if travelled < STILL_XY and turned < math.radians(STILL_YAW):
            return  # a base standing still whose odometry jitters has not moved
        self._step = travelled
        if self._applied:  # before the first fix there is no heading to keep
            self.correction = self.turn_scale.compensated(self.correction, odometry, signed)
        self._travelled += travelled
        self._turned += turned
        self.variance_xy = min(UNKNOWN_XY**2, self.variance_xy + s.drift_xy**2 * travelled)
        self.variance_yaw = min(
            math.radians(UNKNOWN_YAW) ** 2,
            self.variance_yaw + math.radians(s.drift_yaw) ** 2 * turned,
        )

    def _prior_chose(self, match: Match) -> bool:
        """Whether the motion prior, not the scan, placed this match: the scan alone fits
        clearly better (`PEAK_GAIN`) at a pose further off than the estimate's own spread
        allows, and that pose is no corridor's ambiguity (near-best poses not spread)."""
        r_xy, _ = self._match_variances
        return (
            match.spread <= self.settings.max_spread
            and match.peak_gain >= PEAK_GAIN
            and match.peak_offset >= max(PEAK_OFFSET, 2.0 * math.sqrt(self.variance_xy + r_xy))
        )

    def _prior_turned(self, match: Match) -> bool:
        """Whether the motion prior held the heading: near the prediction's position the
        scan alone fits far better (`PEAK_TURN_GAIN`) at a heading further off than the
        estimate's own spread allows (and the wide search's step)."""
        _, r_yaw = self._match_variances
        least = max(
            math.radians(self.settings.step_yaw), 2.0 * math.sqrt(self.variance_yaw + r_yaw)
        )
        return match.turn_gain >= PEAK_TURN_GAIN and match.turn_offset > least

    def _widening(self, match: Match) -> Widening:
        """Which fit elsewhere would widen the search: "position" (`_prior_chose`, an
        accepted match only), "heading" (`_prior_turned`, accepted or not), or None."""
        if match.accepted and self._prior_chose(match):
            return "position"
        if self._prior_turned(match):
            return "heading"
        return None

    def _widened(self, match: Match, widening: Widening) -> bool:
        """Widen the search where the scan alone fits clearly better elsewhere: the
        estimate is further off than it believes. Odometry's scale error grows with the
        distance, not its root: 4 % put it 0.7 m off along a 15 m corridor while it believed
        3 cm, and the narrow motion prior kept every match at the prediction (mra-06,
        realistic-navigation). Only once three such fits agree: one view of moved chairs
        close by, turning with the heading 4 degrees off, fitted better 0.3 m off, and
        widened at once, the next matches took it (mra-07). The position's three from
        views apart (SNAP_VIEW_*), as a large correction's. A large correction found so
        still needs a clearly better fit and three agreeing matches. Likewise the heading
        alone; `widening` is `_widening(match)`."""
        if widening is None:
            # A frame that fits best at the estimate ends a heading's agreement; the
            # position's is counted over views apart and survives the frames between.
            if self._peak.kind == "heading":
                self._peak.reset()
            return False
        heading = widening == "heading"
        peak = match.turn_correction if heading else match.peak_correction
        # The position's from different views, as a large correction's (SNAP_VIEW_*); the
        # heading's rule asks a far better fit (PEAK_TURN_GAIN) instead.
        agreeing = self._peak.add(peak, match.odometry, any_view=heading, kind=widening)
        if agreeing < self.settings.snap_agreement:
            return False  # applied as usual meanwhile
        self._peak.reset()
        # Twice the offset: as wide as the offset itself, the prior still outweighed it.
        if not heading:
            wide = (2.0 * match.peak_offset) ** 2
            self.variance_xy = min(UNKNOWN_XY**2, max(self.variance_xy, wide))
            return True
        wide_yaw = (2.0 * match.turn_offset) ** 2
        self.variance_yaw = min(math.radians(UNKNOWN_YAW) ** 2, max(self.variance_yaw, wide_yaw))
        # A heading that far off has put the position off on the way: it is widened to the
        # offsets the heading's rule looked within.
        wide = (2.0 * PEAK_OFFSET) ** 2
        self.variance_xy = min(UNKNOWN_XY**2, max(self.variance_xy, wide))
        return True

    def _explained(self, match: Match) -> bool:
        """Whether the estimate's own uncertainty (two standard deviations) allows the
        match's jump: a heading 14 degrees off after two panoramic turns unmatched."""
        r_xy, r_yaw = self._match_variances
        xy, yaw = math.sqrt(self.variance_xy + r_xy), math.sqrt(self.variance_yaw + r_yaw)
        return match.jump[0] <= 2.0 * xy and match.jump[1] <= 2.0 * yaw

    def _measured(self) -> None:
        """A correction taken whole: the estimate is now as good as one match."""
        self.variance_xy, self.variance_yaw = self._match_variances

    def accept(self, match: Match) -> None:
        """Blend an accepted correction in (a smooth estimate, no jumps mid-path)."""
        applied = self._applied
        before = self.correction.compose(match.odometry)
        first_fix = self._accept(match)
        if applied and not first_fix:  # the first fix is where the robot started
            after = self.correction.compose(match.odometry)
            self.turn_scale.corrected(wrap_angle(after.yaw - before.yaw), matched=match.accepted)

    def _accept(self, match: Match) -> bool:
        """`accept`; whether it took the mission's first fix."""
        self.matches += 1
        self.last = match
        self._predict(match.odometry)
        s = self.settings
        # Unaccepted too, in heading: a prediction 10 degrees off fits too few points to be
        # accepted, and the match the prior keeps by it no better (for the position, a scan
        # that fits that badly widens the search already: LOST_FIT).
        widening = self._widening(match)
        if (
            self._applied
            and (match.accepted or widening == "heading")
            and self._widened(match, widening)
        ):
            return False
        if not match.accepted:
            lost = match.points >= s.min_points and match.predicted_quality < LOST_FIT
            if self._applied and lost:
                share = min(1.0, self._step / LOST_TRAVEL)
                self.variance_xy = min(UNKNOWN_XY**2, self.variance_xy + share * LOST_XY**2)
                self.variance_yaw = min(
                    math.radians(UNKNOWN_YAW) ** 2, self.variance_yaw + math.radians(LOST_YAW) ** 2
                )
            return False
        still = self._travelled < s.update_xy and self._turned < math.radians(s.update_yaw)
        # Standing still, a scan says nothing new of an estimate as good as a match, but
        # much to one known to be off (widened, or lost): one that stood 14 s by Meeting
        # Room B's chairs, widened to 19 degrees after fitting 0.3 of its points better 10
        # degrees off, applied nothing until it turned, and a blend of a match the motion
        # prior had kept near the estimate then narrowed it again (mrb-06).
        uncertain = (
            self.variance_xy > s.snap_xy**2 or self.variance_yaw > math.radians(s.snap_yaw) ** 2
        )
        if self._applied and still and not uncertain:
            return False  # it has not moved since the last correction: nothing new
        self._applied = True
        self._travelled = self._turned = 0.0
        large = match.jump[0] > s.snap_xy or match.jump[1] > math.radians(s.snap_yaw)
        better = match.quality - match.predicted_quality >= s.better_fit
        if large and not better:
            # The estimate fits the map about as well: another place that looks the same
            # (a second door, the next desk), not an error to correct.
            self._large.reset()
            return False
        self.accepted += 1
        self.quality = match.quality
        # A large first match is taken whole from one view only where the start pose given
        # cannot be right (it fits less than LOST_FIT of the points). A start given exactly
        # fitted 0.50-0.73 of them through a stale map's moved furniture, and single views
        # fitted 0.81-0.93 at poses 0.29-0.64 m or 8 degrees off: taken whole at once, each
        # put a robot that knew where it was off (3 of 25 episodes, realistic-navigation
        # start 1: mrb-09, tea-09, ws-09).
        lost_start = match.predicted_quality < LOST_FIT
        if (
            self.accepted == 1
            and match.quality >= s.first_fix_quality
            and better
            and (lost_start or not large)
        ):
            # The first confident match localises the robot (a start pose that is off by
            # half a metre is the commonest case): nothing earlier to stay consistent with.
            # Only if it fits clearly better than the start pose given: one that fits as
            # well is another reading of moved furniture (mrb-04: 0.24 m off from a start
            # given exactly, the prediction fitting 0.90 of the points, the match 0.92).
            self.correction, self.fixed = match.correction, True
            self._measured()
            return True
        if large:
            # A large error (a drifted start, a slip): relocalise at once, but only once
            # several matches agree on it; one wrong match must not throw the robot. They
            # agree on the correction (map <- odom), which stays put while the robot moves.
            # Unless the estimate's own uncertainty allows the jump, they must agree from
            # different views (SNAP_VIEW_XY, SNAP_VIEW_YAW apart): one view of furniture moved
            # since the map was made fits as well elsewhere frame after frame.
            # Before the first fix the spread is the unknown start's, not one grown by travel:
            # it excuses no view seen again.
            explained = self.fixed and self._explained(match)
            agreeing = self._large.add(match.correction, match.odometry, any_view=explained)
            if agreeing >= s.snap_agreement:
                self.correction = match.correction
                self._large.reset()
                self.fixed = True
                self._measured()
            return False
        self._large.reset()
        # Blend in the robot's own frame (where it is, not about the odometry origin, where
        # a degree is a metre at 60 m), with a cap per update: no jumps mid-path.
        here = self.correction.compose(match.odometry)
        there = match.pose
        r_xy, r_yaw = self._match_variances
        w = self.variance_xy / (self.variance_xy + r_xy)
        w_yaw = self.variance_yaw / (self.variance_yaw + r_yaw)
        if not match.along_unobserved:  # a corridor says nothing of the way along it
            self.variance_xy *= 1.0 - w
        self.variance_yaw *= 1.0 - w_yaw
        dx, dy = w * (there.x - here.x), w * (there.y - here.y)
        step = math.hypot(dx, dy)
        if step > s.max_step_xy:
            dx, dy = dx * s.max_step_xy / step, dy * s.max_step_xy / step
            # Moved only part of the way the match says: the rest is still uncertain, and the
            # next search must not be narrowed past it.
            self.variance_xy = max(self.variance_xy, (step - s.max_step_xy) ** 2)
        cap = math.radians(s.max_step_yaw)
        wanted = w_yaw * wrap_angle(there.yaw - here.yaw)
        turn = max(-cap, min(cap, wanted))
        # As for the position: what the cap left is still uncertain.
        self.variance_yaw = max(self.variance_yaw, (abs(wanted) - abs(turn)) ** 2)
        moved = Pose2D(here.x + dx, here.y + dy, wrap_angle(here.yaw + turn))
        self.correction, self.fixed = moved.compose(match.odometry.inverse()), True
        return False


LOCALISERS = ("odometry", "base", "depth-scan")


def make_localiser(name: str, grid: OccupancyGrid) -> OdometryLocaliser | DepthScanLocaliser:
    if name == "depth-scan":
        return DepthScanLocaliser(grid)
    if name in ("odometry", "base"):
        return OdometryLocaliser(name)
    raise ValueError(f"unknown localiser {name!r}: use one of {', '.join(LOCALISERS)}")


# What only the simulated base knows (`KinematicBase`): the true pose, velocity and
# clearance, its contact count. A leaf that asked for them would drive on the truth.
SIMULATOR_TRUTH = frozenset(
    {"true_pose", "velocity", "clearance_at", "contacts", "touch", "distance_travelled"}
)


class LocalisedBase(Base):
    """The base as the executive sees it: commands go to the driver unchanged, the pose is
    the localiser's map pose (`map <- odom` composed with the driver's odometry)."""

    def __init__(self, base: Base, localiser: OdometryLocaliser | DepthScanLocaliser) -> None:
        self.base = base
        self.localiser = localiser
        self.name = getattr(base, "name", "base")

    def odometry(self) -> Pose2D:
        return self.base.pose()

    def pose(self) -> Pose2D:
        return self.localiser.correction.compose(self.base.pose())

    def set_velocity(self, linear: float, angular: float, lateral: float = 0.0) -> None:
        self.base.set_velocity(linear, angular, lateral)

    def stop(self) -> None:
        self.base.stop()

    def health(self) -> BaseHealth:
        return self.base.health()

    def close(self) -> None:
        self.base.close()

    def __getattr__(self, name: str):
        # Whatever else the driver offers (its diagnostics, the commands it sent) stays
        # reachable through the wrapper; only the pose is the localiser's. The simulated
        # base's truth is not: the executive sees what a robot would, never the world.
        if name in SIMULATOR_TRUTH:
            raise AttributeError(
                f"{name!r} is the simulator's truth (for scoring only), not the executive's"
            )
        return getattr(self.base, name)
