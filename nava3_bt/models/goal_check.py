"""Whether a Reasoning-VLM's goal is an answer at all: nonsense text is a failed call.

A reply that names no known object and no region (or names a whole sentence as the object)
would otherwise become the target, and the robot would search the building for it; as a
ModelError it ends the mission with the reason, or hands over to `fallback: offline`.
"""

from __future__ import annotations

from nava3_bt.models.chat_reasoner import ModelError
from nava3_bt.models.interfaces import GoalInference, RegionOption
from nava3_bt.models.object_knowledge import lookup

MAX_OBJECT_WORDS = 6  # "the small red mug on the left shelf" is about the longest real name


def check_goal(model: str, goal: GoalInference, regions: list[RegionOption]) -> None:
    """Raise ModelError naming `model` when `goal` is not a usable answer."""
    target = goal.target_object.strip()
    if lookup(target) is not None:
        return
    shown = target if len(target) <= 60 else target[:57] + "..."
    if len(target.split()) > MAX_OBJECT_WORDS:
        raise ModelError(f"{model}: the object it named is a sentence, not an object: {shown!r}")
    said = f"{target} {goal.rationale}".lower()
    names = {r.label.lower() for r in regions} | {r.room.lower() for r in regions if r.room}
    if not any(name and name in said for name in names):
        raise ModelError(
            f"{model}: a nonsense reply, naming no known object and no region: {shown!r}"
        )
