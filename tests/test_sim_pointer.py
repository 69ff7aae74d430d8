"""SIMULATED perception: the sim pointer resolves categories and spatial qualifiers on real
renders from the robot's own estimates only, and its error model gives the configured rates."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.frames import CameraIntrinsics, CameraMount, Pose2D
from nava3_bt.mapping.annotate import LabelledRegion
from nava3_bt.models.point_parsing import parse_points
from nava3_bt.models.sentence_embeddings import shared_embedder
from nava3_bt.sim_stubs.conditions import PerceptionCondition
from nava3_bt.sim_stubs.scene import SceneGeometry
from nava3_bt.sim_stubs.sim_pointer import SimPointer, split_query
from nava3_bt.sim_stubs.simulator import Simulator
from nava3_bt.sim_stubs.world_file import load_world, load_world_file
from nava3_bt.sim_stubs.world_map import labelled_regions
from tests.conftest import ROOM_YAML


@pytest.fixture(scope="module")
def office():
    return load_world("office")


def _capture(world, pose: Pose2D, estimate: Pose2D | None = None) -> tuple[Simulator, RGBDFrame]:
    """A render from `pose`, stamped with the robot's estimate (the truth unless given)."""
    sim = Simulator(world, start=pose)
    return sim, dataclasses.replace(sim.camera.capture(), pose=estimate or pose)


def _ids(sim: Simulator, frame: RGBDFrame, reply: str) -> set[str]:
    points = parse_points(reply, 640, 480).points
    if points:
        assert 5 <= len(points) <= 8
    return {
        sim.geometry.instance(int(frame.instance_ids[round(y), round(x)])).id for x, y in points
    }


def _pointed(office, pose: Pose2D, query: str) -> set[str]:
    sim, frame = _capture(office, pose)
    pointer = SimPointer(sim.geometry, robot_regions=labelled_regions(office))
    return _ids(sim, frame, pointer.point(frame, query))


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
    sim, frame = _capture(room_world, Pose2D(1.0, 2.0, 0.0))
    with_embeddings = SimPointer(sim.geometry, embedder=shared_embedder())
    assert _ids(sim, frame, with_embeddings.point(frame, "wooden crate")) == {"crate"}
    assert with_embeddings.point(frame, "giraffe") == "[]"
    assert SimPointer(sim.geometry).point(frame, "wooden crate") == "[]"  # lexical only


# -- no leaks: only the frame and the robot's own estimates --------------------------------

FACING_CRATE = Pose2D(1.0, 2.0, 0.0)  # the crate and the mug on it fill the middle of the view
# A sofa behind the robot, and the same world with it moved behind the crate: hidden there
# by the 1.5 m crate, 1.2 m from the mug. A pointer reading true positions would call the
# mug "near the sofa" in the second world only.
SOFA_BEHIND_ROBOT = "  - {id: sofa, category: sofa, pose: [0.6, 0.6, 0], size: [0.6, 0.6, 0.5]}\n"
SOFA_BEHIND_CRATE = "  - {id: sofa, category: sofa, pose: [5.2, 2.0, 0], size: [0.6, 0.6, 0.5]}\n"


def _with_furniture(write_world, lines: str, name: str):
    text = ROOM_YAML.replace("objects:\n", lines + "objects:\n")
    return load_world_file(write_world(text, name))


def test_references_out_of_view_are_never_used(write_world) -> None:
    answers = []
    for k, sofa in enumerate((SOFA_BEHIND_ROBOT, SOFA_BEHIND_CRATE)):
        world = _with_furniture(write_world, sofa, f"sofa{k}.yaml")
        sim, frame = _capture(world, FACING_CRATE)
        assert sim.geometry.index_of_id["sofa"] not in frame.instance_ids  # out of view
        pointer = SimPointer(sim.geometry, robot_regions=labelled_regions(world), seed=1)
        answers.append(pointer.point(frame, "cup near the sofa"))
        # The reference in view still works: the mug sits on the crate.
        assert _ids(sim, frame, pointer.point(frame, "cup on the crate")) == {"mug"}
    assert answers == ["[]", "[]"]


def test_a_place_follows_the_pose_estimate_and_the_robots_map(room_world) -> None:
    regions = labelled_regions(room_world)
    truth = FACING_CRATE
    sim, frame = _capture(room_world, truth)
    pointer = SimPointer(sim.geometry, robot_regions=regions)
    assert _ids(sim, frame, pointer.point(frame, "cup in the east half of the test room")) == {
        "mug"
    }
    assert pointer.point(frame, "cup in the west half of the test room") == "[]"
    # The robot believes it stands 1.5 m further west: it places the mug at x = 2.5.
    _, drifted = _capture(room_world, truth, estimate=Pose2D(-0.5, 2.0, 0.0))
    assert pointer.point(drifted, "cup in the east half of the test room") == "[]"
    assert _ids(sim, drifted, pointer.point(drifted, "cup in the west half of the test room")) == {
        "mug"
    }
    # No pose estimate: the place cannot be checked and constrains nothing.
    unplaced = dataclasses.replace(frame, pose=None)
    assert _ids(sim, unplaced, pointer.point(unplaced, "cup in the west half of the test room"))
    # Labels come from the robot's map, not the world's: a region only the map has...
    corner = LabelledRegion("crate corner", ((3.5, 1.5), (4.5, 1.5), (4.5, 2.5), (3.5, 2.5)))
    mapped = SimPointer(sim.geometry, robot_regions=[corner])
    assert _ids(sim, frame, mapped.point(frame, "cup in the crate corner")) == {"mug"}
    # ...and the world's own region, absent from that map, is no place it can check.
    assert mapped.point(frame, "cup in the west half of the test room") == "[]"  # no reference


