"""Instruction parsing and the chat reasoner's reading of region names (issue 15's fixes)."""

from __future__ import annotations

import pytest

from nava3_bt.mission.sim import SimMission, SimMissionConfig
from nava3_bt.models import instruction_parse
from nava3_bt.models.instruction_text import spatial_qualifier
from nava3_bt.models.interfaces import RegionOption
from nava3_bt.models.offline_reasoner import OfflineReasoner
from nava3_bt.models.openai_backend import OpenAIChat, OpenAIEndpoint, OpenAIReasoner
from nava3_bt.models.sentence_embeddings import shared_embedder
from tests.openai_server import FakeOpenAI

OFFICE_PLACES = ["Meeting Room A", "Meeting Room B", "Tea Room", "Workstation"]
REGIONS = [
    RegionOption("Tea Room", "room", ()),
    RegionOption("Balcony", "room", ()),
    RegionOption("Workstation", "room", ()),
    RegionOption("Meeting Room B", "room", ()),
]


@pytest.mark.parametrize(
    ("instruction", "qualifier"),
    [
        # A bare "on" phrase that names more than a place is no location: the place inside is.
        ("Turn on the TV in meeting room B", "in meeting room b"),
        ("Write on the whiteboard in meeting room A", "in meeting room a"),
        ("the book on the table by the window", "by the window"),
        ("get the cup in the tea room", "in the tea room"),
        ("the fruit on the left side of the tea room, please", "on the left side of the tea room"),
        ("turn on the light", ""),
    ],
)
def test_the_qualifier_is_the_place_not_the_object(instruction: str, qualifier: str) -> None:
    assert spatial_qualifier(instruction, OFFICE_PLACES) == qualifier


@pytest.mark.realtime
def test_the_mission_reasoner_has_loaded_everything_before_a_driver_opens() -> None:
    # Loading the parser holds the interpreter for 0.3 s and more: done in the first
    # reasoning step, it starved the CAN driver's feedback and the mission failed as "stale".
    instruction_parse._shared_parser.cache_clear()
    mission = SimMission(
        SimMissionConfig(world="office", instruction="I want a cup of coffee", robot="realman-can")
    )
    try:
        assert mission.peer_robot is not None  # the CAN driver streams in real time
        assert instruction_parse._shared_parser.cache_info().currsize == 1
        reasoner = mission.context.reasoner
        assert isinstance(reasoner, OfflineReasoner)
        assert reasoner._text_matrix is not None and reasoner._description_matrix is not None
    finally:
        mission.close()


def test_turn_on_the_tv_keeps_the_tv_in_the_instruction() -> None:
    goal = OfflineReasoner(embedder=shared_embedder()).infer_goal(
        "Turn on the TV in meeting room B", REGIONS, None
    )
    # Before: the qualifier "on the tv in meeting room b" took the TV away: "floor lamp".
    assert goal.target_object != "floor lamp"
    assert goal.query.endswith(" in meeting room b") and goal.query.count("meeting room") == 1
    assert "on the tv" not in goal.query
    assert goal.ranked_regions[0] == "Meeting Room B"


@pytest.fixture
def server(monkeypatch):
    monkeypatch.setenv("NAVA3_TEST_KEY", "sk-test")
    fake = FakeOpenAI()
    yield fake
    fake.close()


def _reasoner(server: FakeOpenAI) -> OpenAIReasoner:
    endpoint = OpenAIEndpoint(
        base_url=server.base_url, model="test-vlm", api_key_env="NAVA3_TEST_KEY", timeout=2.0
    )
    return OpenAIReasoner(OpenAIChat(endpoint))


def test_region_names_are_matched_whatever_their_case(server: FakeOpenAI) -> None:
    server.script = [
        "Coffee is made at a workstation or in the tea room.",
        '{"object": "coffee machine", "query": "coffee machine",'
        ' "regions": ["workstation", "TEA  ROOM", "the moon"]}',
    ]
    goal = _reasoner(server).infer_goal("I want a cup of coffee", REGIONS, None)
    assert goal.ranked_regions[:2] == ("Workstation", "Tea Room")


def test_the_follow_up_answer_ranks_regions_in_the_models_order(server: FakeOpenAI) -> None:
    server.script = [
        "Look at the workstation first.",
        "I cannot write JSON.",  # the extraction fails: the two follow-up questions
        "coffee machine",
        "Workstation first, then the tea room.",
    ]
    goal = _reasoner(server).infer_goal("I want a cup of coffee", REGIONS, None)
    assert goal.target_object == "coffee machine"
    assert goal.ranked_regions[:2] == ("Workstation", "Tea Room")
