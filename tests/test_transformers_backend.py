"""The transformers backend on a tiny randomly initialised Qwen2.5-VL built in the test."""

from __future__ import annotations

import json

import numpy as np
import pytest

from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.errors import UserError
from nava3_bt.frames import CameraIntrinsics
from nava3_bt.models.point_parsing import parse_points, smart_resize
from nava3_bt.models.prompts import GLOBAL
from nava3_bt.models.transformers_backend import LocalCheckpoint, QwenVL, TransformersPointer
from tests.tiny_qwen import build_tiny_qwen


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    return build_tiny_qwen(tmp_path_factory.mktemp("tiny-qwen"))


def _frame() -> RGBDFrame:
    rng = np.random.default_rng(0)
    return RGBDFrame(
        rgb=rng.integers(0, 255, (480, 640, 3), dtype=np.uint8),
        depth=np.ones((480, 640), np.float32),
        intrinsics=CameraIntrinsics.d435i_color_640x480(),
        base_from_camera=np.eye(4),
        timestamp=0.0,
    )


def test_loads_builds_the_chat_processes_a_frame_and_generates(checkpoint) -> None:
    qwen = QwenVL(LocalCheckpoint(path=checkpoint, dtype="float32", max_new_tokens=6))
    reply, input_size = qwen.generate(_frame().rgb, "Locate several points on the cup.")
    assert isinstance(reply, str)
    assert input_size == smart_resize(480, 640)  # what Qwen's processor does to 640x480
    # Random weights say nothing readable: the pointer hands the leaf the raw text to retry on.
    answer = TransformersPointer(qwen).point(_frame(), "cup")
    assert isinstance(answer, str)


def test_a_scripted_reply_survives_resize_and_back_within_a_pixel(checkpoint, monkeypatch) -> None:
    qwen = QwenVL(LocalCheckpoint(path=checkpoint, dtype="float32"))
    original = (401.0, 123.0)  # a point in the 640x480 frame
    input_h, input_w = smart_resize(480, 640)
    model_x, model_y = round(original[0] * input_w / 640), round(original[1] * input_h / 480)
    script = "```json\n" + json.dumps([{"point_2d": [model_x, model_y], "label": "cup"}]) + "\n```"
    tokens = qwen.processor.tokenizer(script, return_tensors="pt")["input_ids"]
    real_generate = qwen.model.generate

    prompts: list[str] = []

    def scripted(**batch):
        import torch

        assert real_generate is not None and "pixel_values" in batch
        prompts.append(qwen.processor.tokenizer.decode(batch["input_ids"][0]))
        return torch.cat([batch["input_ids"], tokens], dim=1)

    monkeypatch.setattr(qwen.model, "generate", scripted)
    pointer = TransformersPointer(qwen)
    assert pointer.preset.name == "resized"  # the backend's default convention
    answer = pointer.point(_frame(), "cup")
    ((x, y),) = parse_points(answer, 640, 480, "absolute").points
    assert abs(x - original[0]) <= 1.0 and abs(y - original[1]) <= 1.0
    # The prompt asked for what was read: Qwen's pixel JSON, not RoboPoint's 0-1 tuples.
    assert "point_2d" in prompts[0] and "between 0 and 1" not in prompts[0]
    assert "not visible" in prompts[0]


def test_a_not_visible_reply_is_not_seen_and_the_presence_check_is_asked(
    checkpoint, monkeypatch
) -> None:
    qwen = QwenVL(LocalCheckpoint(path=checkpoint, dtype="float32"))
    replies = iter(["[]", "no, there is none"])
    monkeypatch.setattr(qwen, "run", lambda batch: next(replies))
    pointer = TransformersPointer(qwen)
    assert pointer.verifies  # on by default for the local backend
    assert parse_points(pointer.point(_frame(), "cup"), 640, 480, "absolute").points == ()
    assert pointer.verify(_frame(), "cup") == "no, there is none"


def test_bad_checkpoints_are_clear_errors(tmp_path) -> None:
    with pytest.raises(UserError, match=r"has no config\.json"):
        QwenVL(LocalCheckpoint(path=tmp_path / "nowhere"))


def test_a_mission_can_point_with_the_local_checkpoint(checkpoint, tmp_path) -> None:
    """Configuration alone selects the backend; random weights never find the target, so the
    mission must end in FAILURE with a reason and the base stopped, not crash."""
    from nava3_bt.mission.context import MissionSettings
    from nava3_bt.mission.sim import SimMission, SimMissionConfig
    from nava3_bt.models.registry import load_models_file

    models = tmp_path / "models.yaml"
    models.write_text(
        f"pointer: {{backend: transformers, path: '{checkpoint}', dtype: float32, max_new_tokens: 4}}\n"
    )
    mission = SimMission(
        SimMissionConfig(
            world="office",
            instruction="I want a cup of coffee",
            models=load_models_file(models),
            settings=MissionSettings(
                waypoints_per_region=1, views_per_scan=2, mission_timeout=60.0
            ),
        )
    )
    assert mission.context.pointer.name.startswith("transformers:")
    report = mission.run()
    assert not report.success and report.failure_reason
    assert "SIMULATED" not in report.perception
    assert mission.sim.base.command == (0.0, 0.0, 0.0)  # stopped on the way out...
    for _ in range(50):
        mission.sim.step(0.02)
    assert mission.sim.base.velocity == (0.0, 0.0, 0.0)  # ...and at rest a second later


def test_the_reasoner_runs_the_papers_prompts_on_the_local_checkpoint(checkpoint) -> None:
    """Random weights give no JSON: the reasoner falls back to the follow-up questions and
    still returns a typed result (or a typed error), never a crash."""
    from nava3_bt.models.chat_reasoner import ModelError
    from nava3_bt.models.interfaces import RegionOption
    from nava3_bt.models.transformers_backend import TransformersReasoner

    qwen = QwenVL(LocalCheckpoint(path=checkpoint, dtype="float32", max_new_tokens=5))
    asked: list[list[dict]] = []
    complete = qwen.complete

    def recording(messages, json_reply=False):
        asked.append(messages)
        return complete(messages, json_reply)

    qwen.complete = recording
    reasoner = TransformersReasoner(qwen)
    regions = [RegionOption("Tea Room", "room", ()), RegionOption("Balcony", "room", ())]
    try:
        goal = reasoner.infer_goal(
            "I want a cup of coffee", regions, np.zeros((60, 80, 3), np.uint8)
        )
    except ModelError:
        goal = None
    # The local model really was asked the paper's prompt, with the global view as an image.
    first = asked[0][0]["content"]
    assert first[0]["type"] == "image"
    assert first[1]["text"].startswith(GLOBAL.format(instruction="I want a cup of coffee"))
    assert len(asked) >= 2  # then the extraction (JSON, or the follow-up questions)
    if goal is not None:
        assert set(goal.ranked_regions) == {"Tea Room", "Balcony"}
