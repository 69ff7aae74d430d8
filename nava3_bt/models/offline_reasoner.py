"""The offline Reasoning-VLM: knowledge base + sentence embeddings + room priors, no network.

It reads the instruction, not the image. The target is the candidate object whose names
and needs best match the instruction, by sentence embeddings (all-MiniLM-L6-v2, shipped
in a PyPI package) plus a lexical match against the knowledge base. Regions are ranked by
where the object usually is: the knowledge base's rooms, AI2-THOR's human-written
placement annotations (the `procthor` wheel), and embedding similarity to the scene's own
labels; a region the instruction names comes first. Spatial qualifiers go into the
pointing query.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import numpy as np

from nava3_bt.models.instruction_parse import parse_instruction, parser_available
from nava3_bt.models.instruction_roles import (
    HELD_DETERMINERS,
    Roles,
    acted_on,
    determiner_before,
    mask_phrase,
    read_roles,
)
from nava3_bt.models.instruction_text import content_tokens, spatial_qualifier, stem
from nava3_bt.models.interfaces import (
    Decision,
    ExplorationRecord,
    GoalInference,
    LocalView,
    ReasoningModel,
    RegionOption,
)
from nava3_bt.models.named_place import regions_named
from nava3_bt.models.object_knowledge import ObjectKnowledge, knowledge_base, lookup
from nava3_bt.models.sentence_embeddings import SentenceEmbedder

NAME_WEIGHT = 3.0
NEED_WEIGHT = 2.0
LEXICAL_WEIGHT = 0.1  # lexical score units (about 0-10) relative to cosine similarity (0-1)
LABEL_SIMILARITY_WEIGHT = 0.5  # embedding similarity of object and region label, as a weak prior
MIN_SIMILARITY = 0.3  # below this, with no word in common, nothing known serves the request
# Role-aware scoring (tuned on tests/data/demand_ood_dev.jsonl, never on its test half).
HELD_PENALTY = 0.6  # a named object the user already has is rarely the one they need
NEGATED_PENALTY = 1.0  # "not the butter knife"
SERVED_WEIGHT_NOT_HELD = 0.5  # "fry an egg": the rest of the sentence still counts, less
DESCRIPTION_WEIGHT = 1.0  # the description sentence, beside the best single name or need
VERB_PENALTY = 0.1  # an object's name used as a verb ("watch the game")
BUILDING_PENALTY = 0.25  # an object no room of this building is known to hold
ROOM_NAMED_WEIGHT = 0.3  # how usual the object is in a room the instruction names
QUALIFIER_PENALTY = 0.3  # named only to say which one or where ("the tv cabinet")
# A qualified head that is no candidate's word but still a thing: "the one on my desk".
THING_WORDS = frozenset({"one", "ones", "thing", "things", "something"})
# A held thing no candidate names ("this leftover soup"): weight of the reading without it.
HELD_CONTEXT_BLEND = 0.5
TEMPERATURE = 0.08  # softmax temperature: the lowest log-loss on the dev half (calibrated)
TOP_CANDIDATES = 5
# Words too generic to tie a region label to a room type.
GENERIC_PLACE_WORDS = frozenset(
    {"room", "area", "side", "left", "right", "end", "corner", "part", "floor"}
)
PLACEMENT_ROOMS = {
    "inKitchens": "kitchen",
    "inLivingRooms": "living room",
    "inBedrooms": "bedroom",
    "inBathrooms": "bathroom",
}


@lru_cache(maxsize=8192)
def _tokens(text: str) -> tuple[str, ...]:
    """content_tokens, memoised: candidate names and needs are tokenised on every request."""
    return tuple(content_tokens(text))


def _contiguous(phrase: tuple[str, ...], words: list[str]) -> bool:
    n = len(phrase)
    return any(tuple(words[i : i + n]) == phrase for i in range(len(words) - n + 1))


def _surface(text: str, stemmed: str) -> str:
    """The word of `text` whose stem is `stemmed` ("eggs" for "egg")."""
    return next((w for w in re.findall(r"[a-z0-9]+", text) if stem(w) == stemmed), stemmed)


@dataclass(frozen=True)
class ScoreSheet:
    """All candidates' scores for one instruction, and the named parts they add up from."""

    total: np.ndarray
    probability: np.ndarray  # softmax of total: the confidence reported with the choice
    order: list[int]  # candidate indices, best first
    parts: dict[str, np.ndarray]
    unknown: bool  # open vocabulary and nothing relates to the instruction


