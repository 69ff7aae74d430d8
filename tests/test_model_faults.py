"""Model failures are named and bounded (issue 18): whole missions against an OpenAI-compatible
server on 127.0.0.1 (tests/openai_server.py) through the real `openai` client.

Each fault must end the mission in bounded wall time with a reason that names the model and
the failure, the base stopped; the configured API key must appear in nothing the run prints
or writes, even when the endpoint echoes the request's Authorization header.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest

from nava3_bt.cli import build_parser
from nava3_bt.cli.run import run_mission
from nava3_bt.frames import Pose2D
from nava3_bt.limits import BREAKER_FAILURES
from nava3_bt.mission.context import MissionSettings
from nava3_bt.mission.sim import SimMission, SimMissionConfig
from nava3_bt.models.registry import load_models_file
from tests.openai_server import FakeOpenAI
from tests.worker_groups import TWO_AT_A_TIME

# Keeps to wall-clock time (scripts/test.sh): the whole missions two at a time, the budget's
# timing alone.
pytestmark = pytest.mark.realtime

START = Pose2D(3.0, 5.5, 0.0)
KEY = "sk-fault-test-0123456789abcdef"
INSTRUCTION = "I want a cup of coffee"


@pytest.fixture
def server(monkeypatch):
    monkeypatch.setenv("NAVA3_FAULT_KEY", KEY)
    fake = FakeOpenAI()
    yield fake
    fake.close()


def _models_file(tmp_path: Path, server: FakeOpenAI, roles: dict[str, str]) -> Path:
    """`roles`: section -> extra YAML options (fallback etc.)."""
    endpoint = (
        f"backend: openai, base_url: '{server.base_url}', model: test-vlm,"
        " api_key_env: NAVA3_FAULT_KEY, timeout: 0.5, max_retries: 0"
    )
    path = tmp_path / "models.yaml"
    path.write_text("".join(f"{role}: {{{endpoint}{extra}}}\n" for role, extra in roles.items()))
    return path


def _run(
    tmp_path: Path, models: Path, capsys, *flags: str
) -> tuple[int, dict, str, str, SimMission]:
    """`nava3 run --json` through the CLI's own views and recorders; (status, report, out, err)."""
    args = build_parser().parse_args(
        ["run", "--instruction", INSTRUCTION, "--models", str(models), "--json", *flags]
    )
    mission = SimMission(
        SimMissionConfig(
            world="office",
            instruction=INSTRUCTION,
            start=START,
            models=load_models_file(models),
            settings=MissionSettings(
                mission_timeout=args.timeout,
                views_per_scan=4,
                model_budget=args.model_budget,
            ),
        )
    )
    status = run_mission(args, mission)
    captured = capsys.readouterr()
    report = json.loads(captured.out.strip().splitlines()[-1])
    return status, report, captured.out, captured.err, mission


@pytest.mark.parametrize(
    ("fault", "failure"),
    [
        (("status", 500), "test-vlm: HTTP 500"),
        (("retry_after", 0), "test-vlm: HTTP 429"),
        (("hang", 3.0), "test-vlm: no reply within 0.5 s"),
        (("malformed",), "test-vlm: unreadable response"),
        (("close_mid_reply",), "closed the connection before the reply was complete"),
        ("I am a language model and I like turtles.", "no points in the reply"),
        ("[(nan, nan), (NaN, 0.5)]", "no points in the reply"),
    ],
    ids=["500", "429", "hang", "garbage", "closed-mid-reply", "nonsense-text", "nan-points"],
)
@TWO_AT_A_TIME
def test_a_failing_pointer_trips_the_breaker_and_is_named(
    server: FakeOpenAI, tmp_path: Path, capsys, fault, failure: str
) -> None:
    server.responder = lambda body: fault
    models = _models_file(tmp_path, server, {"pointer": ""})
    began = time.monotonic()
    status, report, _, _, mission = _run(tmp_path, models, capsys)
    seconds = time.monotonic() - began
    assert status == 1 and report["outcome"] == "failure"
    reason = report["failure_reason"]
    assert reason.startswith(
        f"pointer openai:test-vlm failed {BREAKER_FAILURES} calls in a row: "
    ), reason
    assert failure in reason, reason
    # Bounded: the breaker's calls, not 250-500 requests over every region.
    assert len(server.requests) == BREAKER_FAILURES
    assert seconds < 60.0, f"{seconds:.0f} s"
    assert mission.sim.base.command == (0.0, 0.0, 0.0)


@TWO_AT_A_TIME
def test_one_failure_among_answers_does_not_trip_the_breaker(
    server: FakeOpenAI, tmp_path: Path, capsys
) -> None:
    """Failures must be consecutive: a "none" answer between them resets the count."""
    replies = iter([("status", 500)] * (BREAKER_FAILURES - 1) + ["none"] * 1000)
    server.responder = lambda body: next(replies) if "Locate several" in str(body) else "[]"
    models = _models_file(tmp_path, server, {"pointer": ""})
    _, report, _, _, _ = _run(tmp_path, models, capsys, "--timeout", "60")
    assert "calls in a row" not in report["failure_reason"], report["failure_reason"]
    assert len(server.requests) > BREAKER_FAILURES


