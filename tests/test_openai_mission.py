"""Whole missions with both models behind an OpenAI-compatible server on 127.0.0.1.

The server answers from the simulator's ground truth: the camera's frames are remembered
by content, so when the pointer's request carries a frame, the server finds its instance
mask and points inside the instance the query names (SIMULATED perception behind HTTP).
"""

from __future__ import annotations

import base64
import hashlib
import json

import cv2
import numpy as np
import pytest

from nava3_bt.frames import Pose2D
from nava3_bt.mission.context import MissionSettings
from nava3_bt.mission.sim import SimMission, SimMissionConfig
from nava3_bt.sim_stubs.sim_pointer import SimPointer
from tests.openai_server import FakeOpenAI

START = Pose2D(3.0, 5.5, 0.0)


def _digest(rgb: np.ndarray) -> str:
    return hashlib.sha1(np.ascontiguousarray(rgb).tobytes()).hexdigest()


class GroundTruthVLM:
    """Answers the reasoner's and the pointer's prompts for the coffee mission."""

    def __init__(self) -> None:
        self.frames: dict[str, object] = {}
        self.pointer: SimPointer | None = None

    def remember(self, camera) -> None:
        capture = camera.capture

        def remembering():
            frame = capture()
            self.frames[_digest(frame.rgb)] = frame
            return frame

        camera.capture = remembering

    def __call__(self, body) -> str:
        content = body["messages"][-1]["content"]
        text = content[-1]["text"]
        if "JSON only" in text:
            return json.dumps(
                {"object": "coffee machine", "query": "coffee machine", "regions": ["Tea Room"]}
            )
        if "'continue' or 'switch'" in text:
            return "switch"
        if text.startswith("Locate several points on the"):
            url = content[0]["image_url"]["url"]
            png = np.frombuffer(base64.b64decode(url.split(",", 1)[1]), np.uint8)
            rgb = cv2.cvtColor(cv2.imdecode(png, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
            frame = self.frames.get(_digest(rgb))
            if frame is None:
                return "none"
            reply = self.pointer.point(
                frame, text.removeprefix("Locate several points on the ").split(".")[0]
            )
            points = json.loads(reply.replace("(", "[").replace(")", "]"))
            # RoboPoint's convention: normalised coordinates.
            return "[" + ", ".join(f"({x / 640:.4f}, {y / 480:.4f})" for x, y in points) + "]"
        if "worth exploring" in text:
            return "[]"
        return "The coffee machine should be in the Tea Room."


@pytest.fixture
def server(monkeypatch):
    monkeypatch.setenv("NAVA3_TEST_KEY", "sk-test")
    fake = FakeOpenAI()
    yield fake
    fake.close()


def _mission(server: FakeOpenAI, vlm: GroundTruthVLM, timeout: float = 2.0) -> SimMission:
    endpoint = {
        "backend": "openai",
        "base_url": server.base_url,
        "model": "test-vlm",
        "api_key_env": "NAVA3_TEST_KEY",
        "timeout": timeout,
        "max_retries": 1,
    }
    mission = SimMission(
        SimMissionConfig(
            world="office",
            instruction="I want a cup of coffee",
            start=START,
            goal="coffee_machine",
            models={"reasoner": dict(endpoint), "pointer": dict(endpoint)},
            settings=MissionSettings(mission_timeout=240.0),
        )
    )
    vlm.pointer = SimPointer(mission.sim.geometry)
    vlm.remember(mission.sim.camera)
    server.responder = vlm
    return mission


def test_both_models_over_http_find_the_coffee_machine(server: FakeOpenAI) -> None:
    vlm = GroundTruthVLM()
    mission = _mission(server, vlm)
    report = mission.run()
    assert mission.context.pointer.name == "openai:test-vlm"
    assert report.success, report.failure_reason
    assert "SIMULATED" not in report.perception  # the report names the backend it used


@pytest.mark.parametrize(
    "fault", [("status", 500), ("retry_after", 0), ("hang", 3.0), ("malformed",), ("no_choices",)]
)
def test_the_base_stays_safe_under_each_fault(server: FakeOpenAI, fault) -> None:
    vlm = GroundTruthVLM()
    mission = _mission(server, vlm, timeout=1.0)
    calls = {"n": 0}

    def faulty(body):
        calls["n"] += 1
        # Every third call fails: reasoning, pointing and deciding all meet the fault.
        return fault if calls["n"] % 3 == 0 else vlm(body)

    server.responder = faulty
    report = mission.run()
    base = mission.sim.base
    assert base.command == (0.0, 0.0, 0.0)
    assert not base.health().collided
    assert calls["n"] >= 3  # the fault was served
    assert report.outcome in ("success", "failure") and (report.success or report.failure_reason)
