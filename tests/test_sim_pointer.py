"""SIMULATED perception: the sim pointer resolves categories and spatial qualifiers on real renders."""

from __future__ import annotations

import math

import pytest

from nava3_bt.frames import Pose2D
from nava3_bt.models.point_parsing import parse_points
from nava3_bt.sim_stubs.sim_pointer import SimPointer, split_query
from nava3_bt.sim_stubs.simulator import Simulator
from nava3_bt.sim_stubs.world_file import load_world


@pytest.fixture(scope="module")
def office():
    return load_world("office")


def _pointed(office, pose: Pose2D, query: str) -> set[str]:
    sim = Simulator(office, start=pose)
    frame = sim.camera.capture()
    reply = SimPointer(office, sim.geometry).point(frame, query)
    points = parse_points(reply, 640, 480).points
    if points:
        assert 5 <= len(points) <= 8
    return {
        sim.geometry.instance(int(frame.instance_ids[round(y), round(x)])).id for x, y in points
    }


def test_categories_and_left_of_as_the_camera_sees_it(office) -> None:
    counter = Pose2D(11.0, 7.2, math.radians(80))
    assert _pointed(office, counter, "coffee machine") == {"coffee_machine"}
    assert _pointed(office, counter, "kettle to the left of the microwave") == {"kettle"}
    assert _pointed(office, counter, "microwave to the left of the kettle") == set()
    assert _pointed(office, counter, "washing machine") == set()  # not in view: "[]"


def test_fruit_on_the_left_side_of_the_tea_room(office) -> None:
    beside_tea_table = Pose2D(10.6, 7.2, math.radians(150))
    assert _pointed(office, beside_tea_table, "fruit on the left side of the tea room") <= {
        "apple_tea_left",
        "orange_tea_left",
    }
    assert _pointed(office, beside_tea_table, "fruit on the left side of the tea room")
    assert _pointed(office, beside_tea_table, "fruit on the right side of the tea room") == set()


def test_split_query() -> None:
    assert split_query("cup by the window") == ("cup", "by the window")
    assert split_query("coffee machine") == ("coffee machine", "")


def test_categories_the_knowledge_base_lacks_resolve_by_embeddings(room_world) -> None:
    from nava3_bt.models.sentence_embeddings import shared_embedder

    sim = Simulator(room_world, start=Pose2D(1.0, 2.0, 0.0))
    frame = sim.camera.capture()
    with_embeddings = SimPointer(room_world, sim.geometry, embedder=shared_embedder())
    points = parse_points(with_embeddings.point(frame, "wooden crate"), 640, 480).points
    assert {
        sim.geometry.instance(int(frame.instance_ids[round(y), round(x)])).id for x, y in points
    } == {"crate"}
    assert with_embeddings.point(frame, "giraffe") == "[]"
    assert SimPointer(room_world, sim.geometry).point(frame, "wooden crate") == "[]"  # lexical only