@TWO_AT_A_TIME
def test_a_nonsense_reasoner_is_a_failure_that_names_it(
    server: FakeOpenAI, tmp_path: Path, capsys
) -> None:
    server.responder = lambda body: "Lorem ipsum dolor sit amet, consectetur adipiscing elit sed."
    models = _models_file(tmp_path, server, {"reasoner": ""})
    began = time.monotonic()
    status, report, _, _, mission = _run(tmp_path, models, capsys)
    assert status == 1
    assert report["failure_reason"].startswith("reasoning failed: openai:test-vlm: ")
    assert "sentence, not an object" in report["failure_reason"]
    assert report["target_object"] is None and report["path_length_m"] == 0.0
    assert time.monotonic() - began < 60.0
    assert mission.sim.base.command == (0.0, 0.0, 0.0)


@TWO_AT_A_TIME
def test_fallback_offline_catches_a_nonsense_reasoner(
    server: FakeOpenAI, tmp_path: Path, capsys
) -> None:
    server.responder = lambda body: "blue"  # one word, no known object, no region
    models = _models_file(tmp_path, server, {"reasoner": ", fallback: offline"})
    status, report, _, _, _ = _run(tmp_path, models, capsys)
    assert report["target_object"] == "coffee machine"  # the offline reasoner's answer
    assert "nonsense reply" in report["rationale"] and "answered by offline" in report["rationale"]
    assert status == 0, report["failure_reason"]


@TWO_AT_A_TIME
def test_an_echoed_key_is_in_nothing_the_run_prints_or_writes(
    server: FakeOpenAI, tmp_path: Path, capsys
) -> None:
    """The endpoint puts the request's headers (Authorization: Bearer KEY) in every reply."""
    server.responder = lambda body: ("echo_headers",)
    models = _models_file(tmp_path, server, {"reasoner": ", fallback: offline", "pointer": ""})
    record, report_dir = tmp_path / "run.jsonl", tmp_path / "report"
    _, report, out, err, _ = _run(
        tmp_path, models, capsys, "--record", str(record), "--report", str(report_dir)
    )
    assert any(KEY in str(h) for h in server.headers)  # the key was sent, and echoed back
    assert "Bearer [REDACTED]" in record.read_text()  # the echo was recorded, masked
    assert "pointer openai:test-vlm failed" in report["failure_reason"]
    written = [record.read_text(), *(p.read_text() for p in report_dir.glob("*.html"))]
    for text in (out, err, json.dumps(report), *written):
        assert KEY not in text


@TWO_AT_A_TIME
def test_without_a_goal_the_score_is_against_the_targets_category(
    server: FakeOpenAI, tmp_path: Path, capsys
) -> None:
    """A pointer that answers a point in every view must not "succeed" on whatever it hit."""
    server.responder = lambda body: "[(0.5, 0.5)]" if "Locate several" in str(body) else "[]"
    models = _models_file(tmp_path, server, {"pointer": ""})
    status, report, _, _, _ = _run(tmp_path, models, capsys, "--timeout", "120")
    # The pointer's points are dropped as inconsistent, so the search goes through the ranked
    # candidates (coffee machine first); the score is against the last one's category.
    assert "coffee machine" in str(report["candidates"]).split("coffee table")[0]
    from nava3_bt.models.object_knowledge import lookup
    from nava3_bt.sim_stubs.world_file import load_world

    category = load_world("office").solid(report["target_instance"]).category
    entry = lookup(report["target_object"])
    assert entry.matches_category(category) if entry else category == report["target_object"]
    assert "target's category" in report["target_instance_source"]
    assert status == (0 if report["success"] else 1)


def test_the_model_time_budget_bounds_a_simulated_mission_in_wall_time(
    server: FakeOpenAI, tmp_path: Path, capsys
) -> None:
    """The mission clock stands still while a model answers; the budget bounds the wall time."""
    server.responder = lambda body: ("hang", 6.0)
    endpoint = (
        f"backend: openai, base_url: '{server.base_url}', model: test-vlm,"
        " api_key_env: NAVA3_FAULT_KEY, timeout: 5.0, max_retries: 0"
    )
    models = tmp_path / "models.yaml"
    models.write_text(f"pointer: {{{endpoint}}}\n")
    began = time.monotonic()
    status, report, _, _, mission = _run(tmp_path, models, capsys, "--model-budget", "2")
    seconds = time.monotonic() - began
    assert status == 1
    assert report["failure_reason"].startswith("model time budget used up"), report
    assert "budget 2 s per mission in simulation" in report["failure_reason"]
    assert report["mission_time_s"] < 60.0 and seconds < 20.0, seconds  # not 5 calls x 5 s
    assert mission.sim.base.command == (0.0, 0.0, 0.0)