class UnknownInstruction(ValueError):
    """Nothing in the instruction relates to any candidate object."""


@dataclass(frozen=True)
class Candidate:
    """An object the reasoner may choose: the caller's name for it and what it knows of it."""

    name: str
    words: str
    entry: ObjectKnowledge | None

    @property
    def texts(self) -> tuple[str, ...]:
        names = self.entry.names if self.entry else ()
        needs = self.entry.needs if self.entry else ()
        return tuple(dict.fromkeys([self.words, *names, *needs]))

    @property
    def description(self) -> str:
        """One sentence of what it is for and where it is: scored whole, as a reasoning step."""
        if self.entry is None:
            return f"a {self.words}"
        uses = "; ".join(self.entry.needs[:6])
        rooms = ", ".join(self.entry.rooms[:3])
        text = f"a {self.words}, for when you {uses}" if uses else f"a {self.words}"
        return f"{text}; found in the {rooms}" if rooms else text


def split_name(name: str) -> str:
    """ "CoffeeMachine" / "coffee_machine" -> "coffee machine"."""
    text = name.replace("_", " ").replace("-", " ")
    spaced = re.sub(r"(?<=[a-z0-9])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])", " ", text)
    return " ".join(spaced.lower().split())


@lru_cache(maxsize=1)
def placement_priors() -> dict[str, dict[str, float]]:
    """object words -> room type -> 0 (never), 1 (sometimes), 2 (usually), from procthor."""
    try:
        text = (
            resources.files("procthor") / "databases" / "placement-annotations.json"
        ).read_text()
    except (ModuleNotFoundError, FileNotFoundError):
        return {}
    data = json.loads(text)
    priors: dict[str, dict[str, float]] = {}
    for key, room in PLACEMENT_ROOMS.items():
        for object_type, value in data.get(key, {}).items():
            if value is not None:
                priors.setdefault(split_name(object_type), {})[room] = float(value)
    return priors


