"""The OpenAI-compatible backends with the real `openai` client over HTTP on 127.0.0.1."""

from __future__ import annotations

import json
import re
import socket
import time

import numpy as np
import pytest

from nava3_bt.drivers.camera import RGBDFrame
from nava3_bt.errors import UserError
from nava3_bt.frames import CameraIntrinsics
from nava3_bt.models.interfaces import GoalInference, RegionOption
from nava3_bt.models.openai_backend import (
    ModelError,
    OpenAIChat,
    OpenAIEndpoint,
    OpenAIPointer,
    OpenAIReasoner,
)
from nava3_bt.models.point_parsing import parse_points
from nava3_bt.models.prompts import GLOBAL, Prompts
from tests.openai_server import FakeOpenAI
from tests.worker_groups import TWO_AT_A_TIME

pytestmark = pytest.mark.realtime  # keeps to wall-clock time: run alone (scripts/test.sh)

KEY = "sk-test-do-not-log"
REGIONS = [
    RegionOption("Tea Room", "room", ()),
    RegionOption("Balcony", "room", ()),
    RegionOption("Workstation", "room", ()),
]


@pytest.fixture
def server(monkeypatch):
    monkeypatch.setenv("NAVA3_TEST_KEY", KEY)
    fake = FakeOpenAI()
    yield fake
    fake.close()


def chat(server: FakeOpenAI, **overrides) -> OpenAIChat:
    settings = {"timeout": 2.0, "max_retries": 2, **overrides}
    return OpenAIChat(
        OpenAIEndpoint(
            base_url=server.base_url, model="test-vlm", api_key_env="NAVA3_TEST_KEY", **settings
        )
    )


def _frame() -> RGBDFrame:
    k = CameraIntrinsics.d435i_color_640x480()
    return RGBDFrame(
        rgb=np.zeros((480, 640, 3), np.uint8),
        depth=np.ones((480, 640), np.float32),
        intrinsics=k,
        base_from_camera=np.eye(4),
        timestamp=0.0,
    )


def test_reasoner_sends_the_papers_prompt_with_the_image_and_reads_json(server: FakeOpenAI) -> None:
    server.script = [
        "I think a coffee machine, in the tea room.",
        '{"object": "coffee machine", "query": "coffee machine", "regions": ["Tea Room", "Pantry"]}',
    ]
    goal = OpenAIReasoner(chat(server)).infer_goal(
        "I want a cup of coffee", REGIONS, np.zeros((8, 8, 3), np.uint8)
    )
    assert goal.target_object == "coffee machine"
    assert goal.ranked_regions == (
        "Tea Room",
        "Balcony",
        "Workstation",
    )  # unknown labels dropped, rest appended
    first = server.requests[0]["messages"][0]["content"]
    assert first[0]["type"] == "image_url" and first[0]["image_url"]["url"].startswith(
        "data:image/png;base64,"
    )
    assert first[1]["text"].startswith(GLOBAL.format(instruction="I want a cup of coffee"))
    assert server.requests[1]["response_format"] == {"type": "json_object"}
    headers = {k.lower(): v for k, v in server.headers[0].items()}
    assert headers["authorization"] == f"Bearer {KEY}"


def test_reasoner_falls_back_to_the_demos_follow_up_questions(server: FakeOpenAI) -> None:
    server.script = [
        "Probably the clothes hanger on the balcony.",
        "Sorry, no JSON here.",
        "clothes hanger.",
        "The Balcony.",
    ]
    goal = OpenAIReasoner(chat(server)).infer_goal("Help me hang out the clothes", REGIONS, None)
    assert (goal.target_object, goal.ranked_regions[0]) == ("clothes hanger", "Balcony")


def test_pointer_uses_robopoints_format_and_normalised_coordinates(server: FakeOpenAI) -> None:
    server.script = ["[(0.5, 0.5), (0.25, 0.75)]"]
    pointer = OpenAIPointer(chat(server))
    reply = pointer.point(_frame(), "cup by the window")
    assert parse_points(reply, 640, 480, pointer.convention).points == (
        (320.0, 240.0),
        (160.0, 360.0),
    )
    text = server.requests[0]["messages"][0]["content"][1]["text"]
    assert (
        text.startswith("Locate several points on the cup by the window.") and "normalized" in text
    )


