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
from nava3_bt.models.point_conventions import PRESETS, preset
from nava3_bt.sim_stubs.sim_pointer import SimPointer
from tests.openai_server import FakeOpenAI
from tests.point_replies import reply_in
from tests.worker_groups import TWO_AT_A_TIME

# Whole missions in wall-clock time, two at a time (scripts/test.sh).
pytestmark = [pytest.mark.realtime, TWO_AT_A_TIME]

START = Pose2D(3.0, 5.5, 0.0)


def _digest(rgb: np.ndarray) -> str:
    return hashlib.sha1(np.ascontiguousarray(rgb).tobytes()).hexdigest()


class GroundTruthVLM:
    """Answers the reasoner's and the pointer's prompts for the coffee mission, pointing in
    the point convention the prompt asks for (`convention`); `hallucinate`: points somewhere
    in every view, as a VLM asked to point often does, while answering presence truthfully."""

    def __init__(self, convention: str = "normalized", hallucinate: bool = False) -> None:
        self.frames: dict[str, object] = {}
        self.pointer: SimPointer | None = None
        self.convention = convention
        self.hallucinate = hallucinate
        self.verified: list[bool] = []

    def _frame(self, content):
        url = content[0]["image_url"]["url"]
        png = np.frombuffer(base64.b64decode(url.split(",", 1)[1]), np.uint8)
        rgb = cv2.cvtColor(cv2.imdecode(png, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
        return self.frames.get(_digest(rgb))

    def _truth(self, frame, query: str) -> list[tuple[float, float]]:
        reply = self.pointer.point(frame, query)
        return [tuple(p) for p in json.loads(reply.replace("(", "[").replace(")", "]"))]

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
            assert preset(self.convention).suffix in text  # the format asked is the one written
            frame = self._frame(content)
            if frame is None:
                return reply_in(self.convention, [], 640, 480)
            query = text.removeprefix("Locate several points on the ").split(".")[0]
            points = self._truth(frame, query)
            if self.hallucinate:
                # Somewhere in every view, different each time: nothing the views agree on.
                rng = np.random.default_rng(int(_digest(frame.rgb)[:8], 16))
                points = [(float(rng.uniform(40, 600)), float(rng.uniform(200, 440)))]
            return reply_in(self.convention, points, 640, 480)
        if text.startswith("Is there a"):
            frame = self._frame(content)
            query = text.removeprefix("Is there a ").split(" in this image")[0]
            present = frame is not None and bool(self._truth(frame, query))
            self.verified.append(present)
            return "yes" if present else "no"
        if "worth exploring" in text:
            return "[]"
        return "The coffee machine should be in the Tea Room."


@pytest.fixture
def server(monkeypatch):
    monkeypatch.setenv("NAVA3_TEST_KEY", "sk-test")
    fake = FakeOpenAI()
    yield fake
    fake.close()


def _mission(
    server: FakeOpenAI, vlm: GroundTruthVLM, timeout: float = 2.0, mission_timeout: float = 240.0
) -> SimMission:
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
            models={
                "reasoner": dict(endpoint),
                "pointer": {**endpoint, "convention": vlm.convention},
            },
            settings=MissionSettings(mission_timeout=mission_timeout),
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
    # Verification is on for HTTP pointers: the detection used was confirmed first.
    assert report.perception_checks["verify:present"] >= 1 and vlm.verified[-1]


@pytest.mark.parametrize("convention", [c for c in PRESETS if c != "normalized"])
def test_each_point_convention_finds_the_coffee_machine_over_http(server, convention) -> None:
    vlm = GroundTruthVLM(convention)
    mission = _mission(server, vlm)
    report = mission.run()
    assert report.success, (convention, report.failure_reason)
    assert report.perception_checks.get("point:refused", 0) >= 1  # views without it said so


def test_a_pointer_hallucinating_in_every_view_is_never_approached(server) -> None:
    vlm = GroundTruthVLM(hallucinate=True)
    mission = _mission(server, vlm, mission_timeout=90.0)
    report = mission.run()
    assert not report.success
    assert report.target_position is None  # nothing it claimed was ever projected and driven to
    checks = report.perception_checks
    assert checks.get("point:inconsistent", 0) >= 8 and "point:refused" not in checks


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
