"""`nava3 tree show --format btcpp-xml` loaded and ticked by BehaviorTree.CPP v4 itself (the
behaviortreepy bindings), for every tree variant and named subtree, and its port attributes
held against its own TreeNodesModel."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import py_trees
import pytest

from nava3_bt.cli import main
from nava3_bt.mission.sim import SimMission, SimMissionConfig
from nava3_bt.trees.variants import VARIANTS
from nava3_bt.visualisation.tree_catalogue import TREES, build_tree, walk
from nava3_bt.visualisation.tree_export import btcpp_xml

bt = pytest.importorskip("behaviortreepy", reason="behaviortreepy is a dev dependency")

# Ports of BT.CPP's built-ins that the export may set, by element name.
BUILTIN_PORTS = {
    "Parallel": {"success_count", "failure_count"},
    "RetryUntilSuccessful": {"num_attempts"},
    "Repeat": {"num_cycles"},
    "Timeout": {"msec"},
}


@pytest.fixture(scope="module")
def variant_roots() -> dict[str, py_trees.behaviour.Behaviour]:
    """The tree each variant's mission runs (variants change its inputs, not its shape)."""
    return {
        variant: SimMission(
            SimMissionConfig(world="office", instruction="I want a cup of coffee", variant=variant)
        ).root
        for variant in VARIANTS
    }


def _models(document: ET.Element) -> dict[str, ET.Element]:
    return {entry.get("ID"): entry for entry in document.find("TreeNodesModel")}


def _without_ports(document: ET.Element) -> str:
    """The export with every port attribute of a modelled node removed: the bindings cannot
    declare ports for Python nodes, and BT.CPP refuses a port its node type did not declare."""
    models = _models(document)
    for element in document.find("BehaviorTree").iter():
        if element.tag in models:
            for key in [k for k in element.attrib if k != "name"]:
                del element.attrib[key]
    return ET.tostring(document, encoding="unicode")


def _load_and_tick(text: str) -> tuple[str, list[str], ET.Element]:
    """Register every type of the TreeNodesModel with leaves that succeed, load the tree
    without ports, tick it once; the root's status, the leaves ticked in order."""
    document = ET.fromstring(text)
    ticked: list[str] = []

    def leaf(node) -> object:
        ticked.append(node.name())
        return bt.NodeStatus.SUCCESS

    factory = bt.BehaviorTreeFactory()
    for type_id, entry in _models(document).items():
        if entry.tag == "Condition":
            factory.register_simple_condition(type_id, leaf)
        elif entry.tag == "Action":
            factory.register_simple_action(type_id, leaf)
        else:
            assert entry.tag == "Decorator", entry.tag
            factory.register_simple_decorator(type_id, lambda child_status, node: child_status)
    tree = factory.create_tree_from_text(_without_ports(document))
    status = tree.tick_exactly_once()
    return status.name, ticked, document


def _runs_when_all_succeed(node: py_trees.behaviour.Behaviour) -> list[str]:
    """The leaves py_trees would run, in order, if every leaf succeeded at once."""
    if not node.children:
        return [node.name]
    if isinstance(node, py_trees.composites.Selector):
        return _runs_when_all_succeed(node.children[0])
    return [name for child in node.children for name in _runs_when_all_succeed(child)]


def _check_loads_and_ticks(text: str, root: py_trees.behaviour.Behaviour) -> None:
    status, ticked, _ = _load_and_tick(text)
    # A ForceFailure on the all-success path would fail the root: none is on it in our trees.
    expected = _runs_when_all_succeed(root)
    assert ticked == expected
    assert status == ("FAILURE" if type(root).__name__ == "SuccessIsFailure" else "SUCCESS")


def _check_ports(text: str, root: py_trees.behaviour.Behaviour) -> None:
    """Every port attribute of the full export is one its node type's TreeNodesModel entry
    declares (and every declared port is set), remapped to the blackboard key of its name;
    the model's directions are the keys the node reads and writes."""
    document = ET.fromstring(text)
    models = _models(document)
    elements = list(document.find("BehaviorTree").iter())[1:]
    infos = list(walk(root))
    assert [e.get("name") for e in elements] == [i.node.name for i in infos]
    for element, info in zip(elements, infos, strict=True):
        ports = {k: v for k, v in element.attrib.items() if k != "name"}
        if element.tag not in models:
            assert set(ports) <= BUILTIN_PORTS.get(element.tag, set()), element.tag
            continue
        assert element.tag == info.type_name
        declared = {p.get("name"): p.tag for p in models[element.tag] if p.tag.endswith("_port")}
        assert set(ports) == set(declared), element.tag
        assert all(v == "{" + k + "}" for k, v in ports.items()), ports
        for key, direction in declared.items():
            reads, writes = key in info.reads, key in info.writes
            assert (
                direction
                == {
                    (True, False): "input_port",
                    (False, True): "output_port",
                    (True, True): "inout_port",
                }[(reads, writes)]
            ), (element.tag, key)
            assert models[element.tag].find(f"*[@name='{key}']").text, "a port without its doc"


@pytest.mark.parametrize("variant", VARIANTS)
def test_each_variant_loads_and_ticks_in_btcpp(variant: str, variant_roots) -> None:
    root = variant_roots[variant]
    text = btcpp_xml(root)
    _check_loads_and_ticks(text, root)
    _check_ports(text, root)


@pytest.mark.parametrize("tree", list(TREES))
def test_cli_export_of_each_tree_loads_and_ticks_in_btcpp(tree: str, tmp_path: Path) -> None:
    path = tmp_path / "tree.xml"
    assert main(["tree", "show", "--tree", tree, "--format", "btcpp-xml", "--out", str(path)]) == 0
    text = path.read_text()
    root = build_tree(tree)
    _check_loads_and_ticks(text, root)
    _check_ports(text, root)
    # The mirror's port-less form is exactly the export with its port attributes removed.
    assert ET.canonicalize(
        btcpp_xml(root, tree_id=ET.fromstring(text).get("main_tree_to_execute"), ports=False)
    ) == ET.canonicalize(_without_ports(ET.fromstring(text)))


def test_btcpp_refuses_ports_a_node_type_does_not_declare() -> None:
    """Why the load strips ports: the bindings' Python nodes declare none, and BT.CPP checks."""
    text = btcpp_xml(build_tree("guards"))
    document = ET.fromstring(text)
    document.find(".//EStopGuard").set("estop", "{estop}")
    factory = bt.BehaviorTreeFactory()
    for type_id in _models(document):
        factory.register_simple_condition(type_id, lambda node: bt.NodeStatus.SUCCESS)
    with pytest.raises(RuntimeError, match="estop"):
        factory.create_tree_from_text(ET.tostring(document, encoding="unicode"))


def test_the_old_explicit_form_is_what_btcpp_refused() -> None:
    """The reason for the compact form: BT.CPP v4 does not take <Condition ID=...> in a tree."""
    text = btcpp_xml(build_tree("guards"))
    assert "<Condition ID=" not in text.split("<TreeNodesModel>")[0]
    explicit = text.replace("<EStopGuard ", '<Condition ID="EStopGuard" ')
    factory = bt.BehaviorTreeFactory()
    for type_id in _models(ET.fromstring(text)):
        factory.register_simple_condition(type_id, lambda node: bt.NodeStatus.SUCCESS)
    with pytest.raises(RuntimeError, match="Condition"):
        factory.create_tree_from_text(explicit)
