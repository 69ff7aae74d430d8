"""Ranked target candidates: what to search for next when the first object is not there.

"I would like to fry an egg" in an office gives "egg"; the office has no egg, but a
microwave. The global policy's GoalInference carries up to three candidates (the first is its
target); each becomes a goal of its own, with the instruction's spatial qualifier carried
over into its pointing query.
"""

from __future__ import annotations

import dataclasses

from nava3_bt.models.interfaces import GoalInference

MAX_CANDIDATES = 3


def candidate_names(goal: GoalInference) -> list[str]:
    """The candidates, best first, without repeats, at most three: `goal.candidates` (whose
    first is the reasoner's target), else the target alone. The same for every candidate's
    goal, so the search knows where in the ranking it is."""
    names: list[str] = []
    for name in [n for n, _ in goal.candidates] or [goal.target_object]:
        name = " ".join(str(name).split())
        if name and name.lower() not in (n.lower() for n in names):
            names.append(name)
    return names[:MAX_CANDIDATES]


def candidate_index(goal: GoalInference) -> int:
    """Where the goal's target stands in its candidates (0 when it is not among them)."""
    lowered = [n.lower() for n in candidate_names(goal)]
    target = " ".join(goal.target_object.split()).lower()
    return lowered.index(target) if target in lowered else 0


def candidate_goal(goal: GoalInference, index: int) -> GoalInference:
    """The goal for candidate `index`, its query the candidate with the current query's
    qualifier ("cup by the window" -> "mug by the window")."""
    name = candidate_names(goal)[index]
    if name.lower() == goal.target_object.lower():
        return goal
    current = goal.target_object
    qualifier = goal.query[len(current) :] if goal.query.lower().startswith(current.lower()) else ""
    return dataclasses.replace(goal, target_object=name, query=f"{name}{qualifier}".strip())