def test_decide_reads_the_first_word(server: FakeOpenAI) -> None:
    server.script = ["Continue: the far corner is unexplored.", "switch - nothing here"]
    reasoner = OpenAIReasoner(chat(server))
    goal = GoalInference("kettle", "kettle", ("Tea Room",), "")
    assert reasoner.decide(goal, "Tea Room", [], None, 1).action == "continue"
    assert reasoner.decide(goal, "Tea Room", [], None, 1).action == "switch"


@pytest.mark.parametrize("fault", [("status", 500), ("retry_after", 0)])
def test_transient_faults_are_retried_with_backoff(server: FakeOpenAI, fault) -> None:
    server.script = [fault, "[(0.5, 0.5)]"]
    assert OpenAIPointer(chat(server)).point(_frame(), "cup") == "[(0.5, 0.5)]"
    assert len(server.requests) == 2


@pytest.mark.parametrize(
    ("fault", "message"),
    [
        (("hang", 5.0), "no reply within 1 s"),
        (("malformed",), "unreadable response"),
        (("no_choices",), "has no choices"),
        (("status", 400), "HTTP 400"),
    ],
)
def test_hard_faults_are_typed_errors(server: FakeOpenAI, fault, message: str) -> None:
    server.script = [fault, fault, fault]
    pointer = OpenAIPointer(chat(server, timeout=1.0, max_retries=0))
    start = time.monotonic()
    with pytest.raises(ModelError, match=message):
        pointer.point(_frame(), "cup")
    assert time.monotonic() - start < 4.0


def test_start_up_checks_name_the_problem(monkeypatch) -> None:
    monkeypatch.delenv("NAVA3_MISSING_KEY", raising=False)
    with pytest.raises(UserError, match="API key variable NAVA3_MISSING_KEY is not set"):
        OpenAIChat(
            OpenAIEndpoint(base_url="http://127.0.0.1:9/v1", api_key_env="NAVA3_MISSING_KEY")
        )
    monkeypatch.setenv("NAVA3_TEST_KEY", KEY)
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]  # nothing listens here once closed
    with pytest.raises(UserError, match=rf"127.0.0.1:{port}/v1 refuses connections"):
        OpenAIChat(
            OpenAIEndpoint(base_url=f"http://127.0.0.1:{port}/v1", api_key_env="NAVA3_TEST_KEY")
        )


def test_prompt_overrides(server: FakeOpenAI) -> None:
    prompts = Prompts.from_config({"point": "Point at the {query}. Use [(x, y)] in 0-1."})
    server.script = ["[(0.1, 0.1)]"]
    OpenAIPointer(chat(server), prompts).point(_frame(), "kettle")
    assert (
        server.requests[0]["messages"][0]["content"][1]["text"]
        == "Point at the kettle. Use [(x, y)] in 0-1."
    )
    with pytest.raises(UserError, match="unknown prompt template"):
        Prompts.from_config({"pointing": "x"})
    assert KEY not in json.dumps(server.requests)  # the key travels in the header only


def _reasoning_vlm(body) -> str:
    """Answers like a reasoning VLM would for the coffee instruction."""
    text = body["messages"][-1]["content"][-1]["text"]
    if "JSON only" in text:
        return json.dumps(
            {"object": "coffee machine", "query": "coffee machine", "regions": ["Tea Room"]}
        )
    if "'continue' or 'switch'" in text:
        return "switch: not here"
    return "To make coffee I need a coffee machine; tea rooms have them. Answer: coffee machine, Tea Room."


@TWO_AT_A_TIME
def test_a_mission_with_the_openai_reasoner_survives_a_server_error(
    server: FakeOpenAI, tmp_path
) -> None:
    import subprocess
    import sys

    server.responder = _reasoning_vlm
    server.script = [("status", 500)]  # the first call fails once and is retried
    models = tmp_path / "models.yaml"
    models.write_text(
        f"reasoner: {{backend: openai, base_url: '{server.base_url}', model: test-vlm, api_key_env: NAVA3_TEST_KEY}}\n"
    )
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "nava3_bt.cli",
            "run",
            "--instruction",
            "I want a cup of coffee",
            "--models",
            str(models),
            "--goal",
            "coffee_machine",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout.strip().splitlines()[-1])
    assert report["success"] and report["regions_visited"][0] == "Tea Room"
    assert len(server.requests) >= 3  # the failed call, its retry, the extraction
    assert KEY not in result.stdout + result.stderr