def test_the_projection_survives_depth_holes(room_world) -> None:
    sim, frame = _capture(room_world, FACING_CRATE)
    holes = np.random.default_rng(0).random(frame.depth.shape) < 0.4
    holed = dataclasses.replace(frame, depth=np.where(holes, np.nan, frame.depth))
    pointer = SimPointer(sim.geometry, robot_regions=labelled_regions(room_world))
    assert _ids(sim, holed, pointer.point(holed, "cup in the east half of the test room")) == {
        "mug"
    }


# -- the error model, on small synthetic frames (fast enough for thousands of draws) --------

PARTS_YAML = """\
  - {id: sofa, category: sofa, pose: [1.0, 1.0, 0], size: [0.8, 0.8, 0.5]}
  - {id: armchair, category: armchair, pose: [1.0, 3.0, 0], size: [0.6, 0.6, 0.5]}
  - {id: tv, category: television, pose: [5.0, 3.5, 0], size: [0.6, 0.2, 0.5]}
"""
SMALL = CameraIntrinsics(width=160, height=120, fx=150.0, fy=150.0, cx=80.0, cy=60.0)


@pytest.fixture(scope="module")
def parts(tmp_path_factory) -> SceneGeometry:
    path = tmp_path_factory.mktemp("parts") / "parts.yaml"
    path.write_text(ROOM_YAML.replace("objects:\n", PARTS_YAML + "objects:\n"))
    return SceneGeometry(load_world_file(path))


def _frame(
    geometry: SceneGeometry, boxes: dict[str, tuple[int, int, int, int]], depth: float = 3.0
) -> RGBDFrame:
    """Instances painted as (row, col, height, width) boxes at one depth."""
    ids = np.zeros((SMALL.height, SMALL.width), np.int32)
    for instance_id, (row, col, h, w) in boxes.items():
        ids[row : row + h, col : col + w] = geometry.index_of_id[instance_id]
    return RGBDFrame(
        rgb=np.zeros((SMALL.height, SMALL.width, 3), np.uint8),
        depth=np.where(ids > 0, depth, np.nan).astype(np.float32),
        intrinsics=SMALL,
        base_from_camera=CameraMount().base_from_camera(),
        timestamp=0.0,
        instance_ids=ids,
        pose=Pose2D(0.0, 0.0, 0.0),
    )


def _on(geometry: SceneGeometry, frame: RGBDFrame, reply: str) -> set[str]:
    points = parse_points(reply, SMALL.width, SMALL.height).points
    return {geometry.instance(int(frame.instance_ids[round(y), round(x)])).id for x, y in points}


def _rate(pointer: SimPointer, frame: RGBDFrame, query: str, draws: int = 2000) -> float:
    return sum(pointer.point(frame, query) != "[]" for _ in range(draws)) / draws


def test_detection_follows_the_curve(parts) -> None:
    frame = _frame(parts, {"crate": (50, 70, 20, 20), "sofa": (50, 92, 20, 20)}, depth=3.0)
    # 400 px at 3 m, both at the half points: 0.8 * 1/2 * 1/2.
    halved = PerceptionCondition(max_detection=0.8, half_area=400, half_distance=3.0)
    pointer = SimPointer(parts, seed=4, perception=halved)
    assert pointer.detection_probability(400, 3.0, spatial=False) == pytest.approx(0.2)
    assert _rate(pointer, frame, "crate") == pytest.approx(0.2, abs=0.03)  # 3.4 sigma
    # A qualified query uses the spatial maximum; zero half points mean no falloff.
    spatial = PerceptionCondition(max_detection=0.9, spatial_max_detection=0.5)
    pointer = SimPointer(parts, seed=5, perception=spatial)
    assert _rate(pointer, frame, "crate near the sofa") == pytest.approx(0.5, abs=0.035)
    assert _rate(pointer, frame, "crate") == pytest.approx(0.9, abs=0.025)
    # Farther and smaller is found less often.
    far = _frame(parts, {"crate": (55, 75, 10, 10)}, depth=6.0)
    pointer = SimPointer(parts, seed=6, perception=halved)
    expected = 0.8 * 100 / 500 / (1 + 4)
    assert _rate(pointer, far, "crate") == pytest.approx(expected, abs=0.015)


