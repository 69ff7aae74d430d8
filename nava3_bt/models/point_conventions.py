"""Point conventions per model family: the answer format a pointing prompt asks for and the
way its reply is read, kept together so that the two cannot disagree.

A model told "0-1 normalised" whose reply is read as resized pixels lands in the image's
top-left corner; here a preset names both halves at once. Each suffix also says how to
answer when the object is not in view, so a model has a way to say "not seen" (the parser
reads `[]` and "none" as that).

Presets (the models file's `pointer.convention`):
- normalized: RoboPoint's tuple list, 0-1 of the image (default of the openai backend);
- resized: Qwen2.5-VL's native grounding JSON, pixels of the resized model input (default of
  the transformers backend);
- percent: Molmo's ``<point x="..." y="...">`` tags, 0-100 of the image;
- yx-1000: Gemini's ``[{"point": [y, x]}]``, y first, on a 0-1000 grid;
- absolute: a tuple list in pixels of the original image;
- 0-1000: Qwen2-VL's tuple list, x first, on a 0-1000 grid.
"""

from __future__ import annotations

from dataclasses import dataclass

from nava3_bt.errors import UserError
from nava3_bt.models.point_parsing import Convention

ABSENT_TUPLES = (
    " If nothing in the image fits (the object is not visible), answer with an empty list [] only."
)


@dataclass(frozen=True)
class PointPreset:
    """One model family's way of writing points: prompt suffix and reading convention."""

    name: str
    convention: Convention
    suffix: str  # appended to the pointing prompts as their `{format}`
    family: str  # who answers this way, for `nava3 point` and the docs


PRESETS: dict[str, PointPreset] = {
    p.name: p
    for p in (
        PointPreset(
            "normalized",
            Convention.NORMALIZED,
            "Your answer should be formatted as a list of tuples, i.e. [(x1, y1), (x2, y2), ...], "
            "where each tuple contains the x and y coordinates of a point satisfying the "
            "conditions above. The coordinates should be between 0 and 1, indicating the "
            "normalized pixel locations of the points in the image." + ABSENT_TUPLES,
            "RoboPoint, NavA3",
        ),
        PointPreset(
            "resized",
            Convention.RESIZED,
            "Output the points in JSON format, i.e. "
            '[{"point_2d": [x, y], "label": "<object>"}, ...], with x and y in pixels of the '
            "image. If nothing in the image fits (the object is not visible), output an empty "
            "JSON list [] only.",
            "Qwen2.5-VL grounding",
        ),
        PointPreset(
            "percent",
            Convention.PERCENT,
            'Answer with one tag per point, i.e. <point x="x1" y="y1" alt="object">object</point>, '
            "with x and y as percentages (0 to 100) of the image width and height. If nothing in "
            "the image fits (the object is not visible), answer with the word none only.",
            "Molmo",
        ),
        PointPreset(
            "yx-1000",
            Convention.YX_THOUSANDTHS,
            'Answer in JSON, i.e. [{"point": [y, x], "label": "<object>"}, ...], with the point in '
            "[y, x] order normalized to 0-1000. If nothing in the image fits (the object is not "
            "visible), answer with an empty JSON list [] only.",
            "Gemini",
        ),
        PointPreset(
            "absolute",
            Convention.ABSOLUTE,
            "Your answer should be formatted as a list of tuples, i.e. [(x1, y1), (x2, y2), ...], "
            "where each tuple contains the x and y pixel coordinates of a point in the image, "
            "(0, 0) being its top-left corner." + ABSENT_TUPLES,
            "models answering in image pixels",
        ),
        PointPreset(
            "0-1000",
            Convention.THOUSANDTHS,
            "Your answer should be formatted as a list of tuples, i.e. [(x1, y1), (x2, y2), ...], "
            "where each tuple contains the x and y coordinates of a point, each between 0 and 1000 "
            "of the image width and height." + ABSENT_TUPLES,
            "Qwen2-VL",
        ),
    )
}


def preset(name: str) -> PointPreset:
    """The preset a models file names; one line naming the known ones if unknown."""
    try:
        return PRESETS[name]
    except KeyError:
        raise UserError(
            f"unknown point convention {name!r}: use one of {', '.join(PRESETS)}"
        ) from None
