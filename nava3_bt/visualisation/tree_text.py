"""The tree as text: one line per node with its kind, doc line and blackboard keys, and, in
the live view and replays, each node's status on the tick shown."""

from __future__ import annotations

import py_trees

from nava3_bt.visualisation.tree_catalogue import NodeInfo, walk

Status = py_trees.common.Status

UNICODE = {
    "sequence": "→",
    "selector": "?",
    "parallel": "⇉",
    "decorator": "◇",
    "leaf": "•",
    Status.SUCCESS: "✔",
    Status.FAILURE: "✘",
    Status.RUNNING: "⏵",
    Status.INVALID: " ",
    "branch": "├── ",
    "last": "└── ",
    "pipe": "│   ",
    "space": "    ",
}
ASCII = {
    "sequence": "[>]",
    "selector": "[?]",
    "parallel": "[=]",
    "decorator": "<>",
    "leaf": "-",
    Status.SUCCESS: "+",
    Status.FAILURE: "x",
    Status.RUNNING: "*",
    Status.INVALID: " ",
    "branch": "|-- ",
    "last": "`-- ",
    "pipe": "|   ",
    "space": "    ",
}


def kind_label(info: NodeInfo) -> tuple[str, str]:
    """(symbol key, words): "sequence", "Sequence, memory" and so on."""
    node = info.node
    if isinstance(node, py_trees.composites.Sequence):
        return "sequence", f"Sequence{', memory' if node.memory else ', reactive'}"
    if isinstance(node, py_trees.composites.Selector):
        return "selector", f"Selector{', memory' if node.memory else ', reactive'}"
    if isinstance(node, py_trees.composites.Parallel):
        return "parallel", "Parallel"
    if info.kind == "decorator":
        return "decorator", info.type_name
    return "leaf", info.type_name


def render(
    root: py_trees.behaviour.Behaviour,
    *,
    ascii_only: bool = False,
    details: bool = True,
    statuses: dict[str, str] | None = None,
    messages: dict[str, str] | None = None,
) -> str:
    """`statuses`/`messages` by node name (a recording's view of a tick) override the live ones."""
    marks = ASCII if ascii_only else UNICODE
    lines: list[str] = []
    infos = list(walk(root))
    last_child = {id(n.children[-1]) for n in (i.node for i in infos) if n.children}
    prefixes: list[str] = []
    for info in infos:
        del prefixes[info.depth :]
        if info.depth == 0:
            branch = ""
        else:
            is_last = id(info.node) in last_child
            branch = "".join(prefixes[1:]) + (marks["last"] if is_last else marks["branch"])
        prefixes.append(marks["space"] if id(info.node) in last_child else marks["pipe"])
        symbol, words = kind_label(info)
        status = _status(info, statuses)
        mark = f"{marks[status]} " if statuses is not None or status != Status.INVALID else ""
        line = f"{branch}{mark}{marks[symbol]} {info.node.name}"
        if words != info.node.name:
            line += f" [{words}]"
        message = (
            (messages or {}).get(info.node.name)
            if messages is not None
            else info.node.feedback_message
        )
        if status != Status.INVALID and message:
            line += f" -- {message}"
        lines.append(line)
        if details:
            pad = "".join(prefixes[1:]) + ("    " if not info.node.children else marks["pipe"])
            if info.doc:
                lines.append(f"{pad}  {info.doc}")
            if info.reads or info.writes:
                keys = []
                if info.reads:
                    keys.append("reads " + ", ".join(info.reads))
                if info.writes:
                    keys.append("writes " + ", ".join(info.writes))
                lines.append(f"{pad}  ({'; '.join(keys)})")
    return "\n".join(lines)


def _status(info: NodeInfo, statuses: dict[str, str] | None) -> Status:
    if statuses is None:
        return info.node.status
    value = statuses.get(info.node.name)
    return Status(value) if value else Status.INVALID
