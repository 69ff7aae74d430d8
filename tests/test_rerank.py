"""Switching regions "based on previous searches": the Reasoning-VLM re-ranks what is left."""

from __future__ import annotations

import py_trees
import pytest

from nava3_bt import blackboard
from nava3_bt.behaviours.decide_continue_or_switch import DecideContinueOrSwitch
from nava3_bt.behaviours.select_region import SelectRegion
from nava3_bt.frames import Pose2D
from nava3_bt.models.interfaces import ExplorationRecord, GoalInference, RegionOption
from nava3_bt.models.openai_backend import OpenAIChat, OpenAIEndpoint, OpenAIReasoner
from nava3_bt.models.prompts import Prompts
from nava3_bt.observations import Detection, ScanView
from tests.openai_server import FakeOpenAI
from tests.stubs import FixedReasoner, make_context
from tests.test_behaviours import run

Status = py_trees.common.Status
REGIONS = [
    RegionOption(name, "room", ((x, 0.0), (x + 2.5, 0.0), (x + 2.5, 10.0), (x, 10.0)))
    for name, x in (("A", 0.0), ("B", 2.5), ("C", 5.0), ("D", 7.5))
]
GOAL = GoalInference("kettle", "kettle", ("A", "B", "C", "D"), "scripted")


class RerankingReasoner(FixedReasoner):
    """Switches, and re-ranks the remaining regions last-first, noting what it was told."""

    def __init__(self) -> None:
        super().__init__(GOAL)
        self.asked: list[tuple[list[str], list[ExplorationRecord]]] = []

    def rerank(self, goal, remaining, history, global_view):
        self.asked.append((list(remaining), list(history)))
        return tuple(reversed(remaining))


@pytest.fixture
def state():
    py_trees.tests.clear_blackboard()
    client = blackboard.reset_mission_state("make tea")
    yield client
    py_trees.tests.clear_blackboard()


def test_leaving_a_region_re_ranks_the_rest_and_the_next_region_follows_it(state) -> None:
    reasoner = RerankingReasoner()
    ctx = make_context(reasoner=reasoner, regions=REGIONS)
    state.goal = GOAL
    assert run(SelectRegion(name="Select", context=ctx), ctx) == Status.SUCCESS
    assert state.region.label == "A"
    state.waypoint = (1.0, 1.0)
    assert run(DecideContinueOrSwitch(name="Decide", context=ctx), ctx) == Status.SUCCESS
    remaining, history = reasoner.asked[0]
    assert remaining == ["B", "C", "D"] and history[-1].region == "A"
    assert state.goal.ranked_regions == ("A", "D", "C", "B")
    assert run(SelectRegion(name="Select2", context=ctx), ctx) == Status.SUCCESS
    assert state.region.label == "D"  # not B, the first ranking's next


def test_a_target_seen_but_not_reached_is_recorded_as_such(state) -> None:
    ctx = make_context(regions=REGIONS)
    state.goal, state.region, state.waypoint = GOAL, REGIONS[0], (1.0, 1.0)
    view = ScanView(frame=ctx.camera.capture(), pose=Pose2D(1.0, 1.0, 0.0))
    state.detection = Detection(view, 0, ((320.0, 240.0),), "kettle", "[(320, 240)]")
    assert run(DecideContinueOrSwitch(name="Decide", context=ctx), ctx) == Status.SUCCESS
    assert state.history[-1].outcome == "seen but not reached"


@pytest.fixture
def server(monkeypatch):
    monkeypatch.setenv("NAVA3_TEST_KEY", "sk-test")
    fake = FakeOpenAI()
    yield fake
    fake.close()


def _reasoner(server: FakeOpenAI, prompts: Prompts | None = None) -> OpenAIReasoner:
    endpoint = OpenAIEndpoint(
        base_url=server.base_url, model="test-vlm", api_key_env="NAVA3_TEST_KEY", timeout=2.0
    )
    return OpenAIReasoner(OpenAIChat(endpoint), prompts)


def test_the_chat_reasoner_is_asked_again_with_the_history(server: FakeOpenAI) -> None:
    server.script = ['{"regions": ["d", "B"]}']
    history = [
        ExplorationRecord("A", (1.0, 2.0), "not seen"),
        ExplorationRecord("A", (1.5, 6.0), "seen but not reached"),
    ]
    order = _reasoner(server).rerank(GOAL, ["B", "C", "D"], history, None)
    assert order == ("D", "B", "C")  # the model's order, case mended, the rest after
    prompt = server.requests[0]["messages"][0]["content"][0]["text"]
    assert "A at 2 waypoint(s): (1.0, 2.0) not seen, (1.5, 6.0) seen but not reached" in prompt
    assert "B, C, D" in prompt


def test_the_rerank_prompt_is_user_overridable(server: FakeOpenAI) -> None:
    prompts = Prompts.from_config({"rerank": "Where next for the {target}? {regions}"})
    server.script = ["C, then D"]
    assert _reasoner(server, prompts).rerank(GOAL, ["B", "C", "D"], [], None) == ("C", "D", "B")
    assert server.requests[0]["messages"][0]["content"][0]["text"] == (
        "Where next for the kettle? B, C, D"
    )
