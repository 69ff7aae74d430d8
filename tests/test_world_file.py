"""World files: the built-in office, and one clear error for each kind of bad input."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from nava3_bt.errors import WorldError
from nava3_bt.sim_stubs.world_file import load_world, load_world_file
from tests.conftest import ROOM_YAML

PAPER_AREAS = {"Meeting Room A", "Meeting Room B", "Tea Room", "Workstation", "Balcony"}


def test_office_is_a_real_scale_floor_with_the_papers_five_areas() -> None:
    world = load_world("office")
    areas = {a.label: a for a in world.areas}
    assert set(areas) >= PAPER_AREAS
    for label in PAPER_AREAS:
        assert 15.0 <= areas[label].shape.area <= 40.0, label
    assert world.footprint.area >= 300.0
    assert "Corridor" in areas
    assert len(world.solids) >= 60


def test_office_repeats_categories_so_spatial_qualifiers_matter() -> None:
    world = load_world("office")
    areas_of: dict[str, set[str]] = {}
    for solid in world.solids:
        location = world.locate(solid.box.x, solid.box.y)
        assert location.area is not None
        areas_of.setdefault(solid.category, set()).add(location.area.label)
    for category in ("cup", "chair", "plant"):
        assert len(areas_of[category]) >= 3, category
    assert len(areas_of["apple"] | areas_of["fruit bowl"]) >= 2
    for unique in ("coffee machine", "printer", "washing machine", "fridge", "kettle", "microwave"):
        assert unique in areas_of, unique
    assert areas_of["coffee machine"] == {"Tea Room"}
    assert areas_of["washing machine"] == {"Balcony"}


def test_office_has_region_level_labels_and_windows() -> None:
    world = load_world("office")
    labels = {r.label for r in world.regions()}
    assert "left side of the tea room" in labels
    assert any(o.kind == "window" for w in world.walls for o in w.openings)
    assert any(o.kind == "door" for w in world.walls for o in w.openings)


def _error(write_world, text: str) -> str:
    path = write_world(text)
    with pytest.raises(WorldError) as caught:
        load_world_file(path)
    message = str(caught.value)
    assert "\n" not in message
    assert message.startswith(str(path))
    return message


def test_unknown_key_names_the_key_its_line_and_a_suggestion(write_world) -> None:
    text = ROOM_YAML.replace("category: crate,", "categroy: crate,")
    message = _error(write_world, text)
    assert "furniture[0].categroy" in message
    assert "unknown key 'categroy'" in message and "did you mean 'category'" in message
    assert re.search(r"world\.yaml:15:", message)


def test_overlapping_solids_are_rejected(write_world) -> None:
    text = ROOM_YAML.replace(
        "objects:\n",
        "  - {id: crate2, category: crate, pose: [4.5, 2.0, 0], size: [1.0, 1.0, 1.0]}\nobjects:\n",
    )
    message = _error(write_world, text)
    assert "furniture[1]" in message
    assert "crate and crate2 overlap" in message


def test_touching_solids_and_stacked_objects_are_fine(write_world) -> None:
    text = ROOM_YAML.replace(
        "objects:\n",
        "  - {id: crate2, category: crate, pose: [4.0, 3.0, 0], size: [1.0, 0.98, 1.0]}\nobjects:\n",
    )
    world = load_world_file(write_world(text))
    assert {s.id for s in world.solids} == {"crate", "crate2", "mug"}


def test_solid_pushed_into_a_wall_is_rejected(write_world) -> None:
    text = ROOM_YAML.replace(
        "pose: [4.0, 2.0, 0], size: [1.0, 1.0, 1.5]", "pose: [5.6, 2.0, 0], size: [1.0, 1.0, 1.5]"
    )
    text = text.replace("pose: [4.0, 2.0, 0], z: 1.5", "pose: [5.6, 2.0, 0], z: 1.5")
    message = _error(write_world, text)
    assert "wall 'east'" in message and "overlap" in message


def test_object_outside_every_area(write_world) -> None:
    text = ROOM_YAML.replace("pose: [4.0, 2.0, 0], z: 1.5", "pose: [9.0, 2.0, 0], z: 0.0")
    message = _error(write_world, text)
    assert "objects[0].pose" in message
    assert "'mug' at (9, 2) is outside every area" in message


def test_region_label_used_twice(write_world) -> None:
    text = ROOM_YAML.replace("east half of the test room", "West half of the test room")
    message = _error(write_world, text)
    assert "areas[0].regions[1].label" in message
    assert "region label 'west half of the test room' is used twice" in message


def test_malformed_yaml_reports_the_line(write_world) -> None:
    text = ROOM_YAML.replace(
        "  - {id: crate, category: crate,", "  - {id: crate, category: [crate,"
    )
    message = _error(write_world, text)
    assert "malformed YAML" in message
    assert re.search(r"world\.yaml:\d+:\d+:", message)


@pytest.mark.parametrize(
    ("old", "new", "expected"),
    [
        (
            "size: [1.0, 1.0, 1.5]",
            "size: [1.0, 1.0]",
            "furniture[0].size: expected a list of 3 numbers",
        ),
        ("size: [1.0, 1.0, 1.5]", "size: [1.0, -1.0, 1.5]", "sizes must be > 0"),
        ("color: red", "color: ultraviolet", "unknown colour 'ultraviolet'"),
        ("shape: cylinder", "shape: sphere", "expected one of box, cylinder, mesh, got 'sphere'"),
        ("name: test_room\n", "", "missing required key 'name'"),
        (
            "{at: 2.0, width: 1.0}]}\n  - {id: north",
            "{at: 5.8, width: 1.0}]}\n  - {id: north",
            "does not fit",
        ),
        (
            "id: mug, category: cup, shape: cylinder, pose: [4.0, 2.0, 0]",
            "id: crate, category: cup, shape: cylinder, pose: [4.0, 2.0, 0]",
            "instance id 'crate' is used twice",
        ),
        (
            "polygon: {min: [0.0, 0.0], max: [6.0, 4.0]}\n",
            "polygon: [[0, 0], [6, 4], [6, 0], [0, 4]]\n",
            "degenerate or crosses itself",
        ),
        ("max: [3.0, 4.0]}}", "max: [3.0, 5.0]}}", "reaches outside its area"),
        (
            "size: [0.1, 0.1, 0.12]",
            "size: [0.1, 0.2, 0.12]",
            "a cylinder needs equal x and y sizes",
        ),
        (
            "pose: [4.0, 2.0, 0], size: [1.0",
            "pose: [4.0, .nan, 0], size: [1.0",
            "expected a number",
        ),
    ],
)
def test_each_bad_input_gets_one_clear_line(write_world, old: str, new: str, expected: str) -> None:
    assert old in ROOM_YAML
    message = _error(write_world, ROOM_YAML.replace(old, new, 1))
    assert expected in message


def test_missing_and_empty_files(tmp_path: Path, write_world) -> None:
    with pytest.raises(WorldError, match=r"cannot read world file"):
        load_world_file(tmp_path / "absent.yaml")
    with pytest.raises(WorldError, match=r"world file is empty"):
        load_world_file(write_world("# nothing here\n"))


def test_unknown_world_name_lists_the_choices() -> None:
    with pytest.raises(WorldError, match=r"unknown world 'moonbase'.*office"):
        load_world("moonbase")


def test_mesh_solids_load_and_missing_meshes_are_named(write_world, tmp_path: Path) -> None:
    import open3d as o3d

    mesh = o3d.geometry.TriangleMesh.create_sphere(radius=1.0)
    o3d.io.write_triangle_mesh(str(tmp_path / "ball.ply"), mesh)
    text = ROOM_YAML.replace(
        "objects:\n",
        "  - {id: ball, category: ball, shape: mesh, mesh: ball.ply,"
        " pose: [1.5, 2.0, 0], size: [0.4, 0.4, 0.4]}\nobjects:\n",
    )
    world = load_world_file(write_world(text))
    assert world.solid("ball").mesh == (tmp_path / "ball.ply").resolve()
    message = _error(write_world, text.replace("mesh: ball.ply", "mesh: nowhere.ply"))
    assert "furniture[1].mesh" in message and "mesh file 'nowhere.ply' not found" in message


def test_inside_allows_a_container_overlap_and_check_overlaps_can_be_off(write_world) -> None:
    box = "  - {id: crate2, category: crate, pose: [4.2, 2.0, 0], size: [0.4, 0.4, 0.4], inside: crate}\nobjects:\n"
    world = load_world_file(write_world(ROOM_YAML.replace("objects:\n", box)))
    assert world.solid("crate2").inside == "crate"
    clash = box.replace(", inside: crate", "")
    assert "overlap" in _error(write_world, ROOM_YAML.replace("objects:\n", clash))
    relaxed = "check_overlaps: false\n" + ROOM_YAML.replace("objects:\n", clash)
    assert load_world_file(write_world(relaxed)).solid("crate2").inside is None