def test_a_bad_models_file_is_one_line(tmp_path) -> None:
    import subprocess
    import sys

    models = tmp_path / "models.yaml"
    models.write_text("reasoner: {backend: openai, base_urll: 'http://127.0.0.1:1/v1'}\n")
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "nava3_bt.cli",
            "run",
            "--instruction",
            "coffee",
            "--models",
            str(models),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "reasoner: unknown option(s) base_urll" in result.stderr


def test_fallback_chain_answers_with_the_offline_reasoner_and_says_why(server: FakeOpenAI) -> None:
    from nava3_bt.models.registry import build_reasoner
    from nava3_bt.models.sentence_embeddings import shared_embedder

    server.script = [("status", 503)] * 5
    config = {
        "reasoner": {
            "backend": "openai",
            "base_url": server.base_url,
            "model": "test-vlm",
            "api_key_env": "NAVA3_TEST_KEY",
            "max_retries": 0,
            "fallback": "offline",
        }
    }
    reasoner = build_reasoner(None, config, shared_embedder)
    goal = reasoner.infer_goal("I want a cup of coffee", REGIONS, None)
    assert goal.target_object == "coffee machine"
    assert goal.rationale.startswith(
        "[openai:test-vlm failed (test-vlm: HTTP 503); answered by offline]"
    )
    assert reasoner.fallbacks == [goal.rationale.split("] ")[0] + "]"]


def test_nava3_point_prints_and_draws_the_points(server: FakeOpenAI, tmp_path) -> None:
    import subprocess
    import sys

    import cv2

    image = tmp_path / "view.png"
    cv2.imwrite(str(image), np.zeros((480, 640, 3), np.uint8))
    models = tmp_path / "models.yaml"
    models.write_text(
        f"pointer: {{backend: openai, base_url: '{server.base_url}', model: test-vlm, api_key_env: NAVA3_TEST_KEY}}\n"
    )
    server.script = ["[(0.5, 0.5), (0.25, 0.25)]"]
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "nava3_bt.cli",
            "point",
            "--image",
            str(image),
            "--query",
            "cup",
            "--models",
            str(models),
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    answer = json.loads(result.stdout)
    assert answer["points"] == [[320.0, 240.0], [160.0, 120.0]]
    drawn = cv2.imread(answer["image"])
    assert tuple(drawn[240, 320]) == (0, 0, 255) and tuple(drawn[10, 10]) == (0, 0, 0)
    bad = subprocess.run(
        [
            sys.executable,
            "-m",
            "nava3_bt.cli",
            "point",
            "--image",
            str(tmp_path / "none.png"),
            "--query",
            "cup",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2 and "not an image" in bad.stderr


def test_token_counts_land_on_the_call_record(server: FakeOpenAI) -> None:
    from nava3_bt.workers import WorkerPool

    server.script = ["[(0.5, 0.5)]"]
    pointer = OpenAIPointer(chat(server))
    pool = WorkerPool(name="models")
    call = pool.submit(pointer.name, "point", "cup", pointer.point, _frame(), "cup")
    pool.end_tick()
    call.future.result(timeout=10)
    record = pool.records[0]
    assert (record.prompt_tokens, record.completion_tokens) == (11, 7)  # the server's usage block
    assert record.reply == "[(0.5, 0.5)]" and record.seconds > 0
    pool.shutdown()


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("reasoner: [1, 2]\n", "each a mapping"),
        ("pointer: {backend: transformers, path: 5}\n", "pointer.path: expected str, got 5"),
        ("pointer: {backend: transformers}\n", "pointer: missing option(s) path"),
        ("reasoner: {backend: offline, fallback: 5}\n", "reasoner.fallback is a backend name"),
        (
            "reasoner: {backend: openai, timeout: abc}\n",
            "reasoner.timeout: expected float, got 'abc'",
        ),
    ],
)
def test_malformed_models_files_are_one_line_errors(tmp_path, text: str, expected: str) -> None:
    from nava3_bt.models.registry import build_pointer, build_reasoner, load_models_file

    path = tmp_path / "models.yaml"
    path.write_text(text)
    with pytest.raises(UserError, match=re.escape(expected)):
        config = load_models_file(path)
        build_reasoner(None, config, lambda: None) if "reasoner" in config else build_pointer(
            None, config, None
        )
