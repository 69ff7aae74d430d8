"""The object knowledge base the offline models share (object_knowledge.yaml)."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import yaml

from nava3_bt.models.instruction_text import content_tokens


@dataclass(frozen=True)
class ObjectKnowledge:
    name: str
    also: tuple[str, ...]
    kinds: tuple[str, ...]
    needs: tuple[str, ...]
    rooms: tuple[str, ...]

    @property
    def names(self) -> tuple[str, ...]:
        return (self.name, *self.also)

    def matches_category(self, category: str) -> bool:
        """Whether an instance of `category` counts as this object."""
        wanted = {tuple(content_tokens(n)) for n in (*self.names, *self.kinds)}
        return tuple(content_tokens(category)) in wanted


@lru_cache(maxsize=1)
def knowledge_base() -> tuple[ObjectKnowledge, ...]:
    text = (resources.files("nava3_bt.models") / "object_knowledge.yaml").read_text()
    return tuple(
        ObjectKnowledge(
            name=entry["name"],
            also=tuple(entry.get("also", ())),
            kinds=tuple(entry.get("kinds", ())),
            needs=tuple(entry.get("needs", ())),
            rooms=tuple(entry.get("rooms", ())),
        )
        for entry in yaml.safe_load(text)["objects"]
    )


def lookup(name: str) -> ObjectKnowledge | None:
    """The entry whose name or synonym is `name` (stem-insensitive)."""
    tokens = tuple(content_tokens(name))
    joined = "".join(tokens)  # "arm chair" is "armchair"
    for entry in knowledge_base():
        for known in entry.names:
            known_tokens = tuple(content_tokens(known))
            if known_tokens == tokens or "".join(known_tokens) == joined:
                return entry
    return None
