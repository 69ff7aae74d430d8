"""The tree for other tools: Graphviz DOT (and PNG/SVG through `dot`) and BehaviorTree.CPP v4
XML that BT.CPP itself loads and Groot2 opens (composites by their memory flag, decorators by
their BT.CPP names, leaves with their blackboard keys as ports)."""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET

import py_trees

from nava3_bt.blackboard import KEYS
from nava3_bt.errors import UserError
from nava3_bt.visualisation.tree_catalogue import NodeInfo, walk

# py_trees decorator -> BehaviorTree.CPP v4 built-in decorator of the same behaviour.
BTCPP_DECORATORS = {
    "Inverter": "Inverter",
    "SuccessIsFailure": "ForceFailure",
    "FailureIsSuccess": "ForceSuccess",
    "Retry": "RetryUntilSuccessful",
    "Repeat": "Repeat",
    "Timeout": "Timeout",
    "OneShot": "RunOnce",
}
GUARD_LEAVES = ("EStopGuard", "BaseHealthGuard", "MissionTimeout")  # never RUNNING: Conditions
KEY_DOCS = {k.name: f"{k.type}: {k.doc}" for k in KEYS}


def btcpp_tag(node: py_trees.behaviour.Behaviour) -> str:
    """The node's BT.CPP kind: a built-in control/decorator name, or Decorator/Condition/Action
    for our own types (which the TreeNodesModel declares)."""
    if isinstance(node, py_trees.composites.Sequence):
        return "Sequence" if node.memory else "ReactiveSequence"
    if isinstance(node, py_trees.composites.Selector):
        return "Fallback" if node.memory else "ReactiveFallback"
    if isinstance(node, py_trees.composites.Parallel):
        return "Parallel"
    if isinstance(node, py_trees.decorators.Decorator):
        return BTCPP_DECORATORS.get(type(node).__name__, "Decorator")
    return "Condition" if type(node).__name__ in GUARD_LEAVES else "Action"


def is_custom(node: py_trees.behaviour.Behaviour) -> bool:
    """Our own node types (leaves, SearchLoop): BT.CPP knows them only once registered."""
    return btcpp_tag(node) in ("Action", "Condition", "Decorator")


def _builtin_parameters(node: py_trees.behaviour.Behaviour, tag: str) -> dict[str, str]:
    """The ports BT.CPP's built-ins need, from the py_trees node's own settings."""
    if tag == "Parallel":
        success_on_all = isinstance(node.policy, py_trees.common.ParallelPolicy.SuccessOnAll)
        return {
            "success_count": str(len(node.children) if success_on_all else 1),
            "failure_count": "1",
        }
    if tag == "RetryUntilSuccessful":
        return {"num_attempts": str(node.num_failures)}
    if tag == "Repeat":
        return {"num_cycles": str(node.num_success)}
    if tag == "Timeout":
        return {"msec": str(round(node.duration * 1000))}
    return {}


def btcpp_xml(
    root: py_trees.behaviour.Behaviour, tree_id: str = "NavA3", *, ports: bool = True
) -> str:
    """BT.CPP v4 XML in the compact form its parser takes: our types as elements named by the
    type (`<EStopGuard name=.../>`), built-ins by their BT.CPP names. With `ports`, every
    blackboard key a node uses is a port attribute remapped to the key (`goal="{goal}"`);
    without, the same tree loads in BT.CPP with leaves that declare no ports (the Python
    bindings cannot declare ports for Python nodes)."""
    document = ET.Element("root", BTCPP_format="4", main_tree_to_execute=tree_id)
    tree = ET.SubElement(document, "BehaviorTree", ID=tree_id)
    models: dict[str, NodeInfo] = {}
    parents = {id(root): tree}
    for info in walk(root):
        node = info.node
        attributes = {"name": node.name}
        if is_custom(node):
            element_name = info.type_name
            models.setdefault(info.type_name, info)
            if ports:
                for key in sorted({*info.reads, *info.writes}):
                    attributes[key] = "{" + key + "}"  # the port remapped to the blackboard key
        else:
            element_name = btcpp_tag(node)
            attributes.update(_builtin_parameters(node, element_name))
        element = ET.SubElement(parents.get(id(node), tree), element_name, attributes)
        for child in node.children:
            parents[id(child)] = element
    model = ET.SubElement(document, "TreeNodesModel")
    for type_name, info in models.items():
        entry = ET.SubElement(model, btcpp_tag(info.node), ID=type_name)
        if info.doc:
            ET.SubElement(entry, "MetadataFields").append(
                ET.Element("Metadata", description=info.doc)
            )
        for key in sorted({*info.reads, *info.writes}):
            port = (
                "inout_port"
                if key in info.reads and key in info.writes
                else ("input_port" if key in info.reads else "output_port")
            )
            ET.SubElement(entry, port, name=key).text = KEY_DOCS.get(key, "")
    ET.indent(document)
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        + ET.tostring(document, encoding="unicode")
        + "\n"
    )


def dot_source(root: py_trees.behaviour.Behaviour) -> str:
    """DOT with one node per behaviour: shape by kind, the doc line as tooltip, keys in the label."""
    lines = [
        "digraph nava3_tree {",
        '  graph [rankdir=TB, fontname="Helvetica", ordering=out];',
        '  node [fontname="Helvetica", fontsize=11];',
    ]
    ids: dict[int, str] = {}
    for index, info in enumerate(walk(root)):
        node = info.node
        name = f"n{index}"
        ids[id(node)] = name
        tag = btcpp_tag(node)
        shape, fill = {
            "Sequence": ("box", "#ffb766"),
            "ReactiveSequence": ("box", "#ff9b33"),
            "Fallback": ("octagon", "#87cefa"),
            "ReactiveFallback": ("octagon", "#4fa8e0"),
            "Parallel": ("parallelogram", "#ffd700"),
            "Condition": ("ellipse", "#d0f0c0"),
            "Action": ("ellipse", "#e8e8e8"),
        }.get(tag, ("hexagon", "#dddddd"))
        label = f"{node.name}\\n({tag})" if tag not in ("Action", "Condition") else node.name
        keys = []
        if info.reads:
            keys.append("in: " + ", ".join(info.reads))
        if info.writes:
            keys.append("out: " + ", ".join(info.writes))
        if keys:
            label += "\\n" + "\\n".join(keys)
        tooltip = info.doc.replace('"', "'")
        lines.append(
            f'  {name} [label="{label}", shape={shape}, style=filled, fillcolor="{fill}", tooltip="{tooltip}"];'
        )
    for info in walk(root):
        for child in info.node.children:
            lines.append(f"  {ids[id(info.node)]} -> {ids[id(child)]};")
    lines.append("}")
    return "\n".join(lines) + "\n"


def render_graphviz(source: str, output_format: str) -> bytes:
    """PNG or SVG from DOT with Graphviz's `dot` (Debian package graphviz)."""
    import pydot

    if shutil.which("dot") is None:
        raise UserError(
            f"--format {output_format} needs Graphviz's `dot`: apt-get install graphviz (or use --format dot)"
        )
    (graph,) = pydot.graph_from_dot_data(source)
    return graph.create(format=output_format)
