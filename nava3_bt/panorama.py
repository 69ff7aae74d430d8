"""Panoramic scans that leave no bearing unseen: how many views, at which headings.

Six views 60 degrees apart with a D435i's 55.7-degree colour field of view leave about 26
degrees of every panorama unseen; the count here derives from the camera instead, with a set
overlap between neighbouring views so an object on a view's edge is whole in the next.
"""

from __future__ import annotations

import math

from nava3_bt.frames import CameraIntrinsics, wrap_angle


def field_of_view(k: CameraIntrinsics) -> tuple[float, float]:
    """Radians the image reaches left and right of the optical axis (cx need not be central)."""
    return math.atan((k.cx + 0.5) / k.fx), math.atan((k.width - 0.5 - k.cx) / k.fx)


def view_count(k: CameraIntrinsics, overlap_deg: float) -> int:
    """Fewest equally spaced views whose neighbours overlap by at least `overlap_deg`."""
    left, right = field_of_view(k)
    # Neighbours at spacing s overlap by (left + right) - s, wherever the principal point is.
    usable = left + right - math.radians(overlap_deg)
    if usable <= 0.0:
        raise ValueError(
            f"a {math.degrees(left + right):.1f} degree camera cannot overlap by"
            f" {overlap_deg:g} degrees"
        )
    return max(1, math.ceil(2.0 * math.pi / usable - 1e-9))


def headings(start: float, count: int) -> list[float]:
    """`count` yaws over 360 degrees from `start`, equally spaced."""
    return [wrap_angle(start + 2.0 * math.pi * i / count) for i in range(count)]


def unseen_degrees(k: CameraIntrinsics, count: int) -> float:
    """Degrees of a panorama of `count` equally spaced views that no view sees."""
    left, right = field_of_view(k)
    spacing = 2.0 * math.pi / count
    # Each gap lies between one view's right edge and the next view's left edge.
    return max(0.0, math.degrees(spacing - (left + right))) * count


def covers(k: CameraIntrinsics, yaws: list[float], bearing: float) -> bool:
    """Whether a bearing (world yaw, counter-clockwise) falls in one of the views' images."""
    left, right = field_of_view(k)
    # Image left (u < cx) is the camera's counter-clockwise side.
    return any(-right <= wrap_angle(bearing - yaw) <= left for yaw in yaws)


def scan_views(settings, k: CameraIntrinsics) -> int:
    """The views a scan takes: the settings' count, else what the camera needs."""
    return settings.views_per_scan or view_count(k, settings.scan_overlap_deg)


def gap_warning(settings, k: CameraIntrinsics) -> str:
    """A one-line warning when a chosen view count leaves bearings unseen, else ""."""
    if settings.views_per_scan is None:
        return ""
    unseen = unseen_degrees(k, settings.views_per_scan)
    if unseen <= 0.0:
        return ""
    needed = view_count(k, settings.scan_overlap_deg)
    return (
        f"--views {settings.views_per_scan} leaves {unseen:.0f} degrees of every panorama unseen"
        f" with this camera; {needed} views cover it with {settings.scan_overlap_deg:g} degrees"
        " of overlap"
    )