def test_false_positives_only_at_their_rate_and_only_without_the_target(parts) -> None:
    frame = _frame(parts, {"crate": (50, 70, 20, 20), "sofa": (50, 92, 20, 20)})
    pointer = SimPointer(parts, seed=7, perception=PerceptionCondition(false_positive_rate=0.3))
    replies = [pointer.point(frame, "television") for _ in range(2000)]
    answered = [r for r in replies if r != "[]"]
    assert len(answered) / len(replies) == pytest.approx(0.3, abs=0.03)
    assert set().union(*(_on(parts, frame, r) for r in answered)) == {"crate", "sofa"}
    # The target in view but missed: a miss stays "[]", never something else.
    missing = PerceptionCondition(max_detection=0.0, false_positive_rate=1.0)
    assert _rate(SimPointer(parts, seed=8, perception=missing), frame, "crate", 200) == 0.0
    # The target found: always the target.
    found = SimPointer(parts, seed=9, perception=PerceptionCondition(false_positive_rate=1.0))
    assert all(_on(parts, frame, found.point(frame, "crate")) == {"crate"} for _ in range(200))
    # Nothing in view: random pixels in the image.
    empty = _frame(parts, {})
    points = parse_points(found.point(empty, "crate"), SMALL.width, SMALL.height).points
    assert 5 <= len(points) <= 8
    assert all(0 <= x <= SMALL.width - 1 and 0 <= y <= SMALL.height - 1 for x, y in points)


def test_confusion_picks_only_similar_categories(parts) -> None:
    everything = {
        "sofa": (10, 10, 20, 20),
        "armchair": (10, 50, 20, 20),  # cosine 0.63 to "sofa"
        "tv": (60, 10, 20, 20),  # 0.37
        "crate": (60, 50, 20, 20),  # 0.32
    }
    frame = _frame(parts, everything)
    embedder = shared_embedder()
    confused = PerceptionCondition(confusion_rate=0.3, confusion_similarity=0.5)
    pointer = SimPointer(parts, seed=10, embedder=embedder, perception=confused)
    pointed = [_on(parts, frame, pointer.point(frame, "sofa")) for _ in range(1000)]
    assert all(p in ({"sofa"}, {"armchair"}) for p in pointed)
    assert pointed.count({"armchair"}) / len(pointed) == pytest.approx(0.3, abs=0.045)
    # No similar category in view: no confusion.
    alone = _frame(parts, {k: v for k, v in everything.items() if k != "armchair"})
    always = PerceptionCondition(confusion_rate=1.0, confusion_similarity=0.5)
    pointer = SimPointer(parts, seed=11, embedder=embedder, perception=always)
    assert all(_on(parts, alone, pointer.point(alone, "sofa")) == {"sofa"} for _ in range(100))
    with pytest.raises(ValueError, match="embedder"):
        SimPointer(parts, perception=always)


def test_pixel_noise_has_the_configured_spread_and_stays_in_the_image(parts) -> None:
    frame = _frame(parts, {"crate": (40, 60, 40, 40)})
    sigma = 6.0
    # The same seed and the same draws: only the noise's scale differs.
    noisy = SimPointer(parts, seed=12, perception=PerceptionCondition(pixel_noise=sigma))
    exact = SimPointer(parts, seed=12, perception=PerceptionCondition(pixel_noise=1e-9))
    offsets = []
    for _ in range(300):
        a = parse_points(noisy.point(frame, "crate"), SMALL.width, SMALL.height).points
        b = parse_points(exact.point(frame, "crate"), SMALL.width, SMALL.height).points
        offsets.extend(np.subtract(a, b).ravel())
    assert float(np.mean(offsets)) == pytest.approx(0.0, abs=0.3)
    assert float(np.std(offsets)) == pytest.approx(sigma, rel=0.05)
    corner = _frame(parts, {"crate": (0, 0, 8, 8)})
    wild = SimPointer(parts, seed=13, perception=PerceptionCondition(pixel_noise=50.0))
    for _ in range(50):
        points = parse_points(wild.point(corner, "crate"), SMALL.width, SMALL.height).points
        assert all(0 <= x <= SMALL.width - 1 and 0 <= y <= SMALL.height - 1 for x, y in points)


def test_an_inactive_condition_answers_exactly_as_the_perfect_pointer(office) -> None:
    sim, frame = _capture(office, Pose2D(10.6, 7.2, math.radians(150)))
    regions = labelled_regions(office)
    queries = ["fruit", "fruit on the left side of the tea room", "sofa", "unicorn", "fruit"]

    def replies(perception: PerceptionCondition | None) -> list[str]:
        pointer = SimPointer(sim.geometry, robot_regions=regions, seed=3, perception=perception)
        return [pointer.point(frame, q) for q in queries]

    perfect = replies(None)
    assert replies(PerceptionCondition()) == perfect
    assert perfect[0] != perfect[-1]  # the points are drawn, yet the same per seed
    assert replies(PerceptionCondition(pixel_noise=1.0)) != perfect
