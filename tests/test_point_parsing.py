"""Every reply format a Pointing-VLM uses, each coordinate convention, and garbage."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nava3_bt.models.point_parsing import (
    Convention,
    PointParseError,
    format_points,
    parse_points,
    smart_resize,
)

W, H = 640, 480


def flat(points) -> list[float]:
    return [v for point in points for v in point]


coords = st.tuples(st.floats(0, W - 1, allow_nan=False), st.floats(0, H - 1, allow_nan=False))


def test_smart_resize_matches_qwen_vl_utils() -> None:
    assert smart_resize(480, 640) == (476, 644)
    h, w = smart_resize(4000, 6000, max_pixels=1280 * 28 * 28)
    assert h % 28 == 0 and w % 28 == 0 and h * w <= 1280 * 28 * 28
    assert smart_resize(20, 20) == (56, 56)  # scaled up to min_pixels


@pytest.mark.parametrize(
    ("reply", "convention", "expected"),
    [
        ("[(0.5, 0.25), (0.25, 0.5)]", "normalized", [(320.0, 120.0), (160.0, 240.0)]),
        (
            "The points are [(376, 309), (380.5, 312)].",
            "absolute",
            [(376.0, 309.0), (380.5, 312.0)],
        ),
        ("[(500, 500)]", "0-1000", [(320.0, 240.0)]),
        ('```json\n[{"point_2d": [322, 238], "label": "cup"}]\n```', "resized", [(320.0, 240.0)]),
        ('[{"point_2d": [322, 238]}, {"point_2d": [644, 476]}]', "resized", [(320.0, 240.0)]),
        (
            '<points x1="10.5" y1="20" x2="30" y2="40" alt="cup">the cup</points>',
            "absolute",
            [(10.5, 20.0), (30.0, 40.0)],
        ),
        ('<point x="0.5" y="0.5">cup</point>', "normalized", [(320.0, 240.0)]),
    ],
)
def test_formats_and_conventions(reply: str, convention: str, expected: list) -> None:
    assert flat(parse_points(reply, W, H, convention).points) == pytest.approx(flat(expected))


def test_boxes_count_as_their_centres_and_are_kept() -> None:
    parsed = parse_points('```json\n[{"bbox_2d": [100, 100, 200, 300], "label": "tv"}]\n```', W, H)
    assert parsed.boxes == ((100.0, 100.0, 200.0, 300.0),) and parsed.points == ((150.0, 200.0),)
    parsed = parse_points("[(100, 100, 200, 300), (5, 5)]", W, H)
    assert parsed.points == ((5.0, 5.0), (150.0, 200.0)) or parsed.points == (
        (150.0, 200.0),
        (5.0, 5.0),
    )


def test_points_outside_the_image_are_rejected_or_clipped() -> None:
    parsed = parse_points("[(700, 100), (10, 10)]", W, H)
    assert parsed.points == ((10.0, 10.0),) and parsed.dropped == 1
    assert parse_points("[(700, -5)]", W, H, out_of_image="clip").points == ((639.0, 0.0),)
    with pytest.raises(PointParseError, match="outside the 640x480 image"):
        parse_points("[(700, 900)]", W, H)


@pytest.mark.parametrize("reply", ["[]", "None.", "no", "Not visible"])
def test_nothing_here_is_a_valid_empty_answer(reply: str) -> None:
    assert parse_points(reply, W, H).points == ()


@pytest.mark.parametrize(
    "reply", ["", "I think it is on the left", "[(1, 2", '{"point_2d": "x"}', "[(nan, 1)]", None]
)
def test_unreadable_replies_raise_the_typed_error(reply) -> None:
    with pytest.raises(PointParseError):
        parse_points(reply, W, H)


@given(st.lists(coords, min_size=1, max_size=8))
def test_tuple_round_trip(points) -> None:
    parsed = parse_points(format_points(points), W, H)
    assert flat(parsed.points) == pytest.approx(flat(points), abs=0.006)


@given(st.lists(coords, min_size=1, max_size=8))
def test_qwen_json_round_trip_through_smart_resize(points) -> None:
    input_h, input_w = smart_resize(H, W)
    model = [{"point_2d": [x * input_w / W, y * input_h / H], "label": "thing"} for x, y in points]
    reply = f"```json\n{json.dumps(model)}\n```"
    parsed = parse_points(reply, W, H, Convention.RESIZED)
    assert flat(parsed.points) == pytest.approx(flat(points), abs=1e-6)


@settings(max_examples=300)
@given(st.text(max_size=200))
def test_garbage_never_raises_anything_but_the_typed_error(text: str) -> None:
    try:
        parsed = parse_points(text, W, H)
    except PointParseError:
        return
    assert all(0 <= x <= W - 1 and 0 <= y <= H - 1 for x, y in parsed.points)
