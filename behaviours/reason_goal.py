"""ReasonGoal: the global policy's Reasoning-VLM call."""

from __future__ import annotations

import dataclasses

from nava3_bt.behaviours.leaf import MissionLeaf, Status
from nava3_bt.mapping.room_parts import PART
from nava3_bt.models.named_place import named_place
from nava3_bt.workers import WorkerCall


class ReasonGoal(MissionLeaf):
    """Ask the Reasoning-VLM for the target object, the pointing query and ranked regions."""

    READS = ("instruction",)
    WRITES = ("goal",)

    def initialise(self) -> None:
        ctx = self.context
        instruction = self.bb.instruction
        # The map's rooms and regions: automatic parts are the search's business.
        self._regions = [r for r in ctx.regions if r.level != PART]
        self._call: WorkerCall | None = ctx.models.submit(
            ctx.reasoner.name,
            "infer_goal",
            instruction,
            ctx.reasoner.infer_goal,
            instruction,
            self._regions,
            ctx.global_view,
        )
        self.feedback_message = "reasoning about the instruction"

    def update(self) -> Status:
        if self._call is None or not self._call.done():
            return Status.RUNNING
        call, self._call = self._call, None
        try:
            goal = call.result()
        except Exception as exc:
            return self.fail(f"reasoning failed: {exc}")
        if not goal.ranked_regions:
            return self.fail(f"the reasoner named no region to search for {goal.target_object}")
        if not goal.within:
            goal = dataclasses.replace(goal, within=named_place(self.bb.instruction, self._regions))
        self.bb.goal = goal
        within = f" within {goal.within}" if goal.within else ""
        self.feedback_message = (
            f"target {goal.target_object!r}{within}; regions {', '.join(goal.ranked_regions[:3])}"
        )
        return Status.SUCCESS

    def terminate(self, new_status: Status) -> None:
        if getattr(self, "_call", None) is not None and new_status == Status.INVALID:
            self._call.cancel()
            self._call = None
