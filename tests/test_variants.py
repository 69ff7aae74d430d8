"""The paper's ablations as tree variants: what the global policy is given under each."""

import numpy as np
import pytest

from nava3_bt.models.interfaces import RegionOption
from nava3_bt.trees.variants import NO_MAP_WAYPOINTS, VARIANTS, global_inputs

SQUARE = ((0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0))
EAST = ((4.0, 0.0), (8.0, 0.0), (8.0, 4.0), (4.0, 4.0))
REGIONS = [
    RegionOption("Tea Room", "room", SQUARE),
    RegionOption("left side of the tea room", "region", SQUARE, room="Tea Room"),
    RegionOption("Balcony", "room", EAST),
]
ANNOTATED, TOPDOWN = np.ones((4, 4, 3), np.uint8), np.zeros((4, 4, 3), np.uint8)


def test_full_keeps_labels_and_the_annotated_view() -> None:
    inputs = global_inputs("full", REGIONS, ANNOTATED, TOPDOWN)
    assert inputs.regions == REGIONS and inputs.global_view is ANNOTATED


def test_no_annotation_hides_every_label() -> None:
    inputs = global_inputs("no-annotation", REGIONS, ANNOTATED, TOPDOWN)
    assert [r.label for r in inputs.regions] == ["region 1", "region 2"]
    assert inputs.global_view is TOPDOWN


def test_no_room_annotation_keeps_only_finer_labels() -> None:
    inputs = global_inputs("no-room-annotation", REGIONS, ANNOTATED, TOPDOWN)
    assert [r.label for r in inputs.regions] == ["left side of the tea room", "region 2"]


def test_no_map_is_one_region_over_the_floor() -> None:
    inputs = global_inputs("no-map", REGIONS, ANNOTATED, TOPDOWN)
    assert [r.label for r in inputs.regions] == ["anywhere"] and inputs.global_view is None
    assert inputs.waypoints_per_region == NO_MAP_WAYPOINTS


def test_unknown_variant() -> None:
    assert set(VARIANTS) == {"full", "no-annotation", "no-room-annotation", "no-map"}
    with pytest.raises(ValueError, match="unknown tree variant 'tiny'"):
        global_inputs("tiny", REGIONS, None, None)