class OfflineReasoner(ReasoningModel):
    name = "offline"

    @classmethod
    def from_config(cls, options, *, prompts, embedder_factory) -> OfflineReasoner:
        return cls(embedder=embedder_factory())

    def __init__(
        self,
        *,
        embedder: SentenceEmbedder | None = None,
        vocabulary: list[str] | None = None,
        knowledge: tuple[ObjectKnowledge, ...] | None = None,
    ) -> None:
        self.embedder = embedder
        self.knowledge = knowledge or knowledge_base()
        self.closed_vocabulary = bool(vocabulary)
        if vocabulary:
            self.candidates = [
                Candidate(name, split_name(name), lookup(split_name(name))) for name in vocabulary
            ]
        else:
            self.candidates = [Candidate(e.name, e.name, e) for e in self.knowledge]
        self._text_matrix: np.ndarray | None = None  # every candidate text, embedded once
        self._text_owner = np.zeros(0, dtype=int)
        self._description_matrix: np.ndarray | None = None
        self._names_cache: frozenset[str] | None = None

    def prepare(self) -> None:
        parser_available()
        if self.embedder is not None:
            self._candidate_matrices()

    def infer_goal(
        self, instruction: str, regions: list[RegionOption], global_view: np.ndarray | None
    ) -> GoalInference:
        text = " ".join(instruction.split())
        if not text:
            raise UnknownInstruction("the instruction is empty")
        qualifier = spatial_qualifier(text, [r.label for r in regions])
        object_text = text.lower().replace(qualifier, " ").strip() if qualifier else text
        sheet = self.score(object_text, regions, whole=text)
        best = self.candidates[sheet.order[0]]
        if sheet.total[sheet.order[0]] <= 0.0 or sheet.unknown:
            raise UnknownInstruction(f"no known object serves {instruction!r}")
        ranked, named = self._rank_regions(best, regions, text)
        query = f"{best.words} {qualifier}".strip()
        rationale = self._rationale(text, best, set(content_tokens(object_text)), ranked, named)
        top = sheet.order[:TOP_CANDIDATES]
        return GoalInference(
            target_object=best.name,
            query=query,
            ranked_regions=tuple(ranked),
            rationale=rationale,
            raw_reply=rationale,
            confidence=round(float(sheet.probability[top[0]]), 4),
            candidates=tuple(
                (self.candidates[i].name, round(float(sheet.probability[i]), 4)) for i in top
            ),
        )

    def explain(self, instruction: str, regions: list[RegionOption]) -> list[dict[str, object]]:
        """The top candidates with their score and the parts it is made of (for `nava3 reason`)."""
        text = " ".join(instruction.split())
        qualifier = spatial_qualifier(text, [r.label for r in regions])
        object_text = text.lower().replace(qualifier, " ").strip() if qualifier else text
        sheet = self.score(object_text, regions, whole=text)
        return [
            {
                "object": self.candidates[i].name,
                "score": round(float(sheet.total[i]), 4),
                "probability": round(float(sheet.probability[i]), 4),
                "drivers": {k: round(float(v[i]), 4) for k, v in sheet.parts.items() if v[i]},
            }
            for i in sheet.order[:TOP_CANDIDATES]
        ]

    def decide(
        self,
        goal: GoalInference,
        region: str,
        history: list[ExplorationRecord],
        local_view: LocalView | None,
        waypoints_left: int,
    ) -> Decision:
        here = [h for h in history if h.region == region]
        if waypoints_left > 0:
            return Decision(
                "continue",
                f"{goal.target_object} not seen after {len(here)} waypoint(s) in {region};"
                f" {waypoints_left} more to try",
            )
        return Decision(
            "switch",
            f"{region} explored at {len(here)} waypoint(s) without seeing {goal.target_object}",
        )

    # -- the target object -------------------------------------------------------------
    def score(self, object_text: str, regions: list[RegionOption], whole: str = "") -> ScoreSheet:
        """Every candidate's score, split into the parts that make it up.

        base: the instruction's similarity to the candidate's names and needs plus word
        overlap, read on the text without its negated spans and with words in a verb's
        place ("watch the game") not counted as names. held: a named object the user has
        ("this apple core") loses to what serves the rest of the sentence ("throw away
        it"), which every other candidate is also scored on. held thing set aside: the
        parser finds something the user has that no candidate names ("this leftover
        soup"), and the reading without it is blended in. Verbs are the regex roles' and
        the parser's part-of-speech tags. negated: named in a negated span. building: no
        room of this building holds such an object (open vocabulary). qualifier: named only
        to say which one or where ("the tv cabinet"). room named: how usual the object is
        in a room the whole instruction names (`whole`, before its qualifier is cut).
        """
        roles = read_roles(object_text)
        parse = parse_instruction(roles.positive)  # None without the parser: regex roles only
        verb_words = set(roles.verbs) | (parse.verbs if parse is not None else set())
        verbs = {stem(v) for v in verb_words}
        tokens = set(content_tokens(roles.positive))
        lexical = np.array([self._lexical(c, tokens, verbs) for c in self.candidates])
        count = len(self.candidates)
        parts: dict[str, np.ndarray] = {}
        if self.embedder is None:
            parts["lexical"] = lexical
        else:
            semantic = self._semantic(roles.positive)
            parts["similarity"] = semantic
            if DESCRIPTION_WEIGHT:
                parts["description"] = DESCRIPTION_WEIGHT * self._described(roles.positive)
            parts["lexical"] = LEXICAL_WEIGHT * lexical
        base = sum(parts.values())
        unknown = (
            self.embedder is not None
            and not self.closed_vocabulary
            and lexical.max() <= 0.0
            and parts["similarity"].max() < MIN_SIMILARITY
        )
        mentions = self._mentions(roles, tokens - verbs)
        held_phrases = parse.held if parse is not None else ()
        held = np.zeros(count)
        served = np.zeros(count)
        set_aside = np.zeros(count)
        if (mentions or held_phrases) and not roles.locating:
            masked = roles.positive
            owned = False
            for index, phrase in mentions:
                determiner = determiner_before(roles.positive, phrase)
                if (
                    roles.holding
                    or determiner in HELD_DETERMINERS
                    or acted_on(roles.positive, phrase)
                    or any(phrase in h.split() for h in held_phrases)
                ):
                    held[index] = -HELD_PENALTY
                    owned = True
                masked = mask_phrase(masked, phrase)
            unnamed_held = False
            for phrase in held_phrases:
                # What the user has, though no candidate is named in it ("this leftover
                # soup"): the rest of the sentence says what serves it.
                head = phrase.split()[-1]
                if re.search(r"\b" + re.escape(head), masked):
                    masked = mask_phrase(masked, head)
                    owned = unnamed_held = True
            if self.embedder is not None and masked != roles.positive:
                others = self._reading(masked, verbs)
                mentioned = [i for i, _ in mentions]
                others[mentioned] = -np.inf
                weight = 1.0 if owned else SERVED_WEIGHT_NOT_HELD
                if unnamed_held:
                    # No candidate names what the user has, so none carries a held penalty:
                    # blend in the reading without it, for every candidate, either way
                    # (the soup draws the ladle; "somewhere it stays cold" the fridge).
                    delta = others - base
                    delta[mentioned] = 0.0
                    set_aside = HELD_CONTEXT_BLEND * delta
                else:
                    served = weight * np.maximum(others - base, 0.0)
        parts["served by the rest"] = served
        parts["held thing set aside"] = set_aside
        parts["held"] = held
        negated = np.zeros(count)
        for span in roles.negated:
            # The object the span names ("butter knife", not "knife"); failing that, any
            # object sharing a word with it ("the salt" -> salt shaker).
            span_roles = read_roles(span)
            span_tokens = set(content_tokens(span))
            named = self._mentions(span_roles, span_tokens) or [
                (i, "")
                for i, c in enumerate(self.candidates)
                if set(_tokens(c.words)) & span_tokens
            ]
            for i, _ in named:
                negated[i] = -NEGATED_PENALTY
        verb = np.zeros(count)
        for i, c in enumerate(self.candidates):
            if c.words in verb_words:  # "watch the game": a verb, not the watch
                verb[i] = -VERB_PENALTY
        parts["verb, not object"] = verb
        parts["negated"] = negated
        building = np.zeros(count)
        if not self.closed_vocabulary and regions:
            building = np.array(
                [
                    0.0 if self._in_building(c, regions) else -BUILDING_PENALTY
                    for c in self.candidates
                ]
            )
        parts["building"] = building
        qualifier = np.zeros(count)
        if parse is not None and parse.qualifiers:
            for index in self._qualifying(parse.qualifiers, mentions):
                qualifier[index] = -QUALIFIER_PENALTY
        parts["qualifier"] = qualifier
        room = ROOM_NAMED_WEIGHT * self._named_room_prior(whole or object_text, regions)
        parts["room named"] = room
        total = base + served + set_aside + held + negated + verb + building + qualifier + room
        order = [int(i) for i in np.argsort(-total, kind="stable")]
        exp = np.exp((total - total.max()) / TEMPERATURE)
        return ScoreSheet(total, exp / exp.sum(), order, parts, unknown)

    def _reading(self, text: str, verbs: set[str]) -> np.ndarray:
        """The base score (similarity, description, lexical) of every candidate on `text`."""
        tokens = set(content_tokens(text))
        lexical = np.array([self._lexical(c, tokens, verbs) for c in self.candidates])
        return (
            self._semantic(text) + DESCRIPTION_WEIGHT * self._described(text)
        ) + LEXICAL_WEIGHT * lexical

    def _mentions(self, roles: Roles, tokens: set[str]) -> list[tuple[int, str]]:
        """Candidates named in the instruction, longest names only, with the words used."""
        words = content_tokens(roles.positive)
        found: list[tuple[int, str, tuple[str, ...]]] = []
        for index, candidate in enumerate(self.candidates):
            entry = candidate.entry
            for name in (candidate.words, *(entry.names if entry else ())):
                name_tokens = _tokens(name)
                if name_tokens and set(name_tokens) <= tokens and _contiguous(name_tokens, words):
                    found.append((index, name_tokens[-1], name_tokens))
                    break
        longest = [
            (i, last)
            for i, last, t in found
            if not any(set(t) < set(other) for _, _, other in found)
        ]
        return [(i, _surface(roles.positive, last)) for i, last in longest]

    def _named_room_prior(self, text: str, regions: list[RegionOption]) -> np.ndarray:
        """How usual each candidate is in the rooms the instruction names, 0-1 (0 if none).

        "the telly in the living room": what is usually in a living room (knowledge-base
        rooms, procthor's placements) is the more likely reading of an unknown word.
        """
        words = content_tokens(text)
        # Named in full: "a cup of tea" names no tea room, "hold a meeting" no meeting room.
        rooms = {
            room
            for room in (
                *PLACEMENT_ROOMS.values(),
                *(r.label.lower() for r in regions if r.level == "room"),
                *(room for c in self.candidates if c.entry for room in c.entry.rooms),
            )
            if set(_tokens(room)) - GENERIC_PLACE_WORDS and _contiguous(_tokens(room), words)
        }
        if not rooms:
            return np.zeros(len(self.candidates))
        return np.array(
            [
                max(min(self._room_prior(c, room), 2.0) / 2.0 for room in rooms)
                for c in self.candidates
            ]
        )

    def _qualifying(
        self, qualifiers: tuple[tuple[str, str, bool], ...], mentions: list[tuple[int, str]]
    ) -> list[int]:
        """Mentioned candidates whose name only qualifies another thing ("the tv cabinet").

        A compound whose head the candidate's own entry uses names that candidate ("the
        laptop computer"). A preposition's object qualifies only a thing, a word of some
        candidate's name or "one" ("the one on my desk"): "the news on tv" is an act.
        """
        things = self._name_words()
        out = []
        for index, surface in mentions:
            own = {w for t in self.candidates[index].texts for w in _tokens(t)}
            for word, head, compound in qualifiers:
                if word != surface or stem(head) in own:
                    continue
                if compound or stem(head) in things or head in THING_WORDS:
                    out.append(index)
        return out

    def _name_words(self) -> frozenset[str]:
        """Every word of every candidate's names (stemmed), built once."""
        if self._names_cache is None:
            self._names_cache = frozenset(
                w
                for c in self.candidates
                for name in (c.words, *(c.entry.names if c.entry else ()))
                for w in _tokens(name)
            )
        return self._names_cache

    def _in_building(self, candidate: Candidate, regions: list[RegionOption]) -> bool:
        """Whether any room here is one the object is usually found in (unknown counts as yes)."""
        known = candidate.entry is not None and bool(candidate.entry.rooms)
        if not known and not placement_priors().get(candidate.words):
            return True
        return any(self._room_prior(candidate, r.label) > 0.0 for r in regions)

    def _described(self, text: str) -> np.ndarray:
        """Similarity of the instruction to each candidate's description."""
        assert self.embedder is not None
        self._candidate_matrices()
        return self._description_matrix @ self.embedder.encode([text])[0]

    def _candidate_matrices(self) -> None:
        """Embed the candidates' descriptions and texts, once (the first call's cost)."""
        assert self.embedder is not None
        if self._description_matrix is None:
            self._description_matrix = self.embedder.encode(
                [c.description for c in self.candidates]
            )
        if self._text_matrix is None:
            texts = [t for c in self.candidates for t in c.texts]
            self._text_matrix = self.embedder.encode(texts)
            self._text_owner = np.repeat(
                np.arange(len(self.candidates)), [len(c.texts) for c in self.candidates]
            )

    def _semantic(self, object_text: str) -> np.ndarray:
        assert self.embedder is not None
        self._candidate_matrices()
        similarity = self._text_matrix @ self.embedder.encode([object_text])[0]
        scores = np.full(len(self.candidates), -1.0)
        np.maximum.at(scores, self._text_owner, similarity)
        return scores

    @staticmethod
    def _lexical(candidate: Candidate, tokens: set[str], verbs: set[str] = frozenset()) -> float:
        """Word overlap with names (words in a verb's place excluded) and with needs."""

        def best(phrases: tuple[str, ...], weight: float, seen: set[str]) -> float:
            top = 0.0
            for phrase in phrases:
                words = set(_tokens(phrase))
                if words:
                    hits = len(words & seen)
                    top = max(top, weight * hits * hits / len(words))
            return top

        entry = candidate.entry
        names = (candidate.words, *(entry.names if entry else ()))
        name_score = best(names, NAME_WEIGHT, tokens - verbs)
        return name_score + (best(entry.needs, NEED_WEIGHT, tokens) if entry else 0.0)

    # -- the regions -------------------------------------------------------------------
    def _rank_regions(
        self, target: Candidate, regions: list[RegionOption], text: str
    ) -> tuple[list[str], list[str]]:
        # A finer region named in full ("left side of the tea room") beats its room.
        named = regions_named(text, [r.label for r in regions])
        rooms = [r for r in regions if r.level == "room"]
        priors = [self._room_prior(target, r.label) for r in rooms]
        if self.embedder is not None and rooms:
            vectors = self.embedder.encode([target.words, *(r.label for r in rooms)])
            priors = [
                p + LABEL_SIMILARITY_WEIGHT * float(v @ vectors[0])
                for p, v in zip(priors, vectors[1:], strict=True)
            ]
        order = sorted(range(len(rooms)), key=lambda i: -priors[i])
        ranked = list(dict.fromkeys([*named, *(rooms[i].label for i in order)]))
        return ranked, named

    @staticmethod
    def _room_prior(target: Candidate, label: str) -> float:
        """How usual the object is in a room with this label: KB rooms first, then procthor's."""
        words = set(_tokens(label)) - GENERIC_PLACE_WORDS
        if not words:
            return 0.0
        entry = target.entry
        if entry is not None:
            for rank, room in enumerate(entry.rooms):
                room_words = set(_tokens(room)) - GENERIC_PLACE_WORDS
                if room_words and (room_words <= words or words <= room_words):
                    return 2.0 + (len(entry.rooms) - rank) / len(entry.rooms)
        placements = placement_priors().get(target.words) or (
            placement_priors().get(entry.name) if entry else None
        )
        if placements:
            for room, value in placements.items():
                if set(_tokens(room)) - GENERIC_PLACE_WORDS <= words:
                    return value
        return 0.0

    @staticmethod
    def _rationale(
        text: str, target: Candidate, tokens: set[str], ranked: list[str], named: list[str]
    ) -> str:
        entry = target.entry
        serves = next((n for n in entry.needs if set(_tokens(n)) & tokens), None) if entry else None
        why = f"it serves '{serves}'" if serves else "it best matches the request"
        rooms = ", ".join(entry.rooms[:3]) if entry else "places like the ones ranked first"
        where = (
            f"the instruction names {named[0]}"
            if named
            else f"{target.words}s are usually found in {rooms}"
        )
        if not ranked:
            return f"To do '{text}' I should find a {target.words}: {why}; they are usually in {rooms}."
        order = ", then ".join(ranked[:3])
        return (
            f"To do '{text}' I should find a {target.words}: {why}. Search {order}, since {where}."
        )
