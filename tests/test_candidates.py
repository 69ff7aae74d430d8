"""Ranked target candidates: the search moves to the next object instead of failing."""

from __future__ import annotations

import py_trees
import pytest

from nava3_bt import blackboard
from nava3_bt.behaviours.select_region import SelectRegion
from nava3_bt.mission.context import MissionSettings
from nava3_bt.models.candidates import candidate_goal, candidate_index, candidate_names
from nava3_bt.models.interfaces import GoalInference, RegionOption
from nava3_bt.models.openai_backend import OpenAIChat, OpenAIEndpoint, OpenAIReasoner
from tests.openai_server import FakeOpenAI
from tests.stubs import make_context
from tests.test_behaviours import run

Status = py_trees.common.Status
EGG = GoalInference(
    "egg",
    "egg",
    ("West", "East"),
    "scripted",
    confidence=0.4,
    candidates=(("egg", 0.4), ("microwave", 0.35), ("frying pan", 0.1), ("stove", 0.05)),
)


@pytest.fixture
def state():
    py_trees.tests.clear_blackboard()
    client = blackboard.reset_mission_state("I would like to fry an egg")
    yield client
    py_trees.tests.clear_blackboard()


def test_candidates_are_three_at_most_and_carry_the_qualifier() -> None:
    goal = GoalInference(
        "cup", "cup by the window", (), "", candidates=(("cup", 0.6), ("mug", 0.3))
    )
    assert candidate_names(EGG) == ["egg", "microwave", "frying pan"]
    mug = candidate_goal(goal, 1)
    assert (mug.target_object, mug.query, candidate_index(mug)) == ("mug", "mug by the window", 1)
    assert candidate_names(mug) == ["cup", "mug"]  # the same ranking from every candidate
    assert candidate_names(GoalInference("kettle", "kettle", (), "")) == ["kettle"]


def test_when_a_candidates_regions_are_exhausted_the_next_candidate_is_searched(state) -> None:
    ctx = make_context(settings=MissionSettings(waypoints_per_region=1))
    state.goal = EGG
    labels = []
    for k in range(6):
        assert run(SelectRegion(name=f"Select{k}", context=ctx), ctx) == Status.SUCCESS
        labels.append((state.goal.target_object, state.region.label))
        state.switch_region = True
    assert labels == [
        ("egg", "West"),
        ("egg", "East"),
        ("microwave", "West"),
        ("microwave", "East"),
        ("frying pan", "West"),
        ("frying pan", "East"),
    ]
    assert run(SelectRegion(name="SelectLast", context=ctx), ctx) == Status.FAILURE
    assert state.failure_reason == (
        "target not found after exploring 6 regions for 3 candidates (egg, microwave, frying pan)"
    )
    assert state.search_exhausted


def test_alternatives_are_searched_in_their_three_likeliest_regions_only(state) -> None:
    regions = [RegionOption(f"R{k}", "room", ()) for k in range(5)]
    ctx = make_context(settings=MissionSettings(waypoints_per_region=1), regions=regions)
    state.goal = GoalInference(
        "egg", "egg", tuple(r.label for r in regions), "", candidates=(("egg", 0.5), ("pan", 0.2))
    )
    seen = []
    while run(SelectRegion(name=f"Select{len(seen)}", context=ctx), ctx) == Status.SUCCESS:
        seen.append((state.goal.target_object, state.region.label))
        state.switch_region = True
    assert seen == [("egg", f"R{k}") for k in range(5)] + [("pan", f"R{k}") for k in range(3)]


def test_a_goal_without_alternatives_fails_as_before(state) -> None:
    ctx = make_context(settings=MissionSettings(waypoints_per_region=1))
    state.goal = GoalInference("cup", "cup", ("West",), "scripted")
    assert run(SelectRegion(name="Select", context=ctx), ctx) == Status.SUCCESS
    state.switch_region = True
    assert run(SelectRegion(name="Select2", context=ctx), ctx) == Status.FAILURE
    assert state.failure_reason == "target not found after exploring 1 regions"


@pytest.fixture
def server(monkeypatch):
    monkeypatch.setenv("NAVA3_TEST_KEY", "sk-test")
    fake = FakeOpenAI()
    yield fake
    fake.close()


def test_the_chat_extraction_asks_for_and_fills_the_alternatives(server: FakeOpenAI) -> None:
    server.script = [
        "An egg is fried on a stove; a microwave could cook it too.",
        '{"object": "egg", "query": "egg", "regions": ["Kitchen"],'
        ' "alternatives": ["microwave", "Egg", "stove", "kettle"]}',
    ]
    endpoint = OpenAIEndpoint(
        base_url=server.base_url, model="test-vlm", api_key_env="NAVA3_TEST_KEY", timeout=2.0
    )
    regions = [RegionOption("Kitchen", "room", ()), RegionOption("Office", "room", ())]
    goal = OpenAIReasoner(OpenAIChat(endpoint)).infer_goal("fry an egg", regions, None)
    assert goal.candidates == (("egg", 1.0), ("microwave", 0.0), ("stove", 0.0))
    assert "alternatives" in server.requests[1]["messages"][-1]["content"][0]["text"]
