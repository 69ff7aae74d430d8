"""Point-convention presets: the answer format each prompt asks for is the one its parser reads.

Each preset's scripted reply obeys the preset's prompt and is sent through the real `openai`
client from tests/openai_server.py; the point must land within 1 px of the intended pixel.
"""

from __future__ import annotations

import numpy as np
import pytest

from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.errors import UserError
from nava3_bt.frames import CameraIntrinsics
from nava3_bt.models.openai_backend import OpenAIChat, OpenAIEndpoint, OpenAIPointer
from nava3_bt.models.point_conventions import PRESETS, preset
from nava3_bt.models.point_parsing import parse_points, parse_presence
from nava3_bt.models.registry import load_models_file
from tests.openai_server import FakeOpenAI
from tests.point_replies import reply_in

W, H = 640, 480
U, V = 412.3, 137.8  # the pixel each reply means, in the 640x480 frame


def _reply(name: str) -> str:
    """A reply that obeys the preset's prompt, written as the model family writes it."""
    return reply_in(name, [(U, V)], W, H)


# What each preset's prompt must say, so a model that obeys it writes the reply above.
ASKS = {
    "normalized": "between 0 and 1",
    "resized": "point_2d",
    "percent": "percentages (0 to 100)",
    "yx-1000": "[y, x] order normalized to 0-1000",
    "absolute": "pixel coordinates",
    "0-1000": "between 0 and 1000",
}


@pytest.fixture
def server(monkeypatch):
    monkeypatch.setenv("NAVA3_TEST_KEY", "sk-test")
    fake = FakeOpenAI()
    yield fake
    fake.close()


def _pointer(server: FakeOpenAI, convention: str) -> OpenAIPointer:
    endpoint = OpenAIEndpoint(
        base_url=server.base_url,
        model="test-vlm",
        api_key_env="NAVA3_TEST_KEY",
        timeout=2.0,
        convention=convention,
    )
    return OpenAIPointer(OpenAIChat(endpoint))


def _frame() -> RGBDFrame:
    return RGBDFrame(
        rgb=np.zeros((H, W, 3), np.uint8),
        depth=np.ones((H, W), np.float32),
        intrinsics=CameraIntrinsics.d435i_color_640x480(),
        base_from_camera=np.eye(4),
        timestamp=0.0,
    )


def test_every_preset_has_a_reply_and_a_prompt_check() -> None:
    assert set(PRESETS) == set(ASKS)


@pytest.mark.parametrize("name", list(PRESETS))
def test_a_reply_obeying_the_presets_prompt_lands_within_a_pixel(server, name) -> None:
    server.script = [_reply(name)]
    pointer = _pointer(server, name)
    reply = pointer.point(_frame(), "cup")
    prompt = server.requests[0]["messages"][0]["content"][1]["text"]
    assert prompt.startswith("Locate several points on the cup. ")
    assert ASKS[name] in prompt and "not visible" in prompt
    ((x, y),) = parse_points(reply, W, H, pointer.convention).points
    assert abs(x - U) <= 1.0 and abs(y - V) <= 1.0, (name, x, y)


@pytest.mark.parametrize("name", list(PRESETS))
def test_the_presets_not_visible_answer_reads_as_not_seen(server, name) -> None:
    suffix = preset(name).suffix
    answer = reply_in(name, [], W, H)
    assert answer in suffix or "the word none" in suffix
    server.script = [answer]
    pointer = _pointer(server, name)
    assert parse_points(pointer.point(_frame(), "cup"), W, H, pointer.convention).points == ()


def test_the_openai_pointer_defaults_to_robopoints_convention_and_verifies(server) -> None:
    endpoint = OpenAIEndpoint(base_url=server.base_url, api_key_env="NAVA3_TEST_KEY")
    pointer = OpenAIPointer(OpenAIChat(endpoint))
    assert pointer.preset.name == "normalized" and pointer.verifies
    server.script = ["Yes, there is a cup on the table."]
    assert parse_presence(pointer.verify(_frame(), "cup")) is True
    prompt = server.requests[0]["messages"][0]["content"][1]["text"]
    assert prompt.startswith("Is there a cup in this image?")


def test_presence_answers() -> None:
    assert parse_presence("No.") is False and parse_presence(" yes") is True
    assert parse_presence("There might be one") is None and parse_presence(None) is None


def test_an_unknown_convention_in_a_models_file_is_one_line(tmp_path) -> None:
    models = tmp_path / "models.yaml"
    models.write_text("pointer: {backend: openai, convention: pixels}\n")
    with pytest.raises(UserError, match=r"pointer.convention: expected one of normalized, .*"):
        load_models_file(models)
