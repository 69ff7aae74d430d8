"""Top-down views: occupancy in ROS conventions, the map directory, the annotated view."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from nava3_bt.errors import MapError
from nava3_bt.mapping.grid import FREE, OCCUPIED, UNKNOWN, GridFrame
from nava3_bt.mapping.map_directory import read_map_directory, write_map_directory
from nava3_bt.sim_stubs.world_map import MapSettings, build_map


@pytest.fixture
def room_map(room_world):
    return build_map(room_world, MapSettings(resolution=0.05, image_resolution=0.02))


def test_occupancy_marks_walls_furniture_free_floor_and_unknown_outside(room_map) -> None:
    grid = room_map.grid
    assert grid.data.dtype == np.int8
    assert grid.value_at(4.0, 2.0) == OCCUPIED  # the crate
    assert grid.value_at(3.0, 0.0) == OCCUPIED  # south wall
    assert grid.value_at(1.5, 2.0) == FREE
    assert grid.value_at(0.0, 2.0) == FREE  # the door in the west wall
    assert grid.value_at(6.0, 2.0) == OCCUPIED  # the window: glass still blocks the robot
    assert grid.value_at(-0.4, 2.0) == UNKNOWN  # outside the room
    assert grid.value_at(100.0, 100.0) == UNKNOWN  # outside the grid


def test_band_decides_what_blocks(room_world) -> None:
    low = build_map(room_world, MapSettings(band=(1.6, 2.0)))
    # Only the mug (top 1.62 m) and walls reach into 1.6-2.0 m; the crate's top is at 1.5 m.
    assert low.grid.value_at(4.3, 2.3) == FREE
    assert low.grid.value_at(4.0, 2.0) == OCCUPIED


def test_grid_rows_start_at_the_lowest_y() -> None:
    frame = GridFrame.covering((-1.0, 2.0, 3.0, 5.0), 0.5)
    assert (frame.width, frame.height) == (8, 6)
    assert frame.cell_of(-0.9, 2.1) == (0, 0)
    assert frame.center_of(5, 7) == pytest.approx((2.75, 4.75))
    xs, ys = frame.cell_centers()
    assert ys[0, 0] < ys[-1, 0] and xs[0, 0] < xs[0, -1]


def test_map_directory_round_trip_in_ros_conventions(room_map, tmp_path: Path) -> None:
    files = write_map_directory(tmp_path / "map", room_map)
    names = {p.name for p in files}
    assert {
        "map.yaml",
        "occupancy.npy",
        "occupancy.png",
        "topdown.png",
        "annotated.png",
        "regions.yaml",
    } <= names
    meta = yaml.safe_load((tmp_path / "map" / "map.yaml").read_text())
    assert meta["image"] == "occupancy.png" and meta["resolution"] == 0.05
    assert meta["origin"][2] == 0.0 and meta["negate"] == 0
    assert meta["occupied_thresh"] == 0.65 and meta["free_thresh"] == 0.196
    assert meta["nava3"]["frame"] == "map" and meta["nava3"]["source"] == "sim:test_room"
    grid = read_map_directory(tmp_path / "map").grid
    np.testing.assert_array_equal(grid.data, room_map.grid.data)
    assert grid.frame == room_map.grid.frame
    # map_server's PNG has the highest y in its top row: the flipped grid, with its values.
    png = cv2.imread(str(tmp_path / "map" / "occupancy.png"), cv2.IMREAD_UNCHANGED)
    flipped = np.flipud(grid.data)
    assert (png[flipped == FREE] == 254).all() and (png[flipped == OCCUPIED] == 0).all()
    assert (png[flipped == UNKNOWN] == 205).all()
    regions = yaml.safe_load((tmp_path / "map" / "regions.yaml").read_text())
    assert regions["rooms"][0]["label"] == "Test Room"
    assert [r["label"] for r in regions["rooms"][0]["regions"]] == [
        "west half of the test room",
        "east half of the test room",
    ]


def test_bad_map_directories_are_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(MapError, match=r"map.yaml: cannot read"):
        read_map_directory(tmp_path)
    (tmp_path / "map.yaml").write_text("image: x.png\n")
    with pytest.raises(MapError, match=r"not a map_server map.yaml"):
        read_map_directory(tmp_path)
    (tmp_path / "map.yaml").write_text("resolution: 0.05\norigin: [0, 0, 0]\n")
    np.save(tmp_path / "occupancy.npy", np.full((3, 3), 7, dtype=np.int8))
    with pytest.raises(MapError, match=r"-1/0/100"):
        read_map_directory(tmp_path)


def test_topdown_is_north_up_and_the_annotation_draws_labels(room_map) -> None:
    top = room_map.topdown
    frame = room_map.image_frame
    # The red crate beside the white mug: north-up image row = height - 1 - grid row.
    row, col = frame.cell_of(4.3, 2.3)
    assert top[frame.height - 1 - row, col, 0] > 1.5 * top[frame.height - 1 - row, col, 1]
    outside_row, outside_col = frame.cell_of(-0.4, 2.0)
    assert tuple(top[frame.height - 1 - outside_row, outside_col]) == (255, 255, 255)
    changed = np.any(room_map.annotated != top, axis=2)
    assert 0.02 < changed.mean() < 0.6  # outlines, label boxes and a scale bar, not a repaint
    # The scale bar sits in the bottom-left corner: black pixels there.
    corner = room_map.annotated[-30:, :80]
    assert (corner.sum(axis=2) == 0).any()
