"""The trees `nava3 tree show` can draw, built without a robot, and what each node says
about itself (kind, doc line, blackboard keys read and written)."""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import py_trees

from nava3_bt.errors import UserError
from nava3_bt.trees import nava3_tree


class StaticContext:
    """Stands in for a MissionContext when a tree is only drawn: leaves keep it, never use it."""

    def __getattr__(self, name: str):
        raise RuntimeError(f"a tree built for drawing has no {name}: it cannot run")


TREES: dict[str, Callable] = {
    "nava3": nava3_tree.create_nava3_tree,
    "guards": nava3_tree.guards,
    "explore-waypoint": nava3_tree.explore_waypoint,
    "localise-target": nava3_tree.localise_target,
    "decide-next": nava3_tree.decide_next,
}


def build_tree(name: str) -> py_trees.behaviour.Behaviour:
    if name not in TREES:
        raise UserError(f"unknown tree {name!r}: use one of {', '.join(TREES)}")
    py_trees.blackboard.Blackboard.clear()
    return TREES[name](StaticContext())


@dataclass(frozen=True)
class NodeInfo:
    node: py_trees.behaviour.Behaviour
    depth: int
    kind: str  # "composite" | "decorator" | "leaf"
    type_name: str
    doc: str
    reads: tuple[str, ...]
    writes: tuple[str, ...]


def node_info(node: py_trees.behaviour.Behaviour, depth: int = 0) -> NodeInfo:
    if isinstance(node, py_trees.decorators.Decorator):
        kind = "decorator"
    elif isinstance(node, py_trees.composites.Composite):
        kind = "composite"
    else:
        kind = "leaf"
    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()
    client = getattr(node, "bb", None)
    if client is not None:
        # The keys the node registered, minus the failure reason every leaf may write.
        reads = tuple(sorted(k.split("/")[-1] for k in client.read))
        writes = tuple(
            sorted(k.split("/")[-1] for k in client.write if not k.endswith("/failure_reason"))
        )
    return NodeInfo(node, depth, kind, type(node).__name__, describe(node), reads, writes)


def describe(node: py_trees.behaviour.Behaviour) -> str:
    """One line: the class's own docstring, else its module's (our leaves), else nothing."""
    cls = type(node)
    doc = cls.__dict__.get("__doc__")
    if not doc and cls.__module__.startswith("nava3_bt."):
        doc = inspect.getmodule(cls).__doc__
    if not doc or cls.__module__.startswith("py_trees."):
        return ""
    first = " ".join(inspect.cleandoc(doc).split("\n\n")[0].split())
    return first.removeprefix(f"{cls.__name__}: ")


def walk(root: py_trees.behaviour.Behaviour) -> Iterator[NodeInfo]:
    """Every node, depth first, parents before children."""
    stack = [(root, 0)]
    while stack:
        node, depth = stack.pop()
        yield node_info(node, depth)
        stack.extend((child, depth + 1) for child in reversed(node.children))
