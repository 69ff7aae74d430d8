"""The benchmark suites stay out of the reasoner's distribution, and its data stays general.

A suite instruction that repeats a phrase of the knowledge file measures recall of that
phrase, not reasoning; so no suite instruction may share a contiguous three-word phrase
with any text the offline reasoner reads (the knowledge file is its only phrase data).
"""

from __future__ import annotations

import re
from importlib import resources
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SUITES = sorted((ROOT / "nava3_bt" / "bench" / "suites").glob("*.yaml"))


def _words(text: str) -> list[str]:
    return re.findall(r"[a-z0-9]+", text.lower().replace("'", "").replace("\u2019", ""))


def _trigrams(text: str) -> set[tuple[str, ...]]:
    words = _words(text)
    return {tuple(words[i : i + 3]) for i in range(len(words) - 2)}


def _strings(node: object) -> list[str]:
    if isinstance(node, str):
        return [node]
    if isinstance(node, dict):
        return [s for value in node.values() for s in _strings(value)]
    if isinstance(node, list):
        return [s for item in node for s in _strings(item)]
    return []


def _method_trigrams() -> set[tuple[str, ...]]:
    text = (resources.files("nava3_bt.models") / "object_knowledge.yaml").read_text()
    return {g for s in _strings(yaml.safe_load(text)) for g in _trigrams(s)}


def test_the_check_sees_an_overlap() -> None:
    # "a cup of coffee" style phrases are in the knowledge file; the check must catch one.
    knowledge = _method_trigrams()
    some = next(iter(knowledge))
    assert _trigrams("please " + " ".join(some) + " now") & knowledge


@pytest.mark.parametrize("suite", SUITES, ids=lambda p: p.stem)
def test_no_suite_instruction_shares_three_words_with_the_reasoners_data(suite: Path) -> None:
    knowledge = _method_trigrams()
    tasks = yaml.safe_load(suite.read_text())["tasks"]
    overlaps = {
        task["id"]: sorted(" ".join(g) for g in _trigrams(task["instruction"]) & knowledge)
        for task in tasks
    }
    assert {k: v for k, v in overlaps.items() if v} == {}
