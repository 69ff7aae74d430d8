"""Every prompt the models are sent, in one place, as templates users can override in config.

Placeholders are `str.format` fields; each template names the ones it uses.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from nava3_bt.errors import UserError

# The NavA3 paper's global prompt, verbatim (S_global is the annotated view sent with it).
GLOBAL = (
    "You need to complete the human instruction: {instruction}. Now given this top-down scene view S_global "
    "and several optional regions, please think about what object you should find to complete the instruction "
    "and where you should look for this object. Please show your thinking process and give your answer at the end."
)
# RoboPoint's answer-format suffix, kept for templates that quote it. The pointing templates
# take theirs as `{format}` from the backend's point convention (models/point_conventions.py),
# so the format asked for is the format read.
POINT_FORMAT = (
    "Your answer should be formatted as a list of tuples, i.e. [(x1, y1), (x2, y2), ...], where each tuple "
    "contains the x and y coordinates of a point satisfying the conditions above. The coordinates should be "
    "between 0 and 1, indicating the normalized pixel locations of the points in the image."
)


@dataclass(frozen=True)
class Prompts:
    global_reasoning: str = GLOBAL + " The optional regions are: {regions}."
    extraction: str = (
        "Based on your answer, reply with JSON only, no other text: "
        '{{"object": "<the object to find>", "query": "<the object with any spatial qualifier from the '
        'instruction>", "regions": [<the optional regions, most likely first>], "alternatives": '
        "[<up to two other objects that would also serve, best first>]}}. "
        "Use only these region names: {regions}."
    )
    extraction_object: str = (
        "Based on your answer, which object should be found? Reply with the object name only."
    )
    extraction_region: str = (
        "Based on your answer, which region should be searched first? Reply with one of: {regions}."
    )
    decide: str = (
        "You are searching for the {target} (wanted: {query}). You have explored "
        "{region} at {waypoints} waypoint(s) without seeing it ({history}). The image is the local top-down map "
        "around the robot. Should you continue exploring {region} or switch to another region? Answer with the "
        "single word 'continue' or 'switch' first, then one sentence why."
    )
    rerank: str = (
        "You are searching for the {target} (wanted: {query}). Searched so far: {history}. "
        "The image is the top-down scene view S_global. Based on the previous searches, rank the "
        "regions not yet searched by how likely they hold the {target}. Reply with JSON only: "
        '{{"regions": [<most likely first>]}}, using only these names: {regions}.'
    )
    point: str = "Locate several points on the {query}. {format}"
    exploration_point: str = (
        "The image is a top-down map of the area around the robot; white is unknown. Locate one point on free "
        "floor worth exploring next to find the {target}. {format}"
    )
    # The presence check before a detection is projected (off for the sim pointer).
    verify: str = (
        "Is there a {query} in this image? Answer with the single word 'yes' or 'no' first."
    )

    @classmethod
    def from_config(cls, overrides: dict[str, Any] | None) -> Prompts:
        """Defaults with any templates the configuration replaces."""
        if not overrides:
            return cls()
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(overrides) - known)
        if unknown:
            raise UserError(
                f"unknown prompt template(s) {', '.join(unknown)}: known are {', '.join(sorted(known))}"
            )
        if not all(isinstance(v, str) and v.strip() for v in overrides.values()):
            raise UserError("prompt templates must be non-empty text")
        for name, template in overrides.items():
            _check_placeholders(name, template)
        return dataclasses.replace(cls(), **overrides)


# The fields each template is formatted with (the call sites in chat_reasoner and the backends).
PLACEHOLDERS: dict[str, tuple[str, ...]] = {
    "global_reasoning": ("instruction", "regions"),
    "extraction": ("regions",),
    "extraction_object": (),
    "extraction_region": ("regions",),
    "decide": ("target", "query", "region", "waypoints", "history"),
    "rerank": ("target", "query", "history", "regions"),
    "point": ("query", "format"),
    "exploration_point": ("target", "format"),
    "verify": ("query",),
}


def _check_placeholders(name: str, template: str) -> None:
    """Format the template once with its known fields: an unknown `{field}` or a stray brace
    fails at start-up, not on every model call of the mission."""
    fields = PLACEHOLDERS[name]
    try:
        template.format(**{f: "x" for f in fields})
    except (KeyError, IndexError, ValueError, AttributeError) as exc:
        known = ", ".join("{" + f + "}" for f in fields) or "none"
        problem = (
            f"unknown placeholder {{{exc.args[0]}}}" if isinstance(exc, KeyError) else str(exc)
        )
        raise UserError(
            f"prompt template {name!r}: {problem} (its placeholders: {known}; write {{{{ }}}} for a"
            " literal brace)"
        ) from None
