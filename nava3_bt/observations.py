"""Values the local policy passes between leaves: scan views and detections."""

from __future__ import annotations

from dataclasses import dataclass

from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.frames import Pose2D


@dataclass(frozen=True)
class ScanView:
    """One view of a panoramic scan and the base pose when it was captured."""

    frame: RGBDFrame
    pose: Pose2D


@dataclass(frozen=True)
class Detection:
    """Pixels the Pointing-VLM put on the target in one scan view."""

    view: ScanView
    view_index: int
    points: tuple[tuple[float, float], ...]
    query: str
    raw_reply: str


@dataclass(frozen=True)
class RejectedTarget:
    """A target approached and not confirmed close by: the search does not go back to it."""

    query: str
    position: tuple[float, float]  # map frame
    why: str
