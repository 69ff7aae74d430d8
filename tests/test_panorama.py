"""Panoramas that leave no bearing unseen: the view count derives from the camera."""

from __future__ import annotations

import math

import numpy as np
import py_trees
import pytest

from nava3_bt import blackboard
from nava3_bt.behaviours.panoramic_scan import PanoramicScan
from nava3_bt.frames import CameraIntrinsics
from nava3_bt.mission.context import MissionSettings
from nava3_bt.panorama import covers, gap_warning, headings, unseen_degrees, view_count
from tests.stubs import make_context

D435I = CameraIntrinsics.d435i_color_640x480()  # 55.7 degrees, principal point off centre
NARROW = CameraIntrinsics(width=640, height=480, fx=1400.0, fy=1400.0, cx=300.0, cy=240.0)


@pytest.mark.parametrize("camera", [D435I, NARROW], ids=["d435i", "narrow"])
@pytest.mark.parametrize("start", [0.0, 1.234, -2.5])
def test_every_bearing_is_seen_with_the_derived_view_count(camera, start) -> None:
    yaws = headings(start, view_count(camera, 10.0))
    bearings = np.linspace(-math.pi, math.pi, 7201)  # every 0.05 degrees
    assert all(covers(camera, yaws, b) for b in bearings)
    assert unseen_degrees(camera, len(yaws)) == 0.0


def test_neighbouring_views_overlap_by_the_set_amount() -> None:
    count = view_count(D435I, 10.0)
    fov = 2 * math.degrees(math.atan(320 / 606))
    assert count == 8 and fov - 360 / count >= 10.0
    assert view_count(NARROW, 10.0) > count


def test_six_views_leave_a_d435i_panorama_with_gaps_and_say_so() -> None:
    # The old default: six views 60 degrees apart, about 26 degrees unseen in all.
    assert unseen_degrees(D435I, 6) == pytest.approx(26.1, abs=0.3)
    assert not all(covers(D435I, headings(0.0, 6), math.radians(b)) for b in range(360))
    warning = gap_warning(MissionSettings(views_per_scan=6), D435I)
    assert warning.startswith("--views 6 leaves 26 degrees of every panorama unseen")
    assert gap_warning(MissionSettings(views_per_scan=12), D435I) == ""
    assert gap_warning(MissionSettings(), D435I) == ""


def test_the_scan_takes_the_derived_views_and_views_still_overrides() -> None:
    for settings, expected in ((MissionSettings(), 8), (MissionSettings(views_per_scan=5), 5)):
        py_trees.tests.clear_blackboard()
        state = blackboard.reset_mission_state("bring me the cup")
        ctx = make_context(settings=settings)
        assert ctx.camera.intrinsics == D435I
        leaf = PanoramicScan(name="PanoramicScan", context=ctx)
        tree = py_trees.trees.BehaviourTree(root=leaf)
        for _ in range(4000):
            tree.tick()
            ctx.compute.end_tick()
            if leaf.status != py_trees.common.Status.RUNNING:
                break
            ctx.compute.wait_idle(timeout=1.0)
        assert leaf.status == py_trees.common.Status.SUCCESS
        assert len(state.scan) == expected
    py_trees.tests.clear_blackboard()
